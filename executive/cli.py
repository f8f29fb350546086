"""`python -m executive SUBCOMMAND ...`: the project's command line."""
from __future__ import annotations

import argparse
import importlib
import logging
import signal
import sys

from executive.errors import EXIT_BAD_INPUT, InputError

# Subcommand modules under executive.commands, in the order `--help` lists them.
SUBCOMMANDS = ("rank", "run", "tree", "eval", "sweep", "plot", "map")


class OneLineParser(argparse.ArgumentParser):
    """Bad options are bad input: one line naming the option and exit code 2, not argparse's usage dump.
    Subcommands' parsers are of the same class."""

    def error(self, message: str) -> None:  # type: ignore[override]
        self.exit(EXIT_BAD_INPUT, f"error: {self.prog}: {message}\n")


def build_parser() -> argparse.ArgumentParser:
    parser = OneLineParser(prog="python -m executive", description=__doc__)
    parser.add_argument("-v", "--verbose", action="store_true", help="log debug messages")
    subparsers = parser.add_subparsers(dest="command", required=True)
    for name in SUBCOMMANDS:
        try:
            module = importlib.import_module(f"executive.commands.{name}")
        except ModuleNotFoundError as error:
            if error.name == f"executive.commands.{name}":
                continue  # not built yet
            raise
        module.register(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    signal.signal(signal.SIGPIPE, signal.SIG_DFL)  # `... | head` ends quietly
    parser = build_parser()
    args = parser.parse_args(argv)
    logging.basicConfig(level=logging.DEBUG if args.verbose else logging.INFO,
                        format="%(asctime)s %(levelname)s %(name)s: %(message)s", datefmt="%H:%M:%S")
    try:
        return int(args.func(args) or 0)
    except InputError as error:
        print(f"error: {error}", file=sys.stderr)
        return EXIT_BAD_INPUT


if __name__ == "__main__":
    raise SystemExit(main())
