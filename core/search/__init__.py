"""Stage 2, key postures to features to an index: threshold clustering of each motion
(keypostures), orthographic views and the limb-direction feature (features), and the
exact and paper k-d-tree indexes (index, paper_tree).
"""
