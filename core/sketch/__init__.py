"""Stage 3, strokes to joints: the labeller that reads a drawn stick figure as the 12-joint
body and its LD feature.

Start at :mod:`~sketchmo.core.sketch.label` (:func:`~sketchmo.core.sketch.label.label_posture`);
its phases are ``clean`` (strokes), ``reading`` (which stroke is which part: ``pieces``,
``trunks``, ``scoring``), ``figure`` (joints; elbows and knees by ``corners``) and
``messages``; ``curves`` holds the polyline helpers they share, ``settings`` the
``[sketch]`` table.
"""
