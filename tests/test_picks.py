"""A picked candidate steers the motion (issue 19): results pass through the picked
posture (its motion, within ``[retrieval] duplicate_window_s`` of its frame), with both
sequence methods, through one of several picks, across a splice; among the results that
honour them, the global search still takes the best fit for the other sketches; the query
CLI reads the log's ``select_candidates`` and says which sketch matched a pick.

Logs: the sketch simulator draws three random frames of one motion of the held-out CMU
subjects; the library is those subjects and 05 (symlinked, read in place)."""
from __future__ import annotations

import contextlib
import io
import json
from pathlib import Path

import numpy as np
import pytest

from sketchmo.app.cli import main as cli_main
from sketchmo.core.build.pipeline import open_library
from sketchmo.core.config import load_config
from sketchmo.core.io.strokelog import read_stroke_log, write_stroke_log
from sketchmo.core.retrieval.retriever import Retriever, SketchFeature
from sketchmo.core.sketch.label import label_log
from sketchmo.core.testing.evaluate import yaw_aligned_error
from sketchmo.core.testing.simulate import simulate_session

pytestmark = pytest.mark.slow  # builds a five-subject library

SUBJECTS = ("03", "05", "09", "16", "127")
HELD_OUT = ("03", "09", "16", "127")
CANVAS = (600, 600)


