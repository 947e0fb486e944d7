"""sketchmo.core — the headless retrieval engine.

numpy and scipy only: nothing here imports a GUI or device module, so all of it
runs (and is tested) without a screen or a tablet.
"""
