"""Configuration: the shipped ``config/default.toml`` with user files merged over it."""
from __future__ import annotations

import copy
import dataclasses
import math
import os
import tomllib
import typing
from importlib import resources
from pathlib import Path
from typing import Any, Mapping, Sequence, TypeVar

from sketchmo.core.errors import SketchmoError


T = TypeVar("T")


class ConfigError(SketchmoError, ValueError):
    """A configuration file could not be read; the message is one line for the user."""


def merge_tables(base: dict, over: dict) -> dict:
    """The one TOML merge rule (config files, tablet quirks, rig profiles): ``over`` laid
    over ``base``.

    Tables (dicts) present in both merge key by key, recursively; any other value of
    ``over`` (number, string, array, or a table where ``base`` has a non-table) replaces
    ``base``'s. Keys keep ``base``'s order, new keys follow in ``over``'s order. Neither
    argument is changed; the result shares no mutable value with them.

    Parameters
    ----------
    base, over : dict
        Parsed TOML tables.

    Returns
    -------
    dict
    """
    out = copy.deepcopy(base)
    for key, value in over.items():
        if isinstance(value, dict) and isinstance(out.get(key), dict):
            out[key] = merge_tables(out[key], value)
        else:
            out[key] = copy.deepcopy(value)
    return out


def default_config() -> dict[str, Any]:
    """The shipped defaults as a nested dict."""
    text = resources.files("sketchmo.config").joinpath("default.toml").read_text("utf-8")
    return tomllib.loads(text)


def load_config(path: str | os.PathLike | None = None) -> dict[str, Any]:
    """Defaults, then ``$SKETCHMO_CONFIG`` if set, then ``path`` if given, merged in order.

    Raises
    ------
    ConfigError
        A named file is missing or is not valid TOML.
    """
    cfg = default_config()
    for p in (os.environ.get("SKETCHMO_CONFIG"), path):
        if not p:
            continue
        try:
            with open(p, "rb") as fh:
                cfg = merge_tables(cfg, tomllib.load(fh))
        except OSError as exc:
            raise ConfigError(f"config {p}: cannot read ({exc.strerror})") from None
        except tomllib.TOMLDecodeError as exc:
            raise ConfigError(f"config {p}: not valid TOML ({exc})") from None
    return cfg


def cache_dir(configured: str = "") -> Path:
    """The cache folder: ``configured`` (``[index] cache_dir``) unless empty, else
    ``$XDG_CACHE_HOME/sketchmo``, else ``~/.cache/sketchmo``."""
    if configured:
        return Path(configured).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "sketchmo"


# -- typed settings ---------------------------------------------------------------------
# Every TOML table is read once into a frozen dataclass of its stage (``LibrarySettings``,
# ``SketchSettings``, ``GuiSettings``, ...) by :func:`read_settings`. A field's type is its
# annotation (int, float, bool, str, or a tuple of those); its limits are in the field's
# metadata, written with :func:`limits`. The defaults live only in config/default.toml.

_SCALARS = {int: (int,), float: (int, float), bool: (bool,), str: (str,)}


def limits(lo: float | None = None, hi: float | None = None,
           choices: Sequence[Any] | None = None) -> dict[str, Any]:
    """A settings field's metadata: an inclusive range ``[lo, hi]`` or a set of choices.

    Use as ``field(metadata=limits(0, 1))``.
    """
    return {"lo": lo, "hi": hi, "choices": tuple(choices) if choices is not None else None}


def _valid_scalar(kind: type, value: Any, meta: Mapping[str, Any]) -> bool:
    if isinstance(value, bool) and kind is not bool:
        return False
    if not isinstance(value, _SCALARS[kind]):
        return False
    if meta.get("choices") is not None and value not in meta["choices"]:
        return False
    if kind in (int, float):
        if not math.isfinite(value):
            return False
        if meta.get("lo") is not None and value < meta["lo"]:
            return False
        if meta.get("hi") is not None and value > meta["hi"]:
            return False
    return True


def _coerce(hint: Any, value: Any, meta: Mapping[str, Any]) -> Any:
    """``value`` as the field's type, or raise ValueError when it is not one."""
    if typing.get_origin(hint) is tuple:
        kinds = typing.get_args(hint)
        if not isinstance(value, (list, tuple)):
            raise ValueError
        if len(kinds) == 2 and kinds[1] is Ellipsis:
            kinds = (kinds[0],) * len(value)
        if len(kinds) != len(value):
            raise ValueError
        if not all(_valid_scalar(k, v, meta) for k, v in zip(kinds, value)):
            raise ValueError
        return tuple(k(v) for k, v in zip(kinds, value))
    if hint not in _SCALARS or not _valid_scalar(hint, value, meta):
        raise ValueError
    return hint(value)


def read_settings(cls: type[T], cfg: Mapping[str, Any], table: str) -> tuple[T, list[str]]:
    """The ``[table]`` of ``cfg`` as the frozen dataclass ``cls``.

    A key ``cls`` has and ``cfg`` lacks takes the shipped default; a value of the wrong
    type or outside its :func:`limits` is replaced by the shipped default, with a one-line
    note saying so (the program keeps going). Keys ``cls`` does not have are ignored.

    Parameters
    ----------
    cls : dataclass type
        Its fields are the table's keys.
    cfg : mapping
        A whole configuration, as :func:`load_config` returns it.
    table : str
        The TOML table's name.

    Returns
    -------
    settings : cls
    notes : list of str
        One line per replaced value, e.g. ``"[gui] width = -3 is not valid; using 1600"``.
    """
    shipped = default_config().get(table, {})
    given = cfg.get(table, {})
    if not isinstance(given, Mapping):
        given = {}
    hints = typing.get_type_hints(cls)
    values: dict[str, Any] = {}
    notes: list[str] = []
    for f in dataclasses.fields(cls):
        if f.name not in shipped:
            raise KeyError(f"config/default.toml has no [{table}] {f.name}")
        default = _coerce(hints[f.name], shipped[f.name], f.metadata)
        value = given.get(f.name, shipped[f.name])
        try:
            values[f.name] = _coerce(hints[f.name], value, f.metadata)
        except ValueError:
            notes.append(f"[{table}] {f.name} = {value!r} is not valid; using {shipped[f.name]!r}")
            values[f.name] = default
    return cls(**values), notes