@pytest.fixture(scope="module")
def library(shared, tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("cmu_held_out")
    for subject in SUBJECTS:
        (root / subject).symlink_to(shared / "mocap" / "cmu" / subject, target_is_directory=True)
    (root / "index.csv").symlink_to(shared / "mocap" / "cmu" / "index.csv")
    return root


@pytest.fixture(scope="module")
def cfg(tmp_path_factory) -> dict:
    c = load_config()
    c["index"]["cache_dir"] = str(tmp_path_factory.mktemp("cache"))
    return c


@pytest.fixture(scope="module")
def opened(cfg, library):
    return open_library(cfg, library)


@pytest.fixture(scope="module")
def retriever(opened, cfg):
    return Retriever(opened, cfg)


def held_out_log(opened, path: Path, seed: int, picks: dict[int, list[int]] | None = None
                 ) -> Path:
    """A simulated three-posture log of a held-out motion, with ``select_candidates``
    events (posture -> ranks)."""
    rng = np.random.default_rng(seed)
    idx = opened.index
    pool = [m for m in idx.motions if m.id.split("_")[0] in HELD_OUT]
    while True:
        info = pool[int(rng.integers(len(pool)))]
        body = opened.motion_body(info.id)
        gap = int(0.4 * info.fps)
        if len(body) < 3 * gap + 2:
            continue
        fr = np.sort(rng.choice(len(body), 3, replace=False))
        pairs = ((0, 1), (1, 2), (0, 2))
        if np.min(np.diff(fr)) >= gap and min(
                yaw_aligned_error(body[fr[a]], body[fr[b]]) for a, b in pairs) >= 0.1:
            break
    az = float(rng.uniform(0, 2 * np.pi))
    events, _ = simulate_session(body[fr], az + rng.normal(0, 0.2, 3), rng, canvas=CANVAS)
    t = events[-1]["t"]
    for posture, ranks in (picks or {}).items():
        t += 1.0
        events.append({"type": "select_candidates", "t": round(t, 4), "posture": posture,
                       "candidates": ranks})
    write_stroke_log(path, events, CANVAS)
    return path


def features_and_grid(retriever, path: Path):
    log = read_stroke_log(path)
    feats = [SketchFeature.from_labelled(lp) for lp in label_log(log)]
    return feats, [retriever.candidates(f) for f in feats], log


def match_of(result, sketch: int) -> tuple[str, int, bool]:
    """(motion, frame, picked) of the result's match for one sketch."""
    for seg in result.segments:
        for k, f, p in zip(seg.sketches, seg.frames, seg.picked or [False] * len(seg.frames)):
            if k == sketch:
                return seg.motion, int(f), bool(p)
    raise AssertionError(f"sketch {sketch} not matched: {result}")


def is_at(opened, retriever, motion: str, frame: int, cand) -> bool:
    fps = opened.index.motions[opened.index.motion_index[cand.motion]].fps
    window = retriever.settings.duplicate_window_s * fps
    return motion == cand.motion and abs(frame - cand.frame) <= window


SEEDS = (1, 2, 3, 4)


@pytest.mark.parametrize("method", ["dp", "greedy"])
def test_pick_on_posture_one_steers_the_first_result(opened, retriever, tmp_path, method):
    for seed in SEEDS:
        log = held_out_log(opened, tmp_path / "a.jsonl", seed)
        feats, grid, _ = features_and_grid(retriever, log)
        pick = grid[1][2]  # posture 1's third tile
        first = retriever.sequence(feats, [[], [pick], []], method=method)[0]
        motion, frame, picked = match_of(first, 1)
        assert is_at(opened, retriever, motion, frame, pick), (seed, first, pick)
        assert picked and first.honours_picks is True
        assert (1, motion, frame) in first.picked_matches()
        assert first.as_dict()["honours_picks"] is True


@pytest.mark.parametrize("method", ["dp", "greedy"])
def test_two_picks_on_one_posture_pass_through_one_of_them(opened, retriever, tmp_path, method):
    for seed in SEEDS:
        log = held_out_log(opened, tmp_path / "b.jsonl", seed)
        feats, grid, _ = features_and_grid(retriever, log)
        picks = [grid[1][2], grid[1][5]]
        first = retriever.sequence(feats, [[], picks, []], method=method)[0]
        motion, frame, picked = match_of(first, 1)
        assert any(is_at(opened, retriever, motion, frame, p) for p in picks), (seed, first)
        assert picked and first.honours_picks is True


@pytest.mark.parametrize("method", ["dp", "greedy"])
def test_picks_in_unrelated_motions_are_both_honoured_by_a_splice(opened, retriever, tmp_path,
                                                                  method):
    feats, grid, _ = features_and_grid(retriever, held_out_log(opened, tmp_path / "c.jsonl", 5))
    first_pick = grid[0][0]
    # posture 2's first tile of another motion: no one motion has both picks
    other = next(c for c in grid[2] if c.motion != first_pick.motion)
    first = retriever.sequence(feats, [[first_pick], [], [other]], method=method)[0]
    assert first.synthesized and len({s.motion for s in first.segments}) > 1
    for sketch, pick in ((0, first_pick), (2, other)):
        motion, frame, picked = match_of(first, sketch)
        assert is_at(opened, retriever, motion, frame, pick) and picked
    assert first.honours_picks is True and not first.warnings


def one_motion_answer(retriever, feats, seed: int, method: str = "dp"):
    """The first result without picks, which has to be one motion for these tests."""
    first = retriever.sequence(feats, method=method)[0]
    assert len(first.segments) == 1, (seed, first)
    return first


def test_a_look_alike_pick_keeps_the_other_sketches_where_they_fit_best(opened, retriever,
                                                                        tmp_path):
    """A person picks posture 1's tile of another motion (a look-alike): the result passes
    through it and no worse than splicing it onto the unpicked answer's other matches (the
    pick does not drag sketches 2 and 3 into the picked motion when it fits them worse)."""
    for seed in SEEDS:
        feats, grid, _ = features_and_grid(retriever, held_out_log(opened, tmp_path / "e.jsonl",
                                                                   seed))
        alone = one_motion_answer(retriever, feats, seed)
        scores = alone.segments[0].scores
        inside_costs = sum(scores) - len(scores) * alone.score  # alone's own moves
        for pick in [c for c in grid[0] if c.motion != alone.segments[0].motion][:3]:
            first = retriever.sequence(feats, [[pick], [], []], method="dp")[0]
            motion, frame, picked = match_of(first, 0)
            assert is_at(opened, retriever, motion, frame, pick) and picked, (seed, first)
            at_pick = next(g.scores[g.sketches.index(0)] for g in first.segments
                           if 0 in g.sketches)
            spliced_on = (at_pick + scores[1] + scores[2] - retriever.settings.splice_cost
                          - inside_costs)
            assert len(scores) * first.score >= spliced_on - 1e-9, (seed, pick, first, alone)


@pytest.mark.parametrize("method", ["dp", "greedy"])
def test_picks_of_look_alikes_and_the_best_motion_keep_the_best_motion(opened, retriever,
                                                                       tmp_path, method):
    """Several picks for posture 1, look-alikes of other motions and the tile of the motion
    that has every sketch: the first result is that motion alone, through its tile."""
    for seed in (2, 4, 6, 7):  # posture 1's grid shows the unpicked answer's frame
        feats, grid, _ = features_and_grid(retriever, held_out_log(opened, tmp_path / "f.jsonl",
                                                                   seed))
        alone = one_motion_answer(retriever, feats, seed, method)
        best = alone.segments[0]
        own = [c for c in grid[0] if is_at(opened, retriever, best.motion, best.frames[0], c)]
        others = [c for c in grid[0] if c.motion != best.motion][:3]
        assert own and others, (seed, grid[0])
        first = retriever.sequence(feats, [others + own[:1], [], []], method=method)[0]
        assert [s.motion for s in first.segments] == [best.motion], (seed, first)
        motion, frame, picked = match_of(first, 0)
        assert is_at(opened, retriever, motion, frame, own[0]) and picked
        assert first.honours_picks is True


def test_results_without_picks_say_nothing_of_picks(opened, retriever, tmp_path):
    feats, _, _ = features_and_grid(retriever, held_out_log(opened, tmp_path / "d.jsonl", 1))
    for res in retriever.sequence(feats):
        d = res.as_dict()
        assert res.honours_picks is None and "honours_picks" not in d
        assert all("picked" not in s for s in d["segments"])


def test_query_json_follows_the_logged_pick(opened, library, cfg, tmp_path):
    logs = [held_out_log(opened, tmp_path / f"q{seed}.jsonl", seed, {1: [2]}) for seed in SEEDS]
    bad = held_out_log(opened, tmp_path / "bad.jsonl", 1, {1: [2, 99]})
    cfg_file = tmp_path / "cfg.toml"
    cfg_file.write_text(f'[index]\ncache_dir = "{cfg["index"]["cache_dir"]}"\n')
    buf = io.StringIO()
    with contextlib.redirect_stdout(buf):
        status = cli_main(["query", "--library", str(library), "--config", str(cfg_file),
                           "--json", "--log", *map(str, logs + [bad])])
    assert status == 0
    answers = [json.loads(line) for line in buf.getvalue().splitlines()]
    for answer in answers:
        pick = answer["postures"][1]["candidates"][2]
        first = answer["sequence"]["results"][0]
        assert first["honours_picks"] is True
        seg = next(s for s in first["segments"] if 1 in s["sketches"])
        at = seg["sketches"].index(1)
        assert seg["picked"][at] is True and seg["motion"] == pick["motion"]
    assert "warnings" not in answers[0]
    assert any("99" in w and "ignored" in w for w in answers[-1]["warnings"])
