"""Stage 4, a sketch to motions: candidates, the sequence search (the paper's Algorithm 1
and a global ordering search), motion-graph transitions, and splicing segments into one
motion.
"""
