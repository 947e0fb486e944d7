"""Stage 1, files to motions: scan a folder of .asf/.amc/.bvh files into motions on the
12-joint body (scan), and the synthetic demo library (demo).
"""
