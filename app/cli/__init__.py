"""The ``sketchmo`` command line: one entry point, one module per subcommand family.

Every subcommand follows the same rules: with ``--json`` standard output carries only JSON;
progress, warnings and errors go to standard error as one line each; no traceback reaches
the user.
"""
from __future__ import annotations

import argparse
import importlib
import sys

#: Every subcommand: name -> (module that defines ``register(subparsers)``, one-line help).
#: Only the module of the command being run is imported: `sketchmo --help` and every
#: command pay for their own imports, never for another command's (labelling's scipy,
#: the tablet stack, the GUI).
SUBCOMMANDS: dict[str, tuple[str, str]] = {
    "inspect": ("sketchmo.app.cli.library", "show a motion file's 12-joint body on one frame"),
    "index": ("sketchmo.app.cli.library", "build (or load from the cache) a library's posture index"),
    "sketch": ("sketchmo.app.cli.sketch", "label the sketched postures of a stroke log"),
    "query": ("sketchmo.app.cli.query", "retrieve motions for sketched key postures (stroke logs)"),
    "tablet": ("sketchmo.app.cli.tablet", "pen tablets: list, describe, decode, record"),
    "gui": ("sketchmo.app.cli.gui", "the sketching app (pen tablet or mouse)"),
}


def _command_of(argv: list[str]) -> str | None:
    """The subcommand named in ``argv`` (the first word that is not an option)."""
    return next((a for a in argv if not a.startswith("-")), None)


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The parser; ``command``'s module is imported and registers its real parser, every
    other subcommand is a help-only placeholder (parsing it again with its name loads it)."""
    parser = argparse.ArgumentParser(
        prog="sketchmo",
        description="Find motion-capture clips by sketching stick-figure key postures.",
    )
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    if command in SUBCOMMANDS:
        importlib.import_module(SUBCOMMANDS[command][0]).register(sub)
    for name, (_module, help_text) in SUBCOMMANDS.items():
        if name not in sub.choices:
            sub.add_parser(name, help=help_text, add_help=False)
    return parser


def error(message: str) -> None:
    """Print one line for the user on standard error."""
    print(f"sketchmo: {message}", file=sys.stderr)


def main(argv: list[str] | None = None) -> int:
    argv = sys.argv[1:] if argv is None else list(argv)
    command = _command_of(argv)
    if command is None and not argv:  # plain `sketchmo` starts the GUI
        argv, command = ["gui"], "gui"
    args = build_parser(command).parse_args(argv)
    if args.command is None:
        build_parser().print_usage(sys.stderr)
        return 2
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
