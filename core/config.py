"""Configuration: the shipped ``config/default.toml`` with user files merged over it."""
from __future__ import annotations

import copy
import os
import tomllib
from importlib import resources
from pathlib import Path
from typing import Any

from sketchmo.core.errors import SketchmoError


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


def cache_dir(cfg: dict[str, Any]) -> Path:
    """The cache folder: ``[index] cache_dir``, else ``$XDG_CACHE_HOME/sketchmo``, else
    ``~/.cache/sketchmo``."""
    configured = cfg.get("index", {}).get("cache_dir") or ""
    if configured:
        return Path(configured).expanduser()
    xdg = os.environ.get("XDG_CACHE_HOME")
    base = Path(xdg) if xdg else Path.home() / ".cache"
    return base / "sketchmo"
