"""Test and benchmark support, never imported by the app: the sketch simulator that draws
real postures as a person would, and the success rules of the benchmarks.
"""
