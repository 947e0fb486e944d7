"""``python -m sketchmo.app.cli``: the same entry point as the ``sketchmo`` script."""
import sys

from sketchmo.app.cli import main

sys.exit(main())
