"""`objsearch SUBCOMMAND ...` (or `python -m executive SUBCOMMAND ...`): the project's command line.

Exit codes: 0 success, 1 the mission failed (its report says what was tried), 2 bad input (one line on
stderr naming the file and line, the term or the option), 130 / 143 ended by SIGINT / SIGTERM, 141 the reader
of the output went away (`objsearch ... | head`: quietly, as a process SIGPIPE ended).

SIGPIPE stays ignored, as Python sets it: at its default action a process dies silently at a write to any pipe
or socket whose reader has gone, not only stdout's: `serve` when a browser or a mission process leaves at the
wrong moment, and any process that calls `main()` in-process (a pytest-xdist worker running the CLI tests).
Stdout's reader gone is a BrokenPipeError like any other, told apart by polling stdout.
"""
from __future__ import annotations

import argparse
import importlib
import logging
import os
import re
import select
import signal
import sys
from typing import NoReturn, Sequence

from executive import __version__
from executive.errors import EXIT_BAD_INPUT, InputError
from executive.stop_signals import EXIT_SIGNAL_BASE, StopRequested, stop_signals

# The subcommands (modules under executive.commands, each with `register(subparsers)`), in the order
# `--help` lists them, with the summary it shows. Only the chosen one is imported, so that `--help` and
# the light commands start fast (`rank` never loads Drake or matplotlib).
SUBCOMMANDS: dict[str, str] = {
    "rank": "rank rooms (or places) by the expected utility of looking there for an object (Table I)",
    "run": "run a fetch-and-deliver mission in the simulation",
    "tree": "dump a scenario's mission trees without running them",
    "eval": "compare search strategies over sampled trials",
    "sweep": "run many missions with the object, start and delivery drawn anew: how robust is a mission?",
    "plot": "write PNG figures (heatmap, strategies, learning)",
    "map": "inspect a semantic map: what it holds, its OWL export, a HermiT check",
    "serve": "the interactive mode as a web app: ask for an object, pick a location, watch the robot fetch it",
}
LONG_QUOTED = re.compile(r"'([^']{81,})'")  # a quoted name this long is shortened in error messages
LONG_NUMBER = re.compile(r"\d{81,}")  # and so is a number of this many digits (YAML reads any, as an int)
SHOWN_CHARACTERS = 60
EXIT_OUTPUT_GONE = EXIT_SIGNAL_BASE + signal.SIGPIPE  # 141, as a shell reports a process that SIGPIPE ended
LOG_LEVELS = ("debug", "info", "warning", "error")  # what --log-level takes; -v is debug, -q warning
_NEGATIVE_NUMBERS = re.compile(r"-\d*\.?\d+(e[-+]?\d+)?(,[-+]?\d*\.?\d+(e[-+]?\d+)?)*", re.IGNORECASE)


def shorten_names(message: str) -> str:
    """Quoted names over 80 characters (a pasted file, a runaway argument) and numbers over 80 digits cut to
    their start and length; a message of several lines (a parser's, with its context) joined into one."""
    message = " ".join(line.strip() for line in message.splitlines() if line.strip())
    message = LONG_NUMBER.sub(lambda m: f"{m.group(0)[:SHOWN_CHARACTERS]}... ({len(m.group(0))} digits)", message)
    return LONG_QUOTED.sub(lambda m: f"'{m.group(1)[:SHOWN_CHARACTERS]}...' ({len(m.group(1))} characters)", message)


class OneLineParser(argparse.ArgumentParser):
    """argparse with its errors in one line on stderr and exit code 2 (the usage is in --help)."""

    def error(self, message: str) -> NoReturn:
        self.exit(EXIT_BAD_INPUT, f"error: {self.prog}: {shorten_names(message)} (see {self.prog} --help)\n")


def _chosen(argv: Sequence[str]) -> str | None:
    """The subcommand named in argv (the first argument that is not an option), if it is one."""
    for argument in argv:
        if not argument.startswith("-"):
            return argument if argument in SUBCOMMANDS else None
    return None


