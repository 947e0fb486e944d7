"""The typed settings reader: every table's values typed and bounded, bad ones replaced by
the shipped default with a note."""
from dataclasses import dataclass, field

import pytest

from sketchmo.core.config import default_config, limits, read_settings


@dataclass(frozen=True)
class _Gui:
    width: int = field(metadata=limits(1, 16384))
    canvas_size: tuple[float, float] = field(metadata=limits(16, 8192))
    export_name: str
    # (This test used [gui] understood_min_score, which moved to [retrieval].)
    banner_info_s: float = field(metadata=limits(0, 60))


def test_shipped_values_read_as_their_types():
    out, notes = read_settings(_Gui, default_config(), "gui")
    shipped = default_config()["gui"]
    assert notes == []
    assert out.width == shipped["width"] and isinstance(out.width, int)
    assert out.canvas_size == tuple(float(v) for v in shipped["canvas_size"])
    assert isinstance(out.canvas_size[0], float)


@pytest.mark.parametrize("key, bad", [("width", 0), ("width", 2.5), ("width", True),
                                      ("width", "wide"), ("canvas_size", [600]),
                                      ("canvas_size", [600, "x"]), ("canvas_size", [8, 600]),
                                      ("export_name", 3), ("banner_info_s", 61.5),
                                      ("banner_info_s", float("nan"))])
def test_a_bad_value_takes_the_shipped_default_with_a_one_line_note(key, bad):
    cfg = default_config()
    cfg["gui"][key] = bad
    out, notes = read_settings(_Gui, cfg, "gui")
    shipped, _ = read_settings(_Gui, default_config(), "gui")
    assert getattr(out, key) == getattr(shipped, key)
    assert len(notes) == 1 and notes[0].startswith(f"[gui] {key} = ") and "\n" not in notes[0]


def test_an_int_is_a_valid_float_and_a_missing_table_is_the_defaults():
    cfg = default_config()
    cfg["gui"]["banner_info_s"] = 1
    assert read_settings(_Gui, cfg, "gui")[0].banner_info_s == 1.0
    assert read_settings(_Gui, {}, "gui") == read_settings(_Gui, default_config(), "gui")


def test_a_field_without_a_shipped_default_is_a_programming_error():
    @dataclass(frozen=True)
    class Extra:
        not_in_default_toml: int

    with pytest.raises(KeyError):
        read_settings(Extra, default_config(), "gui")
