"""The PR2's head cameras in Drake: a headless renderer and an RGB-D sensor per camera of the robot profile.

As on TUM's PR2, the robot searches with a wide camera (the Kinect on its head, `SEARCH_CAMERA`) and
reads details with a narrow one (the high-definition Prosilica, `NARROW_CAMERA`): SIFT needs a cup's
6.6 cm logo to span about 75 px, which only the narrow camera gives at the head's distance to a
tabletop, but its view (about 0.5 x 0.7 m at 1 m) would take 13-26 images to search one top. The numbers
are knowledge/robot_profile.py's; each sensor renders only when an image is asked of it.

The renderer is Drake's RenderEngineGl where an X display can be had (executive/drake/display.py starts a
private Xvfb on a headless machine), else RenderEngineVtk on EGL. Both shade with the same camera-borne
light and the same materials; Gl's frame is the cheaper (Mesa's llvmpipe, 640x480 RGB-D, quiet machine:
about 21 against 26 ms in the building, 17-20 against 27-30 ms on the tabletop; benchmarks/bench_sim.py),
because VTK's colour pass always runs FXAA and its depth pass encodes depth in colour and decodes it on the
CPU. Gl's images differ from VTK's only at silhouette edges (no FXAA): the detectors are checked on both
(tests/test_render_engines.py). `OBJSEARCH_RENDER_ENGINE=vtk` (or `gl`) forces one.
"""
from __future__ import annotations

import dataclasses
import logging
import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineGl,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineGlParams,
    RenderEngineVtkParams,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, DiagramBuilder
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from executive.drake.display import note_gl_engine, x_display
from executive.errors import InputError
from knowledge.robot_profile import PR2, CameraProfile

log = logging.getLogger(__name__)

RENDERER_NAME = "head_cameras"
GL, VTK = "gl", "vtk"
RENDER_ENGINES = (GL, VTK)
RENDER_ENGINE_VARIABLE = "OBJSEARCH_RENDER_ENGINE"
_process_engine: str | None = None  # the engine this process renders with, once it has chosen (render_engine)


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics of a camera image (pixels)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @classmethod
    def from_camera_info(cls, info: CameraInfo) -> "CameraIntrinsics":
        return cls(info.width(), info.height(), info.focal_x(), info.focal_y(), info.center_x(), info.center_y())


@dataclass(frozen=True)
class HeadCameraSpec(CameraProfile):
    """A head camera of the robot profile (image size, field of view, ranges) as Drake wants it."""

    def camera_info(self) -> CameraInfo:
        return CameraInfo(self.width, self.height, self.fov_y)

    def intrinsics(self) -> CameraIntrinsics:
        return CameraIntrinsics.from_camera_info(self.camera_info())


SEARCH_CAMERA = HeadCameraSpec(**dataclasses.asdict(PR2.search_camera))
NARROW_CAMERA = HeadCameraSpec(**dataclasses.asdict(PR2.camera))


@dataclass(frozen=True)
class CameraFrame:
    """One captured RGB-D image with what is needed to interpret it."""

    rgb: np.ndarray  # H x W x 3 uint8, RGB order
    depth: np.ndarray  # H x W float32 metres; inf or 0 where nothing is in range
    intrinsics: CameraIntrinsics
    X_WC: RigidTransform  # camera pose: z forward, x right, y down


def render_engine(requested: str | None = None) -> str:
    """The engine this process renders with: `requested`, else $OBJSEARCH_RENDER_ENGINE, else Gl where an X
    display can be had and VTK (EGL) where not. Gl asked for where no display can be had is an InputError.

    The first answer holds for the whole process: VTK's EGL context and Gl's GLX one cannot both be current
    in one process (VTK then fails to make its context current), so asking for the other is a ValueError."""
    choice = requested or os.environ.get(RENDER_ENGINE_VARIABLE) or None
    if choice is not None and choice not in RENDER_ENGINES:
        raise InputError(f"{RENDER_ENGINE_VARIABLE}={choice}: not a render engine (one of {', '.join(RENDER_ENGINES)})")
    global _process_engine
    if _process_engine is None:
        _process_engine = _available_engine(choice)
    if choice is not None and choice != _process_engine:
        raise ValueError(f"this process renders with {_process_engine}; {choice} needs a process of its own")
    return _process_engine


