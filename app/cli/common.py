"""Helpers every subcommand shares: config loading, JSON output, one-line errors."""
from __future__ import annotations

import argparse
import json
import os
import sys
from typing import Any

from sketchmo.core.config import ConfigError, load_config, read_settings


def add_common(parser: argparse.ArgumentParser, json_flag: bool = True) -> None:
    parser.add_argument("--config", metavar="FILE", help="TOML file merged over the defaults")
    if json_flag:
        parser.add_argument("--json", action="store_true",
                            help="machine-readable output on stdout (messages go to stderr)")


def config_from(args: argparse.Namespace) -> dict[str, Any] | None:
    """The config for a command, or None after printing why it could not be read."""
    try:
        return load_config(getattr(args, "config", None))
    except ConfigError as exc:
        error(str(exc))
        return None


#: The environment variables BLAS libraries read their thread count from when they load.
_BLAS_THREAD_VARIABLES = ("OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS")


def limit_blas_threads(cfg: dict[str, Any]) -> None:
    """Cap BLAS threads at ``[retrieval] blas_threads`` (0 = leave the default) for the
    rest of the process: the default one thread per core costs more CPU than it saves
    here, and the kiosk also rasterises in software. The GUI calls this at start too.

    Before numpy is imported the cap goes into the environment, which BLAS reads when it
    loads (numpy's and scipy's, and the scan's worker processes inherit it): OpenBLAS then
    starts no extra threads, 30 ms less CPU at start, and threadpoolctl is not needed.
    """
    from sketchmo.core.retrieval.settings import RetrievalSettings  # imports no numpy

    n = read_settings(RetrievalSettings, cfg, "retrieval")[0].blas_threads
    if n <= 0:
        return
    if "numpy" not in sys.modules:
        os.environ.update({name: str(n) for name in _BLAS_THREAD_VARIABLES})
        return
    from threadpoolctl import threadpool_limits  # BLAS already loaded: limit it in place

    threadpool_limits(limits=n, user_api="blas")


def error(message: str) -> None:
    print(f"sketchmo: {message}", file=sys.stderr)


def warn(message: str) -> None:
    print(f"sketchmo: warning: {message}", file=sys.stderr)


def report_library_problems(loaded: Any) -> None:
    """One warning line per skipped file and per file that loaded with damage (cached
    builds remember both, so every command that opens the library says them)."""
    for skipped in loaded.skipped:
        warn(f"skipped {skipped['error']}")
    for note in loaded.warnings:
        warn(note)


def print_json(obj: Any) -> None:
    sys.stdout.write(json.dumps(obj, separators=(", ", ": ")) + "\n")
    sys.stdout.flush()


class TerminalProgress:
    """A one-line progress bar on stderr (only when stderr is a terminal)."""

    def __init__(self, label: str):
        self.label = label
        self.tty = sys.stderr.isatty()

    def __call__(self, done: int, total: int, what: str = "") -> None:
        if not self.tty or total <= 0:
            return
        width = 30
        filled = int(width * done / total)
        sys.stderr.write(f"\r{self.label} [{'#' * filled}{'.' * (width - filled)}] "
                         f"{done}/{total} {what[:30]:<30}")
        if done >= total:
            sys.stderr.write("\n")
        sys.stderr.flush()
