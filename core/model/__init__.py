"""The data model: the 12-joint body (joints, limbs, strokes), rotations, motions as
arrays with vectorised forward kinematics, and rig profiles that map any skeleton onto the
body.
"""
