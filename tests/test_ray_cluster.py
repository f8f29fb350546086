"""A real two-node Ray cluster on this machine, and losing a node mid-mission.

Each node runs in a network namespace of its own (joined by a veth pair, nothing else reachable) with a working
and temporary directory of its own: the head (and the campaign's driver, which Ray wants on a node of the
cluster) in one, the second node in the other, so the missions there see nothing of the campaign's directory and
reach the head only over the cluster's sockets. A small real sweep runs across both; once a mission is running
on the second node, every process of its namespace is killed (SIGKILL). The campaign must finish on the head
with every sample recorded once and the outcomes equal to a local run of the same samples.

Needs root (ip netns) and Ray; CI runs it (`-m cluster`), a few minutes on 2 cores.
"""
from __future__ import annotations

import json
import os
import shutil
import signal
import sqlite3
import subprocess
import sys
import tempfile
import time
from contextlib import closing
from dataclasses import dataclass
from pathlib import Path

import pytest

from executive.batch.campaign import STORE
from test_campaign import comparable
from tests.drake_helpers import run_executive

pytestmark = [pytest.mark.cluster, pytest.mark.drake, pytest.mark.ray]

PROJECT_ROOT = Path(__file__).resolve().parents[1]
SUBNET = "10.231.{}.{}"  # a /30 per namespace pair, off any network the machine is on
GCS_PORT = 6391
SWEEP = ["sweep", "--object", "Cup", "--samples", "4", "--seed", "0", "--order", "oracle", "--max-sim-time", "30"]
START_TIMEOUT = 180.0
SWEEP_TIMEOUT = 900.0


@dataclass
class Node:
    namespace: str
    address: str
    directory: Path

    def run(self, *command: str, **options) -> subprocess.CompletedProcess:
        return subprocess.run(["ip", "netns", "exec", self.namespace, *command], **options)

    def popen(self, *command: str, **options) -> subprocess.Popen:
        return subprocess.Popen(["ip", "netns", "exec", self.namespace, *command], **options)

    def pids(self) -> list[int]:
        listed = subprocess.run(["ip", "netns", "pids", self.namespace], capture_output=True, text=True)
        return [int(pid) for pid in listed.stdout.split()]

    def kill_all(self) -> None:
        """SIGKILL every process of this namespace (only this test's: it made the namespace)."""
        for _ in range(20):
            pids = self.pids()
            if not pids:
                return
            for pid in pids:
                try:
                    os.kill(pid, signal.SIGKILL)
                except ProcessLookupError:
                    pass
            time.sleep(0.2)


def _ip(*arguments: str, namespace: str | None = None) -> None:
    prefix = ["ip", "netns", "exec", namespace] if namespace else []
    subprocess.run([*prefix, "ip", *arguments], check=True, capture_output=True)


def _environment(node: Node) -> dict[str, str]:
    return {**os.environ, "DRAKE_ALLOW_NETWORK": "none", "RAY_USAGE_STATS_ENABLED": "0", "TMPDIR": str(node.directory),
            "HOME": str(node.directory)}


