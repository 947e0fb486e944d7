"""core/sketch"""
