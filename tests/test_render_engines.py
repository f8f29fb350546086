"""The cameras' render engines (executive/drake/camera.py) and the X display Gl needs (executive/drake/display.py):
a headless process gets a private Xvfb that ends with it; Gl and VTK render a scene alike, and the detectors
find the same objects in the same places on either's images."""
from __future__ import annotations

import math
import os
import shutil
import time
from pathlib import Path

import numpy as np
import pytest

from tests.drake_helpers import EVERY_CLASS_ON_A_TABLE as OBJECTS, TABLETOP_HEIGHT as TABLE_TOP, run_in_child


needs_xvfb = pytest.mark.skipif(shutil.which("Xvfb") is None,
                                reason="Xvfb is not installed (scripts/bootstrap.sh installs it as root)")


def _gone(pid: int, timeout_s: float = 10.0) -> bool:
    deadline = time.monotonic() + timeout_s
    while time.monotonic() < deadline:
        try:
            state = Path(f"/proc/{pid}/stat").read_text().split(")")[-1].split()[0]
        except FileNotFoundError:
            return True
        if state == "Z":  # exited, not yet reaped by whoever adopted it
            return True
        time.sleep(0.05)
    return False


def show_display(out: Path) -> None:
    """Write the display this process renders on, whether it started it, $DISPLAY and its Xvfb's pid."""
    from executive.drake import display

    shown = display.x_display()
    assert shown is display.x_display()  # one per process
    out.write_text(f"{shown.name} {shown.private} {os.environ['DISPLAY']} {display._xvfb.pid}")


@needs_xvfb
@pytest.mark.parametrize("display", [None, ":4711"], ids=["no DISPLAY", "a DISPLAY that does not answer"])
def test_a_headless_process_renders_on_a_private_xvfb_that_ends_with_it(tmp_path, display):
    child = run_in_child(show_display, tmp_path / "shown", DISPLAY=display)
    assert child.returncode == 0, child.stderr
    name, private, variable, pid = (tmp_path / "shown").read_text().split()
    assert name.startswith(":") and name != display and private == "True" and variable == name
    assert _gone(int(pid)), "the private Xvfb outlived the process that started it"


def fork_onto_display(out: Path) -> None:
    """Fork after taking a display; write whether the child renders on the parent's (0) or not."""
    from executive.drake.display import _connect, x_display

    parent = x_display().name
    child = os.fork()
    if child == 0:
        os._exit(0 if os.environ["DISPLAY"] == parent and _connect(parent) else 3)
    out.write_text(str(os.waitstatus_to_exitcode(os.waitpid(child, 0)[1])))


@needs_xvfb
def test_a_forked_child_renders_on_its_parent_s_display(tmp_path):
    child = run_in_child(fork_onto_display, tmp_path / "status", DISPLAY=None)
    assert child.returncode == 0, child.stderr
    assert (tmp_path / "status").read_text() == "0"


def fork_after_gl(out: Path) -> None:
    """Make a Gl scene, fork, and in the child make another: write what the child reports."""
    from benchmarks import support as bench_support

    bench_support.build_tabletop_scene([]).capture()
    reader, writer = os.pipe()
    child = os.fork()
    if child == 0:
        os.close(reader)
        try:
            bench_support.build_tabletop_scene([]).capture()
            message = "rendered"
        except Exception as error:  # noqa: BLE001 - the child reports whatever it met
            message = f"{type(error).__name__}: {error}"
        os.write(writer, message.encode())
        os._exit(0)
    os.close(writer)
    os.waitpid(child, 0)
    out.write_text(os.read(reader, 4096).decode())


@needs_xvfb
def test_a_child_forked_after_gl_is_told_so_instead_of_hanging(tmp_path):
    """Mesa's GL state does not survive a fork (the child would wait forever on the parent's llvmpipe threads)."""
    child = run_in_child(fork_after_gl, tmp_path / "said", timeout_s=120, OBJSEARCH_RENDER_ENGINE=None)
    assert child.returncode == 0, child.stderr
    assert (tmp_path / "said").read_text().startswith(
        "GlAfterFork: this process was forked from one that renders with RenderEngineGl")


def choose_engine(out: Path) -> None:
    """Write the engine this process picks, then what asking for Gl says."""
    from executive.drake.camera import render_engine
    from executive.errors import InputError

    lines = [render_engine()]
    try:
        render_engine("gl")
    except (InputError, ValueError) as error:
        lines.append(f"{type(error).__name__}: {error}")
    out.write_text("\n".join(lines))


