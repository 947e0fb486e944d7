"""How the labeller read a posture, as the panels show it.

The labeller (``core/sketch/label.py``) is being taught to read any strokes in any order
as a figure; its :class:`LabelledPosture` then tells, per stroke, which parts it was read
as (``parts``), which strokes it left out and why (``ignored``), what is ``missing``,
whether the figure is ``complete``, whether the rule's order or an inferred reading was
used (``reading``), and whether left and right were undecided (``lr_ambiguous``). This
module reads those attributes where they exist and otherwise falls back to today's
rule-order reading (stroke *i* is ``STROKES[i]``), so the window works before and after
that change. Nothing here draws.
"""
from __future__ import annotations

import dataclasses
import re
from dataclasses import dataclass, field
from typing import Any, Mapping, Sequence

import numpy as np

from sketchmo.core.model.body import MIRROR_JOINTS, MIRROR_LIMBS, STROKE_LIMBS, STROKES

#: The parts of a figure, in the order the canvas guide lists them.
PARTS: tuple[str, ...] = ("head", "torso", "right arm", "left arm", "right leg", "left leg")
#: The limbs (indices into LIMBS) that show a part was found: the head is the neck-head
#: limb, the torso the spine's two limbs.
_PART_LIMBS: dict[str, tuple[int, ...]] = {"head": (0,), "torso": (1, 2),
                                           **{p: STROKE_LIMBS[p] for p in STROKES[1:]}}
_TRUNK_LIMBS = (0, 1, 2)
#: Rule-order warnings the fallback replaces by its own wording (stroke counts, advice
#: to undo): they would tell a person drawing in another order the wrong thing.
_RULE_COUNT_WARNING = re.compile(r"^(\d+ strokes:|only \d+ strokes?:|no strokes:|matching on )")


def _swap_name(part: str) -> str:
    if part.startswith("right"):
        return "left" + part[5:]
    if part.startswith("left"):
        return "right" + part[4:]
    return part


@dataclass
class Reading:
    """One posture as read by the labeller, with the fallbacks applied.

    Attributes
    ----------
    labelled : LabelledPosture
        What retrieval is given (already left/right swapped when ``swapped``).
    parts : list of list of str
        Per stroke drawn, the parts it was read as ([] = left out).
    ignored : dict int -> str
        Stroke index -> why it was left out (the user's words).
    missing : list of str
        Parts not found.
    complete : bool
        Every part found: the candidates are final.
    kind : str
        ``"rule"`` or ``"inferred"``.
    lr_ambiguous : bool
    swapped : bool
        The user exchanged left and right (the strip's swap control).
    """

    labelled: Any
    parts: list[list[str]]
    ignored: dict[int, str] = field(default_factory=dict)
    missing: list[str] = field(default_factory=list)
    complete: bool = False
    kind: str = "rule"
    lr_ambiguous: bool = False
    swapped: bool = False

    @property
    def searchable(self) -> bool:
        """A trunk and at least one limb: enough to search the library (partial match)."""
        present = np.asarray(self.labelled.present, bool)
        return bool(present[list(_TRUNK_LIMBS)].any() and present[3:].any())

    @property
    def found(self) -> list[str]:
        return [p for p in PARTS if p not in self.missing]

    def messages(self, final: bool) -> list[str]:
        """What to tell the user, in their words: left-out strokes (and why), the labeller's
        notes, and -- once the posture is meant to be done (``final``) -- what is missing."""
        out = [why if why.lower().startswith("stroke") else f"stroke {i + 1} left out: {why}"
               for i, why in sorted(self.ignored.items())]
        for w in self.labelled.warnings:
            if self._own_words(w) and w not in out:
                out.append(w)
        if final and self.missing:
            out.insert(0, "no " + " and no ".join(self.missing) + " found")
        return out

    def _own_words(self, warning: str) -> bool:
        if hasattr(self.labelled, "parts"):
            # The new labeller's messages are written for the user already, but its
            # missing-part lines are said here (only when the posture is meant to be done).
            return not any(f"no {p} found" in warning for p in self.missing)
        return not _RULE_COUNT_WARNING.match(warning)


def _rule_parts(lp: Any, n_strokes: int) -> list[list[str]]:
    """Today's reading: stroke i is STROKES[i] when the labeller used it."""
    out: list[list[str]] = []
    for i in range(n_strokes):
        role = STROKES[i] if i < len(STROKES) else None
        if role is None or role not in lp.strokes:
            out.append([])
        else:
            out.append(["head", "torso"] if role == "torso" else [role])
    return out


def _rule_ignored(lp: Any, n_strokes: int) -> dict[int, str]:
    out: dict[int, str] = {}
    for i in range(n_strokes):
        role = STROKES[i] if i < len(STROKES) else None
        if role is None:
            out[i] = f"stroke {i + 1} left out: a figure is read from its first {len(STROKES)} strokes"
        elif role not in lp.strokes:
            name = f"stroke {i + 1} ({role})"
            why = next((w for w in lp.warnings if w.startswith(name)), None)
            out[i] = why or f"{name} left out: it could not be read"
    return out


def _rule_missing(lp: Any) -> list[str]:
    present = np.asarray(lp.present, bool)
    return [p for p in PARTS if not present[list(_PART_LIMBS[p])].any()]


def mirrored_posture(lp: Any) -> Any:
    """``lp`` with the figure's left and right exchanged: ``lp.swapped()`` where the
    labeller has it, else a copy with joints, limbs and per-role data mirrored."""
    if hasattr(lp, "swapped"):
        return lp.swapped()
    return dataclasses.replace(
        lp, joints_px=np.asarray(lp.joints_px)[MIRROR_JOINTS],
        directions=np.asarray(lp.directions)[MIRROR_LIMBS],
        lengths=np.asarray(lp.lengths)[MIRROR_LIMBS], present=np.asarray(lp.present)[MIRROR_LIMBS],
        strokes={_swap_name(k): v for k, v in lp.strokes.items()},
        corner_found={_swap_name(k): v for k, v in lp.corner_found.items()})


def read_posture(strokes: Sequence[Any], sketch_cfg: Mapping[str, Any],
                 canvas: tuple[float, float], swapped: bool = False) -> Reading:
    """Label ``strokes`` (canvas pixels) and describe the reading.

    Parameters
    ----------
    strokes : sequence of Stroke
    sketch_cfg : mapping
        The ``[sketch]`` table.
    canvas : (w, h)
    swapped : bool
        Exchange the figure's left and right (the user said the reading had them wrong).
    """
    from sketchmo.core.sketch.label import label_posture

    lp = label_posture(strokes, sketch_cfg, canvas=canvas)
    n = len(strokes)
    parts = getattr(lp, "parts", None)
    parts = [list(p) for p in parts] if parts is not None else _rule_parts(lp, n)
    ignored = getattr(lp, "ignored", None)
    ignored = dict(ignored) if ignored is not None else _rule_ignored(lp, n)
    complete = getattr(lp, "complete", None)
    if swapped:
        lp = mirrored_posture(lp)
        parts = [[_swap_name(p) for p in ps] for ps in parts]
    missing = getattr(lp, "missing", None)
    missing = list(missing) if missing is not None else _rule_missing(lp)
    complete = bool(lp.ok if complete is None else complete)
    return Reading(lp, parts, ignored, missing, complete, str(getattr(lp, "reading", "rule")),
                   bool(getattr(lp, "lr_ambiguous", False)), swapped)