@pytest.fixture(scope="module")
def cluster():
    """Two namespaces joined by a veth pair; the head in the first, a second node in the other (1 CPU each)."""
    if os.geteuid() != 0 or shutil.which("ip") is None:
        pytest.skip("needs root and iproute2 (network namespaces)")
    pytest.importorskip("ray")
    ray = str(Path(sys.executable).with_name("ray"))
    tag = f"os{os.getpid() % 100000}"
    # short directories: Ray's session sockets live under them, and a Unix socket's path has 107 characters at most
    head = Node(f"{tag}-head", SUBNET.format(0, 1), Path(tempfile.mkdtemp(prefix="osh-")))
    second = Node(f"{tag}-node", SUBNET.format(0, 2), Path(tempfile.mkdtemp(prefix="osn-")))
    created: list[str] = []
    try:
        for node in (head, second):
            _ip("netns", "add", node.namespace)
            created.append(node.namespace)
            _ip("link", "set", "lo", "up", namespace=node.namespace)
        _ip("link", "add", f"{tag}h", "netns", head.namespace, "type", "veth", "peer", "name", f"{tag}n",
            "netns", second.namespace)
        for node, link in ((head, f"{tag}h"), (second, f"{tag}n")):
            _ip("addr", "add", f"{node.address}/30", "dev", link, namespace=node.namespace)
            _ip("link", "set", link, "up", namespace=node.namespace)
            _ip("route", "add", "default", "dev", link, namespace=node.namespace)  # how Ray finds its node's IP
        # Ray's token authentication: one token, made on the head, put on every node (in its own HOME)
        subprocess.run([ray, "get-auth-token", "--generate"], env=_environment(head), check=True, capture_output=True)
        (second.directory / ".ray").mkdir()
        shutil.copy(head.directory / ".ray" / "auth_token", second.directory / ".ray" / "auth_token")
        started = time.monotonic()
        for node, role in ((head, ["--head", f"--port={GCS_PORT}", "--include-dashboard=false"]),
                           (second, [f"--address={head.address}:{GCS_PORT}"])):
            result = node.run(ray, "start", *role, f"--node-ip-address={node.address}", "--num-cpus=1",
                              "--disable-usage-stats", cwd=node.directory, env=_environment(node),
                              capture_output=True, text=True, timeout=START_TIMEOUT)
            assert result.returncode == 0, result.stdout + result.stderr
        yield head, second, time.monotonic() - started
    finally:
        for node in (second, head):
            if node.namespace in created:
                node.kill_all()
                subprocess.run(["ip", "netns", "del", node.namespace], capture_output=True)
            shutil.rmtree(node.directory, ignore_errors=True)


def _scratch_missions(node: Node) -> list[Path]:
    """The missions running in a Ray task on `node` (their scratch run directories, once they log events)."""
    return sorted(node.directory.glob("objsearch-campaign-*/sample-*/events.jsonl"))


def _store_rows(out: Path) -> list[tuple]:
    with closing(sqlite3.connect(f"{(out / STORE).as_uri()}?mode=ro", uri=True)) as connection:
        return connection.execute("SELECT key, attempts FROM missions ORDER BY key").fetchall()


def test_a_sweep_across_two_nodes_finishes_on_the_head_when_the_other_dies_mid_mission(cluster, tmp_path):
    head, second, start_seconds = cluster
    out = tmp_path / "cluster"
    started = time.monotonic()
    driver = head.popen(sys.executable, "-m", "executive", *SWEEP, "--ray", f"{head.address}:{GCS_PORT}",
                        "--out", str(out), cwd=PROJECT_ROOT, env=_environment(head),
                        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        deadline = time.monotonic() + SWEEP_TIMEOUT
        while not _scratch_missions(second):  # a mission under way on the second node
            assert driver.poll() is None, driver.communicate()
            assert time.monotonic() < deadline, "no mission ever ran on the second node"
            time.sleep(0.2)
        killed_mission = _scratch_missions(second)[0].parent.name
        killed_at = time.monotonic() - started
        second.kill_all()
        stdout, stderr = driver.communicate(timeout=SWEEP_TIMEOUT)
    finally:
        if driver.poll() is None:
            driver.kill()
    cluster_seconds = time.monotonic() - started
    assert driver.returncode == 0, stderr[-3000:]

    local_started = time.monotonic()
    local = run_executive(*SWEEP, "--workers", "2", "--out", str(tmp_path / "local"))
    local_seconds = time.monotonic() - local_started
    assert local.returncode == 0, local.stderr

    on_cluster = json.loads((out / "sweep.json").read_text())
    assert comparable(on_cluster) == comparable(json.loads((tmp_path / "local" / "sweep.json").read_text()))
    rows = _store_rows(out)
    assert [key for key, _ in rows] == [f"sample-{k:04d}" for k in range(4)]  # every sample recorded, once
    assert killed_mission in {key for key, _ in rows}
    assert (out / killed_mission / "report.json").is_file()  # its run directory came back whole from the head
    print(json.dumps({"cluster_start_s": round(start_seconds, 1), "killed": killed_mission,
                      "killed_after_s": round(killed_at, 1), "cluster_sweep_s": round(cluster_seconds, 1),
                      "local_sweep_s": round(local_seconds, 1), "outcomes": on_cluster["outcomes"]}))