def _available_engine(choice: str | None) -> str:
    if choice == VTK:
        return VTK
    if x_display() is not None:
        return GL
    if choice == GL:
        raise InputError(f"{RENDER_ENGINE_VARIABLE}=gl: no X display answers and Xvfb is not installed "
                         "(apt-get install xvfb, or unset it to render with VTK)")
    log.warning("no X display and no Xvfb (apt-get install xvfb): the cameras render with VTK (EGL), "
                "1.3 to 1.6 times as long per frame")
    return VTK


def add_renderer(scene_graph: SceneGraph, name: str = RENDERER_NAME, engine: str | None = None) -> str:
    """Register the cameras' render engine (render_engine(engine)) on `scene_graph`; returns its name.

    Gl refuses some geometry VTK draws (a glTF mesh without normals: Drake's own PR2 description); a world
    with such geometry renders with VTK, and so does the rest of the process (one engine per process)."""
    if scene_graph.HasRenderer(name):
        return name
    if render_engine(engine) == GL:
        note_gl_engine()
        try:
            scene_graph.AddRenderer(name, MakeRenderEngineGl(RenderEngineGlParams()))
            return name
        except RuntimeError as refusal:
            if scene_graph.HasRenderer(name):
                scene_graph.RemoveRenderer(name)
            _fall_back_to_vtk(str(refusal).splitlines()[0])
    scene_graph.AddRenderer(name, MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
    return name


def _fall_back_to_vtk(reason: str) -> None:
    global _process_engine
    log.warning("the cameras render with VTK (EGL): RenderEngineGl refuses this world (%s)", reason)
    _process_engine = VTK


def add_head_camera(builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph,
                    renderer_name: str, spec: HeadCameraSpec, frame_name: str | None = None) -> RgbdSensor:
    """Mount an RGB-D sensor with `spec`'s intrinsics on `frame_name` (default: the spec's own frame;
    optical convention: z forward, x right, y down).

    Call after plant.Finalize(); wires the sensor to the scene graph's query port.
    """
    frame_name = frame_name or spec.frame
    frame = plant.GetFrameByName(frame_name)
    parent_id = plant.GetBodyFrameIdOrThrow(frame.body().index())
    X_PB = frame.GetFixedPoseInBodyFrame()
    core = RenderCameraCore(renderer_name, spec.camera_info(), ClippingRange(spec.clip_near, spec.clip_far),
                            RigidTransform())
    sensor = RgbdSensor(parent_id, X_PB, ColorRenderCamera(core, False),
                        DepthRenderCamera(core, DepthRange(spec.depth_min, spec.depth_max)))
    sensor.set_name(f"head_camera_{spec.frame}")
    builder.AddSystem(sensor)
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    return sensor


def capture(sensor: RgbdSensor, root_context: Context) -> CameraFrame:
    """Render the sensor's colour and depth images in the current state of `root_context`."""
    context = sensor.GetMyContextFromRoot(root_context)
    rgba = sensor.color_image_output_port().Eval(context).data
    depth = sensor.depth_image_32F_output_port().Eval(context).data[:, :, 0]
    X_WC = sensor.body_pose_in_world_output_port().Eval(context)
    info = sensor.GetColorRenderCamera(context).core().intrinsics()
    return CameraFrame(np.array(rgba[:, :, :3]), np.array(depth), CameraIntrinsics.from_camera_info(info), X_WC)


def look_at(eye: Sequence[float], target: Sequence[float]) -> RigidTransform:
    """Camera pose at `eye` looking at `target` (optical frame: z forward, x right, y down)."""
    eye_v, target_v = np.asarray(eye, float), np.asarray(target, float)
    z = target_v - eye_v
    z /= np.linalg.norm(z)
    x = np.cross(z, [0.0, 0.0, 1.0])
    x /= np.linalg.norm(x)
    return RigidTransform(RotationMatrix(np.column_stack([x, np.cross(z, x), z])), eye_v)
