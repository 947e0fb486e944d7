"""Figures drawn by hand, not by the simulator: are their strokes read as a person reads them?

Seventeen stick figures written point by point after issue 18's description of drawings by
members of the public (yoga poses; big, open or dot heads; the head first or last; the
torso on into the standing leg; a tree pose's foot brought back to the other knee, its
hands joined above the head; crossed legs as a figure-eight or as two loops; both arms or
both legs in one stroke; a ground line or a mat; a missing part). Each is drawn with
``--jitters`` different hand jitters (0.8 px) and labelled; a drawing counts as read when
every stroke's parts are the ones a person sees (sides aside: an undecided left / right is
no error). Written this session (2026-12-20): four of them (tree pose, lotus, no arms)
showed faults that were then fixed, so this set is no held-out measure ("lotus, begun on
a loop" was fixed on 2026-12-21). The last three (2026-12-21: a small head drawn last over a drawn
neck, a neck line under the head circle, hands, a face and hair) were written after
faults found drawing in the kiosk.

Run by hand::

    python tests/benchmarks/bench_by_hand.py [--jitters 10] [--quick]
"""
from __future__ import annotations

import argparse
from collections import Counter

import numpy as np

from sketchmo.core.sketch.label import label_posture

CANVAS = (600, 600)


class Pen:
    """Pen samples every 6 px with a hand's jitter, from one random generator."""

    def __init__(self, seed: int):
        self.rng = np.random.default_rng(seed)

    def line(self, *points) -> np.ndarray:
        pts = np.asarray(points, dtype=float)
        out = [pts[:1]]
        for a, b in zip(pts[:-1], pts[1:]):
            n = max(int(np.linalg.norm(b - a) / 6.0), 1)
            out.append(a + (b - a) * np.linspace(0, 1, n + 1)[1:, None])
        out = np.concatenate(out)
        return out + self.rng.normal(0.0, 0.8, out.shape)

    def arc(self, centre, r: float, from_deg: float, to_deg: float, ry: float | None = None
            ) -> np.ndarray:
        ry = r if ry is None else ry
        n = max(int(abs(np.radians(to_deg - from_deg)) * r / 6.0), 4)
        t = np.radians(np.linspace(from_deg, to_deg, n))
        pts = np.stack([centre[0] + r * np.cos(t), centre[1] + ry * np.sin(t)], axis=1)
        return pts + self.rng.normal(0.0, 0.8, pts.shape)

    def eight(self, centre, half_width: float, start: float = 0.5) -> np.ndarray:
        """A lemniscate begun at ``start`` pi (0.5: at its middle, the pelvis)."""
        t = np.linspace(np.pi * start, np.pi * (start + 2), 80)
        d = 1 + np.sin(t) ** 2
        pts = np.stack([centre[0] + half_width * np.cos(t) / d,
                        centre[1] + half_width * np.sin(t) * np.cos(t) / d], axis=1)
        return pts + self.rng.normal(0.0, 0.8, pts.shape)


H, T, A, L = "head", "torso", "arm", "leg"

