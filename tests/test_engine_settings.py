"""The engine's tables, each read once into its stage's settings: every key of
config/default.toml has a typed field, and a bad value reaches the user as one line while
the library opens and searches with the shipped default."""
from __future__ import annotations

import dataclasses
import shutil

import numpy as np
import pytest

from sketchmo.core.build.pipeline import BuildSettings, open_library
from sketchmo.core.config import default_config, load_config, read_settings
from sketchmo.core.library.settings import LibrarySettings
from sketchmo.core.retrieval.results import SketchFeature
from sketchmo.core.retrieval.retriever import Retriever
from sketchmo.core.retrieval.settings import RetrievalSettings
from sketchmo.core.search.settings import (FeatureSettings, IndexSettings, KeypostureSettings,
                                           MotionGraphSettings)

TABLES = [(LibrarySettings, "library"), (KeypostureSettings, "keyposture"),
          (FeatureSettings, "features"), (IndexSettings, "index"),
          (MotionGraphSettings, "motion_graph"), (RetrievalSettings, "retrieval")]


@pytest.mark.parametrize("cls, table", TABLES)
def test_every_key_of_the_table_is_a_field(cls, table):
    assert {f.name for f in dataclasses.fields(cls)} == set(default_config()[table])
    settings, notes = read_settings(cls, default_config(), table)
    assert notes == []
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(settings, dataclasses.fields(cls)[0].name, None)


def test_build_settings_hold_every_table_the_build_reads():
    settings, notes = BuildSettings.read(default_config())
    assert notes == [] and settings.features.search_hz == default_config()["features"]["search_hz"]


def test_bad_values_are_said_once_and_replaced_by_the_defaults(shared, tmp_path):
    lib = tmp_path / "lib"
    lib.mkdir()
    for f in sorted((shared / "mocap" / "cmu-bvh").glob("*.bvh"))[:2]:
        shutil.copy(f, lib / f.name)
    cfg = load_config()
    cfg["index"].update(cache_dir=str(tmp_path / "cache"), kind="fastest", tree_eps=-1)
    cfg["motion_graph"]["blend_s"] = "long"
    cfg["retrieval"].update(candidates=0, sequence_method="best")
    notes: list[str] = []
    opened = open_library(cfg, lib, notify=notes.append)
    assert notes == ["[index] kind = 'fastest' is not valid; using 'auto'",
                     "[index] tree_eps = -1 is not valid; using 0.3",
                     "[motion_graph] blend_s = 'long' is not valid; using 0.2"]
    assert opened.settings.index.kind == "auto" and opened.settings.motion_graph.blend_s == 0.2
    notes.clear()
    retriever = Retriever(opened, cfg, notify=notes.append)
    assert notes == ["[retrieval] candidates = 0 is not valid; using 8",
                     "[retrieval] sequence_method = 'best' is not valid; using 'dp'"]
    assert retriever.settings.candidates == 8 and retriever.index_settings.kind == "auto"
    sketch = opened.index.features[0].reshape(11, 2)
    found = retriever.candidates(SketchFeature(sketch.astype(np.float64), np.ones(11)))
    assert len(found) == 8 and found[0].score == pytest.approx(1.0, abs=1e-5)
