"""The PR2's head camera in Drake: a headless VTK renderer and a narrow-field RGB-D sensor.

The field of view imitates the PR2's high-definition Prosilica rather than its wide stereo pair:
logo matching with SIFT needs the cup's 6.6 cm label to span about 75 px or more, which this
camera gives up to about 0.9 m (the head's distance to a tabletop from a place in front of it);
at 1.1 m about 40% of logos, at 1.4 m most, go unrecognised. The price is a small view
(about 0.5 x 0.7 m at 1 m): look_points() tiles a tabletop with several looks.
"""
from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import Sequence

import numpy as np
from pydrake.geometry import (
    ClippingRange,
    ColorRenderCamera,
    DepthRange,
    DepthRenderCamera,
    MakeRenderEngineVtk,
    RenderCameraCore,
    RenderEngineVtkParams,
    SceneGraph,
)
from pydrake.math import RigidTransform, RotationMatrix
from pydrake.multibody.plant import MultibodyPlant
from pydrake.systems.framework import Context, DiagramBuilder
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from knowledge.robot_profile import PR2, CameraProfile

RENDERER_NAME = "vtk"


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
    """The robot profile's head camera (image size, field of view, ranges) as Drake wants it."""

    def camera_info(self) -> CameraInfo:
        return CameraInfo(self.width, self.height, self.fov_y)

    def intrinsics(self) -> CameraIntrinsics:
        return CameraIntrinsics.from_camera_info(self.camera_info())


HEAD_CAMERA = HeadCameraSpec(**dataclasses.asdict(PR2.camera))


@dataclass(frozen=True)
class CameraFrame:
    """One captured RGB-D image with what is needed to interpret it."""

    rgb: np.ndarray  # H x W x 3 uint8, RGB order
    depth: np.ndarray  # H x W float32 metres; inf or 0 where nothing is in range
    intrinsics: CameraIntrinsics
    X_WC: RigidTransform  # camera pose: z forward, x right, y down


def add_renderer(scene_graph: SceneGraph, name: str = RENDERER_NAME) -> str:
    """Register a VTK render engine that works without a display (EGL); returns its name."""
    if not scene_graph.HasRenderer(name):
        scene_graph.AddRenderer(name, MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
    return name


def add_head_camera(builder: DiagramBuilder, plant: MultibodyPlant, scene_graph: SceneGraph,
                    renderer_name: str, frame_name: str = "high_def_optical_frame",
                    spec: HeadCameraSpec = HEAD_CAMERA) -> RgbdSensor:
    """Mount an RGB-D sensor on `frame_name` (optical convention: z forward, x right, y down).

    Call after plant.Finalize(); wires the sensor to the scene graph's query port.
    """
    frame = plant.GetFrameByName(frame_name)
    parent_id = plant.GetBodyFrameIdOrThrow(frame.body().index())
    X_PB = frame.GetFixedPoseInBodyFrame()
    core = RenderCameraCore(renderer_name, spec.camera_info(), ClippingRange(spec.clip_near, spec.clip_far),
                            RigidTransform())
    sensor = RgbdSensor(parent_id, X_PB, ColorRenderCamera(core, False),
                        DepthRenderCamera(core, DepthRange(spec.depth_min, spec.depth_max)))
    sensor.set_name(f"head_camera_{frame_name}")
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


def look_points(eye: Sequence[float], centre: Sequence[float], extent: tuple[float, float], yaw: float = 0.0,
                spec: HeadCameraSpec = HEAD_CAMERA, overlap: float = 0.15) -> list[tuple[float, float, float]]:
    """Points to aim the head at, one image each, so that the images together cover a tabletop.

    The narrow head camera sees about 0.5 x 0.7 m of a table from a place in front of it, less
    than most tables; this tiles the horizontal rectangle `centre`, `extent` (depth along yaw,
    width across it) with views from `eye`: rows of equal depression angle, far row first, and
    in each row as many views across as the row's nearest edge needs.
    """
    eye_v, c = np.asarray(eye, float), np.asarray(centre, float)
    r0 = max(float(np.linalg.norm((c - eye_v)[:2])), 1e-6)
    forward = (c - eye_v)[:2] / r0
    across = np.array([-forward[1], forward[0]])
    cy, sy = math.cos(yaw), math.sin(yaw)
    corners = np.array([[cy * dx - sy * dy, sy * dx + cy * dy] for dx in (-extent[0] / 2, extent[0] / 2)
                        for dy in (-extent[1] / 2, extent[1] / 2)])
    a, b = corners @ across, corners @ forward
    h = float(eye_v[2] - c[2])
    near_r, far_r = max(r0 + float(b.min()), 0.1), max(r0 + float(b.max()), 0.1)
    dep_near, dep_far = math.atan2(h, near_r), math.atan2(h, far_r)
    rows = max(1, math.ceil((dep_near - dep_far) / (spec.fov_y * (1 - overlap))))
    points = []
    for k in range(rows):
        depression = dep_far + (k + 0.5) * (dep_near - dep_far) / rows
        row_r = h / math.tan(depression) if abs(depression) > 1e-6 else far_r
        band_near_r = h / math.tan(depression + spec.fov_y / 2) if depression + spec.fov_y / 2 > 1e-6 else row_r
        reach = math.hypot(h, max(min(band_near_r, row_r), 0.1))  # distance to the row's nearest edge
        n = max(1, math.ceil((float(a.max() - a.min())) / (2 * reach * math.tan(spec.fov_x / 2) * (1 - overlap))))
        for u in a.min() + (a.max() - a.min()) * (np.arange(n) + 0.5) / n:
            v = row_r - r0
            points.append((float(c[0] + u * across[0] + v * forward[0]),
                           float(c[1] + u * across[1] + v * forward[1]), float(c[2])))
    return points
