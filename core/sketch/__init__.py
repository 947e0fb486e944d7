"""Stage 3, strokes to joints: the labeller that reads a drawn stick figure as the 12-joint
body and its LD feature (label), and the elbow/knee corner finder (corners).
"""
