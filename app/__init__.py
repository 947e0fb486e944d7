"""sketchmo.app — the kiosk GUI, device input and the ``sketchmo`` command line."""
