"""What retrieval takes and gives: the sketch feature, candidate postures, segments and
sequence results (plain data with their JSON forms)."""
from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from sketchmo.core.model.body import MIRROR_LIMBS


@dataclass
class SketchFeature:
    """What retrieval needs of a sketched posture.

    Attributes
    ----------
    directions : array, shape (11, 2)
        Unit limb directions, y up.
    weights : array, shape (11,)
        1 for a drawn limb, 0 for a missing one.
    lr_ambiguous : bool
        The drawing did not decide the figure's left and right: both readings are searched.
    """

    directions: np.ndarray
    weights: np.ndarray
    lr_ambiguous: bool = False

    @classmethod
    def from_labelled(cls, lp) -> "SketchFeature":
        """From a :class:`sketchmo.core.sketch.label.LabelledPosture`."""
        return cls(np.asarray(lp.directions, float), np.asarray(lp.present, float),
                   bool(getattr(lp, "lr_ambiguous", False)))

    @property
    def partial(self) -> bool:
        return bool(np.any(self.weights == 0))

    def mirrored(self) -> "SketchFeature":
        """Left and right swapped (a person who mixed up the figure's sides)."""
        return SketchFeature(self.directions[MIRROR_LIMBS], self.weights[MIRROR_LIMBS],
                             self.lr_ambiguous)


@dataclass
class Candidate:
    """A key posture that matches a sketch (``mirrored``: it matched the left/right-swapped
    reading of the sketch)."""

    motion: str
    frame: int
    view: int
    score: float
    posture: int  # row of the index's key-posture arrays
    body: np.ndarray  # (12, 3) metres
    description: str = ""
    mirrored: bool = False
    #: It matched the sketch with the figure's legs paired the other way with its arms.
    legs_swapped: bool = False

    def as_dict(self) -> dict:
        d = {"motion": self.motion, "frame": self.frame, "view": self.view,
             "score": round(float(self.score), 5)}
        if self.mirrored:
            d["mirrored"] = True
        if self.legs_swapped:
            d["legs_swapped"] = True
        return d


@dataclass
class Segment:
    """Frames ``start .. end`` (inclusive) of a motion, and where the sketches matched."""

    motion: str
    start: int
    end: int
    sketches: list[int] = field(default_factory=list)
    frames: list[int] = field(default_factory=list)
    scores: list[float] = field(default_factory=list)
    #: Per entry of ``sketches``: that sketch matched a posture the user picked (within
    #: ``[retrieval] duplicate_window_s`` of the picked frame, in the picked motion).
    picked: list[bool] = field(default_factory=list)

    def as_dict(self) -> dict:
        d = {"motion": self.motion, "start": int(self.start), "end": int(self.end),
             "sketches": self.sketches, "frames": [int(f) for f in self.frames]}
        if any(self.picked):
            d["picked"] = [bool(p) for p in self.picked]
        return d


@dataclass
class SequenceResult:
    """A retrieved motion: one segment, or several spliced through the motion graph."""

    segments: list[Segment]
    synthesized: bool
    score: float
    transitions: list[list[tuple[str, int, int]]] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    #: The user picked candidates for some sketches: does this result pass through a pick
    #: of every one of them? None when nothing was picked.
    honours_picks: bool | None = None

    def picked_matches(self) -> list[tuple[int, str, int]]:
        """(sketch, motion, frame) of every sketch that matched a picked posture (where
        the GUI marks the pick on the result's scrubber)."""
        return [(k, seg.motion, int(f)) for seg in self.segments
                for k, f, p in zip(seg.sketches, seg.frames, seg.picked) if p]

    def as_dict(self) -> dict:
        d = {"segments": [s.as_dict() for s in self.segments], "synthesized": self.synthesized,
             "score": round(float(self.score), 5)}
        if self.honours_picks is not None:
            d["honours_picks"] = bool(self.honours_picks)
        if self.transitions:
            d["transitions"] = [[{"motion": m, "start": a, "end": b} for m, a, b in tr]
                                for tr in self.transitions]
        if self.warnings:
            d["warnings"] = self.warnings
        return d


def overlapping(a: SequenceResult, b: SequenceResult) -> bool:
    """Same motions in the same order, each pair of segments overlapping."""
    if [s.motion for s in a.segments] != [s.motion for s in b.segments]:
        return False
    return all(x.start <= y.end and y.start <= x.end for x, y in zip(a.segments, b.segments))
