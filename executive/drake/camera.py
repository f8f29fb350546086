"""The PR2's head cameras in Drake: a headless VTK renderer and an RGB-D sensor per camera of the robot profile.

As on TUM's PR2, the robot searches with a wide camera (the Kinect on its head, `SEARCH_CAMERA`) and
reads details with a narrow one (the high-definition Prosilica, `NARROW_CAMERA`): SIFT needs a cup's
6.6 cm logo to span about 75 px, which only the narrow camera gives at the head's distance to a
tabletop, but its view (about 0.5 x 0.7 m at 1 m) would take 13-26 images to search one top. The numbers
are knowledge/robot_profile.py's; each sensor renders only when an image is asked of it.
"""
from __future__ import annotations

import dataclasses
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


def add_renderer(scene_graph: SceneGraph, name: str = RENDERER_NAME) -> str:
    """Register a VTK render engine that works without a display (EGL); returns its name."""
    if not scene_graph.HasRenderer(name):
        scene_graph.AddRenderer(name, MakeRenderEngineVtk(RenderEngineVtkParams(backend="EGL")))
    return name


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
