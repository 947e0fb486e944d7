"""The GUI's readout of a labelled posture: how the labeller read it, as the panels show it.

The labeller (``core/sketch/label.py``) reads any strokes in any order as a figure; its
:class:`~sketchmo.core.sketch.label.LabelledPosture` tells, per stroke, which parts it
was read as (``parts``), which strokes it left out and why (``ignored``), what is
``missing``, whether the figure is ``complete``, whether the rule's order or an inferred
reading was used (``reading_kind``), and whether left and right were undecided
(``lr_ambiguous``). :class:`PostureReadout` adds the user's left/right swap and turns all
that into the messages under the canvas. Nothing here draws.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING, Sequence

import numpy as np

from sketchmo.core.model.body import PARTS

if TYPE_CHECKING:  # the labeller is imported on first use (start-up time)
    from sketchmo.core.io.strokelog import Stroke
    from sketchmo.core.sketch.label import LabelledPosture
    from sketchmo.core.sketch.settings import SketchSettings

#: Limbs (indices into LIMBS) of the trunk: neck-head and the spine's two.
_TRUNK_LIMBS = (0, 1, 2)


@dataclass
class PostureReadout:
    """The GUI's summary of one labelled posture, with the user's left/right swap applied.

    Attributes
    ----------
    labelled : LabelledPosture
        What retrieval is given (already left/right swapped when ``swapped``); the other
        properties read from it.
    swapped : bool
        The user exchanged left and right (the strip's swap control).
    """

    labelled: LabelledPosture
    swapped: bool = False

    @property
    def parts(self) -> list[list[str]]:
        """Per stroke drawn, the parts it was read as ([] = left out)."""
        return self.labelled.parts

    @property
    def ignored(self) -> dict[int, str]:
        """Stroke index -> why it was left out (the user's words)."""
        return self.labelled.ignored

    @property
    def missing(self) -> list[str]:
        """Parts not found."""
        return self.labelled.missing

    @property
    def complete(self) -> bool:
        """Every part found: the candidates are final."""
        return bool(self.labelled.complete)

    @property
    def kind(self) -> str:
        """``"rule"`` or ``"inferred"``."""
        return self.labelled.reading_kind

    @property
    def lr_ambiguous(self) -> bool:
        return bool(self.labelled.lr_ambiguous)

    @property
    def searchable(self) -> bool:
        """A trunk and at least one limb: enough to search the library (partial match)."""
        present = np.asarray(self.labelled.present, bool)
        return bool(present[list(_TRUNK_LIMBS)].any() and present[3:].any())

    @property
    def found(self) -> list[str]:
        """Parts found whole: every limb of theirs is matched."""
        return [p for p in PARTS if p not in self.missing]

    @property
    def partial(self) -> list[str]:
        """Limb parts a stroke was read as but not matched whole: a limb of theirs has no
        length (a stroke of two or three points puts the knee on the foot). Their strokes
        take the part's ink and their joints are placed, so the guide must not say they
        are simply missing."""
        read = {part for parts in self.parts for part in parts}
        return [p for p in PARTS[2:] if p in read and p in self.missing]

    @property
    def matched_joints(self) -> np.ndarray:
        """Which of the 12 joints a matched limb ends at, shape (12,) bool: the joints the
        canvas labels (a joint of no matched limb is not part of what is searched)."""
        from sketchmo.core.model.body import LIMB_FROM, LIMB_TO, N_JOINTS

        present = np.asarray(self.labelled.present, bool)
        out = np.zeros(N_JOINTS, bool)
        out[LIMB_FROM[present]] = True
        out[LIMB_TO[present]] = True
        return out

    def messages(self, final: bool) -> list[str]:
        """What to tell the user, in their words: left-out strokes (and why), the labeller's
        notes, and -- once the posture is meant to be done (``final``) -- what is missing."""
        out = [why if why.lower().startswith("stroke") else f"stroke {i + 1} left out: {why}"
               for i, why in sorted(self.ignored.items())]
        for w in self.labelled.warnings:
            # The labeller's messages are in the user's words already; its missing-part
            # lines are said above, and only once the posture is meant to be done.
            if w not in out and not any(f"no {p} found" in w for p in self.missing):
                out.append(w)
        partial = self.partial
        for part in partial:
            out.insert(0, f"the {part} is too short to match (its joints meet): draw it longer")
        missing = [m for m in self.missing if m not in partial]
        if final and missing:
            out.insert(0, "no " + " and no ".join(missing) + " found")
        return out


def read_posture(strokes: Sequence[Stroke], sketch: SketchSettings,
                 canvas: tuple[float, float], swapped: bool = False) -> PostureReadout:
    """Label ``strokes`` (canvas pixels) and sum up the reading for the panels.

    Parameters
    ----------
    strokes : sequence of Stroke
    sketch : SketchSettings
        The labeller's settings.
    canvas : (w, h)
    swapped : bool
        Exchange the figure's left and right (the user said the reading had them wrong).
    """
    from sketchmo.core.sketch.label import label_posture

    lp = label_posture(strokes, sketch, canvas=canvas)
    if swapped:
        lp = lp.swapped()
    return PostureReadout(lp, swapped)
