"""Stage 1, files to a searchable library: scan a folder into motions (scan), the synthetic
demo library (demo), the content-keyed atomic cache (cache), and the one build pipeline
that runs every later stage (build).
"""
