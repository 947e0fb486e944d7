"""File formats: BVH and CMU ASF/AMC motion files (read, and BVH written back), and the
JSON Lines stroke log the GUI records and every command reads.
"""
