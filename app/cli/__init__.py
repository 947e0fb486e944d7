"""The ``sketchmo`` command line: one entry point, one module per subcommand family.

Every subcommand follows the same rules: with ``--json`` standard output carries only JSON;
progress, warnings and errors go to standard error as one line each; no traceback reaches
the user.
"""
from __future__ import annotations

import argparse
import importlib
import sys

#: Subcommand modules; each defines ``register(subparsers)`` that adds its parsers and sets
#: ``func`` (a callable taking the parsed args and returning the exit status).
SUBCOMMAND_MODULES = (
    "sketchmo.app.cli.library",
    "sketchmo.app.cli.sketch",
    "sketchmo.app.cli.query",
    "sketchmo.app.cli.tablet",
    "sketchmo.app.cli.gui",
)


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="sketchmo",
        description="Find motion-capture clips by sketching stick-figure key postures.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in SUBCOMMAND_MODULES:
        importlib.import_module(name).register(sub)
    return parser


def error(message: str) -> None:
    """Print one line for the user on standard error."""
    print(f"sketchmo: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    if args.command is None:  # plain `sketchmo` starts the GUI
        args = parser.parse_args(["gui"])
    try:
        return int(args.func(args) or 0)
    except KeyboardInterrupt:
        error("interrupted")
        return 130
    except BrokenPipeError:
        return 0
    except Exception as exc:  # last line of defence: never a traceback for the user
        error(f"internal error: {type(exc).__name__}: {exc} (please report this)")
        return 70


if __name__ == "__main__":
    sys.exit(main())
