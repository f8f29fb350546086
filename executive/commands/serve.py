"""`serve`: the interactive mode (the paper's iPad interface) as a web application, on localhost by default.

Open the printed address in a browser (desktop, tablet or phone): ask for an object ("mug"), see where it may
be (floor, room, path cost, probability, expected utility, an image), pick a location or "search in order",
and watch the mission: the behaviour tree, the current action, the camera, the floor plan and the report.
The scenario gives the world (objects, the robot's start); the object comes from the request. One mission
runs at a time, in a process of its own; its run folder is DIR/NNNN-object (docs/interactive.md has the JSON API).
"""
from __future__ import annotations

import argparse
import logging
import socket
from pathlib import Path
from typing import TYPE_CHECKING

from executive.cli import SUBCOMMANDS
from executive.errors import InputError
from knowledge.package_data import SCENARIOS_PACKAGE, scenario_path, shipped_path

if TYPE_CHECKING:
    from executive.web.auth import AccessPolicy

log = logging.getLogger(__name__)

DEFAULT_SCENARIO = shipped_path(SCENARIOS_PACKAGE, "sandwich_mission.yaml")
EXPERIENCE_FILE = "experience.sqlite"
SHUTDOWN_GRACE = 3  # seconds open event streams get when the server stops


def register(subparsers: argparse._SubParsersAction) -> None:
    parser = subparsers.add_parser("serve", help=SUBCOMMANDS["serve"], description=__doc__,
                                   formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("--scenario", type=scenario_path, default=DEFAULT_SCENARIO, metavar="FILE",
                        help="the world: a mission scenario (a YAML file or a shipped scenario's name, as `run` "
                             "takes it); default: the sandwich mission's")
    parser.add_argument("--map", type=Path, metavar="FILE", help="building (YAML) or KnowRob map instead of the "
                                                                 "scenario's")
    parser.add_argument("--commonsense", type=Path, metavar="FILE", help="location tuples instead of the scenario's")
    parser.add_argument("--runs", type=Path, default=Path("runs/serve"), metavar="DIR",
                        help="where the missions' run folders go (default: runs/serve)")
    parser.add_argument("--host", default="127.0.0.1", help="address to listen on (default: 127.0.0.1, this "
                                                            "machine only; 0.0.0.0 for a tablet on the network)")
    parser.add_argument("--token", metavar="TOKEN",
                        help="the token clients must show (header, or ?token= in the first address, then a cookie); "
                             "required beyond loopback: made at start and printed once where not given")
    parser.add_argument("--port", type=int, default=8000, help="port (default 8000; 0: any free port)")
    parser.add_argument("--no-meshcat", dest="meshcat", action="store_false",
                        help="no 3-D Meshcat panel (it is on where DRAKE_ALLOW_NETWORK allows Meshcat)")
    parser.set_defaults(func=run)


def listening_socket(host: str, port: int) -> socket.socket:
    """Bind before anything is loaded, so that a busy port is a one-line error."""
    if not 0 <= port <= 65535:
        raise InputError(f"--port {port}: not a port number (0 to 65535)")
    try:
        infos = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM, flags=socket.AI_PASSIVE)
    except socket.gaierror as error:
        raise InputError(f"--host {host}: {error.strerror}") from None
    family, kind, proto, _, address = infos[0]
    sock = socket.socket(family, kind, proto)
    sock.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        sock.bind(address)
        sock.listen(socket.SOMAXCONN)  # clients of the printed address wait in the backlog until uvicorn runs
    except OSError as error:
        sock.close()
        raise InputError(f"--host {host} --port {port}: cannot listen there ({error.strerror})") from None
    return sock


def runs_directory(path: Path) -> Path:
    if path.exists() and not path.is_dir():
        raise InputError(f"--runs {path}: is a file, not a directory")
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as error:
        raise InputError(f"--runs {path}: cannot be created ({error.strerror})") from None
    return path


def access_policy(token: str | None, host: str) -> AccessPolicy:
    """`--token` if given; else none on loopback and a new one beyond it (web/auth.py)."""
    from executive.web.auth import AccessPolicy, is_loopback, new_token

    if token is None and not is_loopback(host):
        token = new_token()
    return AccessPolicy(token)


def run(args: argparse.Namespace) -> int:
    import uvicorn

    from executive.commands.knowledge_options import INPUT_ERRORS
    from executive.commands.run import meshcat_blocked
    from executive.web.app import ServeConfig, create_app
    from executive.web.missions import WorldSource
    from executive.web.serving import StoppingServer

    for option, path in (("--scenario", args.scenario), ("--map", args.map), ("--commonsense", args.commonsense)):
        if path is not None and not path.is_file():
            raise InputError(f"{option} {path}: no such file")
    if args.token is not None and not args.token.strip():
        raise InputError("--token: must not be empty")
    sock = listening_socket(args.host, args.port)
    runs = runs_directory(args.runs)
    meshcat = args.meshcat and meshcat_blocked() is None
    source = WorldSource(args.scenario.resolve(), args.map.resolve() if args.map else None,
                         args.commonsense.resolve() if args.commonsense else None, (runs / EXPERIENCE_FILE).resolve())
    access = access_policy(args.token, sock.getsockname()[0])
    try:
        app = create_app(ServeConfig(source, runs.resolve(), meshcat=meshcat, access=access))
    except INPUT_ERRORS as error:
        sock.close()
        raise InputError(str(error)) from None
    host, port = sock.getsockname()[:2]
    shown = f"[{host}]" if ":" in host else host
    address = f"http://{shown}:{port}/" + (f"?token={access.token}" if access.token else "")
    print(f"objsearch: serving {source.scenario.name} on {address} (runs in {runs}; "
          f"Meshcat {'on' if meshcat else 'off'}); Ctrl-C stops", flush=True)
    server = StoppingServer(uvicorn.Config(app, log_level=args.log_level, timeout_graceful_shutdown=SHUTDOWN_GRACE),
                            app.state.server.stopping)
    server.run(sockets=[sock])
    return 0