def join_negative_values(argv: Sequence[str]) -> list[str]:
    """`--robot-xy -5,-5` as `--robot-xy=-5,-5`: argparse takes a value that starts with '-' and is not a
    single number for an option of its own."""
    joined: list[str] = []
    for argument in argv:
        previous = joined[-1] if joined else ""
        if _NEGATIVE_NUMBERS.fullmatch(argument) and previous.startswith("--") and "=" not in previous:
            joined[-1] = f"{previous}={argument}"
        else:
            joined.append(argument)
    return joined


def build_parser(argv: Sequence[str] = ()) -> argparse.ArgumentParser:
    """The parser; only the subcommand `argv` names is registered in full, the others by name and summary."""
    parser = OneLineParser(prog="objsearch", description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--version", action="version", version=f"objsearch {__version__}")
    verbosity = parser.add_mutually_exclusive_group()
    verbosity.add_argument("-v", "--verbose", dest="log_level", action="store_const", const="debug",
                           help="log debug messages (--log-level debug)")
    verbosity.add_argument("-q", "--quiet", dest="log_level", action="store_const", const="warning",
                           help="log warnings and errors only (--log-level warning)")
    verbosity.add_argument("--log-level", choices=LOG_LEVELS, help="what to log, the web server's access log "
                                                                   "included (default info)")
    parser.set_defaults(log_level="info")
    subparsers = parser.add_subparsers(dest="command", required=True, metavar="SUBCOMMAND")
    chosen = _chosen(argv)
    for name, summary in SUBCOMMANDS.items():
        if name == chosen:
            importlib.import_module(f"executive.commands.{name}").register(subparsers)
        else:
            subparsers.add_parser(name, help=summary)
    return parser


def stdout_reader_gone() -> bool:
    """Whether standard output is a pipe (or socket) whose reader has gone: polling it reports an error."""
    try:
        descriptor = sys.stdout.fileno()
    except (AttributeError, OSError, ValueError):  # replaced by an object without a descriptor, or closed
        return False
    poller = select.poll()
    poller.register(descriptor, select.POLLOUT)
    return any(events & select.POLLERR for _, events in poller.poll(0))


def discard_stdout() -> None:
    """Standard output to /dev/null, so that the interpreter's last flush of what is still buffered for the
    reader that has gone raises nothing more at exit."""
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, sys.stdout.fileno())
    finally:
        os.close(devnull)


def main(argv: Sequence[str] | None = None) -> int:
    """The command line (`argv`, else sys.argv's); its exit code (the module's docstring)."""
    try:
        code = run_command(argv)
        sys.stdout.flush()  # so that a reader that has gone is met here, not in the interpreter's flush at exit
        return code
    except BrokenPipeError:
        if not stdout_reader_gone():
            raise
        discard_stdout()
        return EXIT_OUTPUT_GONE


def run_command(argv: Sequence[str] | None) -> int:
    with stop_signals() as signals:  # first, so that a Ctrl-C during the imports below is a clean stop too
        try:
            arguments = join_negative_values(sys.argv[1:] if argv is None else argv)
            parser = build_parser(arguments)
            try:
                args = parser.parse_args(arguments)
            except SystemExit as exit_request:  # --help (0) or a usage error (2, already printed)
                return int(exit_request.code or 0)
            logging.basicConfig(level=args.log_level.upper(),
                                format="%(asctime)s %(levelname)s %(name)s: %(message)s", datefmt="%H:%M:%S")
            return int(args.func(args) or 0)
        except InputError as error:
            print(f"error: {shorten_names(str(error))}", file=sys.stderr)
            return EXIT_BAD_INPUT
        except StopRequested as stop:
            print(f"stopped: {stop}", file=sys.stderr)
            return stop.exit_code
        except Exception:
            if signals.pending is None:
                raise
            broken = StopRequested(signals.pending)  # the signal broke something on its way (an import): a stop
            print(f"stopped: {broken}", file=sys.stderr)
            return broken.exit_code


if __name__ == "__main__":
    raise SystemExit(main())
