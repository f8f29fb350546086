"""The options of a campaign (`sweep`, `eval --sim`): where its missions run and whether it resumes."""
from __future__ import annotations

import argparse
from pathlib import Path
from typing import Any, Collection

NOT_COMPARED = ("func", "command", "log_level", "workers", "ray", "resume")  # where and how, not what, it runs


def add_campaign_arguments(parser: argparse.ArgumentParser, directory_option: str) -> None:
    parser.add_argument("--ray", metavar="ADDRESS",
                        help="run the missions as Ray tasks: 'auto' starts a local Ray instance (with --workers "
                             "CPUs, default all), an address such as 10.0.0.5:6379 joins a running cluster "
                             "(`ray start --head`); needs the cluster extra (pip install '.[cluster]')")
    parser.add_argument("--resume", action="store_true",
                        help=f"continue the campaign in {directory_option} where it stopped: finished missions are "
                             f"kept, the others run (again) from scratch; the options must be those it was begun with")


def check_ray_address(address: str | None) -> None:
    """First of all (before the knowledge loads): a cluster that does not answer is bad input within seconds."""
    if address is not None and address != "auto":
        from executive.batch.campaign import check_reachable

        check_reachable(address)


def compared_options(args: argparse.Namespace, renamed: dict[str, str], ignored: Collection[str]) -> dict[str, Any]:
    """The command's options a resumed campaign must share with the one it continues (option -> value as given):
    all but where the missions run and the `ignored` ones; `renamed` maps a dest to its option (lam: --lambda)."""
    return {renamed.get(dest, "--" + dest.replace("_", "-")): str(value) if isinstance(value, Path) else value
            for dest, value in sorted(vars(args).items()) if dest not in (*NOT_COMPARED, *ignored)}