# name -> (strokes of a Pen, the parts a person sees in each stroke)
FIGURES = {
    "tree pose, hands joined overhead": (lambda p: [
        p.arc((300, 120), 45, -60, 260), p.line((300, 165), (300, 300), (295, 420), (292, 520)),
        p.line((300, 300), (350, 350), (330, 400), (298, 410)),
        p.line((300, 45), (228, 105), (268, 188), (300, 183), (332, 188), (372, 105), (302, 47))],
        [[H], [T, L], [L], [A, A]]),
    "lotus, figure-eight legs": (lambda p: [
        p.arc((300, 150), 40, 0, 370), p.line((300, 190), (300, 335)), p.eight((300, 345), 105),
        p.line((300, 210), (250, 270), (230, 330)), p.line((300, 210), (350, 270), (370, 330))],
        [[H], [T], [L, L], [A], [A]]),
    "lotus, begun on a loop": (lambda p: [
        p.arc((300, 150), 40, 0, 370), p.line((300, 190), (300, 335)),
        p.eight((300, 345), 105, start=0.25),
        p.line((300, 210), (250, 270), (230, 330)), p.line((300, 210), (350, 270), (370, 330))],
        [[H], [T], [L, L], [A], [A]]),
    "crossed legs as two loops": (lambda p: [
        p.arc((300, 150), 40, 0, 370), p.line((300, 190), (300, 335)),
        np.concatenate([p.line((300, 335), (200, 345)), p.arc((245, 352), 45, 180, 330, ry=14)[1:],
                        p.line((285, 345), (300, 337))]),
        np.concatenate([p.line((300, 335), (400, 345)), p.arc((355, 352), 45, 0, -150, ry=14)[1:],
                        p.line((315, 345), (300, 337))]),
        p.line((300, 210), (250, 270), (215, 335)), p.line((300, 210), (350, 270), (385, 335))],
        [[H], [T], [L], [L], [A], [A]]),
    "ground line first, open head last": (lambda p: [
        p.line((100, 520), (500, 520)), p.line((300, 250), (300, 400)),
        p.line((300, 270), (240, 330), (200, 390)), p.line((300, 270), (360, 320), (410, 280)),
        p.line((300, 400), (260, 460), (250, 515)), p.line((300, 400), (340, 460), (355, 515)),
        p.arc((300, 185), 62, 120, 451)],
        [[], [T], [A], [A], [L], [L], [H]]),
    "warrior II, arms one line, legs one V": (lambda p: [
        p.arc((300, 150), 35, 0, 365), p.line((300, 185), (300, 330)),
        p.line((160, 215), (300, 215), (440, 215)),
        p.line((180, 500), (240, 420), (300, 330), (360, 400), (400, 450), (410, 505))],
        [[H], [T], [A, A], [L, L]]),
    "warrior I, arms up as one narrow U": (lambda p: [
        p.arc((300, 160), 32, 0, 365), p.line((300, 192), (300, 330)),
        p.line((160, 500), (230, 420), (300, 330), (380, 400), (390, 500)),
        p.line((285, 205), (280, 120), (285, 40), (300, 30), (315, 40), (320, 120), (315, 205))],
        [[H], [T], [L, L], [A, A]]),
    "one leg, arms one V, head last": (lambda p: [
        p.line((300, 200), (300, 340)), p.line((230, 300), (300, 210), (370, 300)),
        p.line((300, 340), (310, 430), (315, 510)), p.arc((300, 165), 35, 90, 450)],
        [[T], [A, A], [L], [H]]),
    "no arms": (lambda p: [
        p.arc((300, 150), 35, 0, 365), p.line((300, 185), (300, 330)),
        p.line((300, 330), (270, 420), (260, 510)), p.line((300, 330), (330, 420), (340, 510))],
        [[H], [T], [L], [L]]),
    "cartoon, head half the height": (lambda p: [
        p.arc((300, 180), 110, 0, 350), p.line((300, 290), (300, 380)),
        p.line((230, 360), (300, 310), (370, 360)), p.line((260, 470), (300, 380), (340, 470))],
        [[H], [T], [A, A], [L, L]]),
    "dot head, torso on into a leg, rounded elbow": (lambda p: [
        p.line((300, 190), (300, 192)), p.line((300, 205), (300, 330), (280, 420), (270, 510)),
        np.concatenate([p.line((300, 225), (250, 270)), p.arc((262, 288), 20, 225, 135)[::-1][:3],
                        p.line((243, 300), (250, 360))]),
        p.line((300, 225), (350, 270), (355, 340)), p.line((300, 330), (330, 420), (340, 510))],
        [[H], [T, L], [A], [A], [L]]),
    "standing on a mat": (lambda p: [
        p.line((140, 500), (460, 500), (460, 530), (140, 530), (140, 500)),
        p.arc((300, 170), 30, 0, 365), p.line((300, 200), (300, 340)),
        p.line((300, 230), (220, 240)), p.line((300, 230), (380, 240)),
        p.line((300, 340), (270, 420), (260, 495)), p.line((300, 340), (330, 420), (340, 495))],
        [[], [H], [T], [A], [A], [L], [L]]),
    "big head circle drawn last, one arm raised": (lambda p: [
        p.line((300, 360), (300, 230)), p.line((300, 240), (350, 255), (392, 284), (410, 268),
                                              (430, 220)),
        p.line((300, 240), (262, 318), (250, 345)), p.line((300, 360), (350, 395), (372, 430),
                                                         (360, 500)),
        p.line((300, 360), (292, 500)), p.arc((300, 175), 55, -60, 250)],
        [[T], [A], [A], [L], [L], [H]]),
    "triangle pose, arms one vertical line": (lambda p: [
        p.line((180, 500), (300, 340), (420, 500)), p.line((300, 340), (400, 250)),
        p.line((400, 90), (400, 250), (400, 430)), p.arc((440, 230), 30, 0, 365)],
        [[L, L], [T], [A, A], [H]]),
    # Written 2026-12-21 after faults found drawing in the kiosk (so no held-out measure).
    "running, small head drawn last over a drawn neck": (lambda p: [
        p.line((300, 130), (310, 300)), p.line((300, 170), (250, 230), (280, 280)),
        p.line((300, 170), (350, 200), (380, 150)), p.line((310, 300), (380, 380), (340, 470)),
        p.line((310, 300), (260, 390), (200, 430)), p.arc((298, 100), 30, 90, 460)],
        [[T], [A], [A], [L], [L], [H]]),
    "head circle, a neck line, then the torso": (lambda p: [
        p.arc((300, 85), 30, 90, 460), p.line((300, 115), (301, 140)),
        p.line((300, 140), (300, 220), (300, 300)), p.line((300, 140), (240, 200), (180, 150)),
        p.line((300, 140), (350, 200), (400, 260)), p.line((300, 300), (260, 400), (280, 500)),
        p.line((300, 300), (330, 400), (360, 500))],
        [[H], [H], [T], [A], [A], [L], [L]]),
    "little circles for hands, a face and hair": (lambda p: [
        p.arc((300, 110), 30, 90, 460), p.line((300, 140), (300, 220), (300, 300)),
        p.line((300, 140), (240, 200), (180, 150)), p.line((300, 140), (350, 200), (400, 260)),
        p.line((300, 300), (260, 400), (280, 500)), p.line((300, 300), (330, 400), (360, 500)),
        p.arc((174, 144), 8, 0, 370), p.arc((406, 266), 8, 0, 370),
        p.arc((300, 114), 11, 20, 160), p.line((290, 82), (285, 64)), p.line((300, 80), (300, 62))],
        [[H], [T], [A], [A], [L], [L], [A], [A], [H], [H], [H]]),
}


def sideless(parts) -> list[str]:
    """A stroke's parts without sides: "arm", "leg", "torso", "head"."""
    return sorted(str(getattr(p, "value", p)).split()[-1] for p in parts)


def read_as_meant(name: str, seed: int) -> bool:
    draw, meant = FIGURES[name]
    lp = label_posture(draw(Pen(seed)), canvas=CANVAS)
    return [sideless(p) for p in lp.parts] == [sorted(m) for m in meant]


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--jitters", type=int, default=10, help="hand jitters per figure")
    ap.add_argument("--quick", action="store_true", help="CI smoke: 2 jitters")
    args = ap.parse_args()
    if args.quick:
        args.jitters = 2
    read = Counter()
    for name in FIGURES:
        read[name] = sum(read_as_meant(name, seed) for seed in range(args.jitters))
    width = max(len(n) for n in FIGURES)
    for name in FIGURES:
        print(f"{name:<{width}}  {read[name]:>3} / {args.jitters}")
    whole = sum(v == args.jitters for v in read.values())
    print(f"figures read as meant in every jitter: {whole} of {len(FIGURES)}; drawings: "
          f"{sum(read.values())} of {len(FIGURES) * args.jitters}")


if __name__ == "__main__":
    main()
