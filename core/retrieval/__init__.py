"""Stage 4, a sketch to motions: candidates, the sequence search (the paper's Algorithm 1
and a global ordering search), the motion graph, and splicing segments into one motion.
"""