def test_an_unknown_engine_or_gl_without_any_display_is_refused_in_one_line(tmp_path):
    from executive.drake.camera import render_engine
    from executive.errors import InputError

    with pytest.raises(InputError, match=r"^OBJSEARCH_RENDER_ENGINE=ogre: not a render engine \(one of gl, vtk\)$"):
        render_engine("ogre")
    # no X server and no Xvfb on the PATH: VTK is the fallback
    headless = {"DISPLAY": None, "PATH": str(tmp_path), "OBJSEARCH_RENDER_ENGINE": None}
    fallback = run_in_child(choose_engine, tmp_path / "fallback", **headless)
    assert fallback.returncode == 0, fallback.stderr
    assert "no X display and no Xvfb" in fallback.stderr
    assert (tmp_path / "fallback").read_text().splitlines() == [
        "vtk", "ValueError: this process renders with vtk; gl needs a process of its own"]
    # ... and Gl asked for there cannot be had
    refused = run_in_child(choose_engine, tmp_path / "refused", **{**headless, "OBJSEARCH_RENDER_ENGINE": "gl"})
    assert refused.returncode != 0
    assert ("InputError: OBJSEARCH_RENDER_ENGINE=gl: no X display answers and Xvfb is not installed"
            in refused.stderr)


# -- the same scene through both engines -----------------------------------------------------------------
# One process renders with one engine (their OpenGL contexts do not mix): this one with Gl, a child with VTK.

VIEWS = [(0.9, 0.0), (1.6, -0.3), (2.1, 0.2)]  # head distance (m), azimuth (rad)
CAMERAS = ("search", "narrow")


def render_views(out: Path) -> None:
    """Each view of OBJECTS through each head camera, rendered by this process's engine, saved to the .npz `out`."""
    from benchmarks import support as bench_support

    scene = bench_support.build_tabletop_scene(OBJECTS)
    frames = {}
    for k, (distance, azimuth) in enumerate(VIEWS):
        scene.point_camera(bench_support.head_view((0.9, 0.0, TABLE_TOP + 0.06), distance, azimuth=azimuth))
        for camera in CAMERAS:
            frame = scene.capture(camera)
            frames.update({f"{k}_{camera}_rgb": frame.rgb, f"{k}_{camera}_depth": frame.depth,
                           f"{k}_{camera}_K": frame.intrinsics.K, f"{k}_{camera}_X_WC": frame.X_WC.GetAsMatrix4()})
    np.savez(out, **frames)


@pytest.fixture(scope="module")
def frames(tmp_path_factory):
    from executive.drake.camera import GL, VTK, render_engine

    if render_engine() != GL:
        pytest.skip("no X display or Xvfb for RenderEngineGl")
    out = tmp_path_factory.mktemp("engines")
    render_views(out / "gl.npz")
    child = run_in_child(render_views, out / "vtk.npz", OBJSEARCH_RENDER_ENGINE=VTK)
    assert child.returncode == 0, child.stderr
    return {engine: dict(np.load(out / f"{engine}.npz")) for engine in (GL, VTK)}


@pytest.mark.drake
@pytest.mark.parametrize("view", range(len(VIEWS)))
@pytest.mark.parametrize("camera", CAMERAS)
def test_gl_and_vtk_render_a_scene_alike(frames, view, camera):
    """Same light, same materials, same depth: the images differ only at silhouette edges (VTK's FXAA)."""
    gl, vtk = (frames[engine] for engine in ("gl", "vtk"))
    key = f"{view}_{camera}"
    difference = np.abs(gl[f"{key}_rgb"].astype(int) - vtk[f"{key}_rgb"].astype(int)).max(axis=2)
    assert difference.mean() < 2.0 and (difference > 40).mean() < 0.02, difference.mean()
    gl_depth, vtk_depth = gl[f"{key}_depth"], vtk[f"{key}_depth"]
    assert np.array_equal(np.isfinite(gl_depth), np.isfinite(vtk_depth))
    finite = np.isfinite(gl_depth)
    assert np.abs(gl_depth[finite] - vtk_depth[finite]).max() < 1e-3


@pytest.mark.drake
@pytest.mark.parametrize("view", range(len(VIEWS)))
def test_the_detectors_find_the_same_objects_on_either_engine_s_images(frames, view):
    from executive.drake.object_classes import CLASSES
    from executive.drake.perception import Perceiver
    from executive.contract.robot import ObjectQuery

    perceiver = Perceiver()
    key = f"{view}_search"
    for query_class in CLASSES:
        found = {}
        for engine, frame in frames.items():
            found[engine] = sorted((d.object_class, d.position) for d in perceiver.detect(
                frame[f"{key}_rgb"], frame[f"{key}_depth"], frame[f"{key}_K"], frame[f"{key}_X_WC"],
                ObjectQuery(query_class), read_logos=False))
        assert [c for c, _ in found["gl"]] == [c for c, _ in found["vtk"]] != [], query_class
        for (_, a), (_, b) in zip(found["gl"], found["vtk"]):
            assert math.dist(a, b) < 0.01, (query_class, a, b)
