"""Stage 2, the search structures over a library's postures: threshold clustering of each
motion (keypostures), orthographic views and the limb-direction feature (features), the
eq. 5 scorer (scoring), the exact and paper k-d-tree indexes of the key postures (index,
paper_tree), the in-motion search's features of every sampled frame (frame_features), and
the motion graph, clusters of every frame linked where a motion moves between them
(motiongraph).
"""
