"""A picture of an object class's model, rendered offscreen by Drake's VTK (EGL) from the project's SDF.

Run in a child process (executive/web/appearance.py): it imports pydrake and talks to the GPU driver, neither
of which the web server's process should risk. The object stands alone on a plain background, seen from
above the front like the head camera sees objects on a table, framed to the extent of its mesh.
"""
from __future__ import annotations

import math
import re
from pathlib import Path
from urllib.parse import unquote, urlparse

import cv2
import numpy as np

from executive.drake.object_classes import object_model_sdf
from executive.contract.world_spec import WorldObject

IMAGE_SIZE = 240  # pixels, square
FOV_Y = math.radians(30.0)
VIEW_DIRECTION = (1.0, -0.6, 0.8)  # from the object towards the camera: in front, a little aside, above
FRAME_MARGIN = 1.25  # the bounding sphere fills 1 / FRAME_MARGIN of the image height
BACKGROUND = (0.93, 0.94, 0.96)  # RGB in [0, 1], the page's panel colour


def mesh_extent(sdf: str) -> tuple[np.ndarray, float]:
    """Centre and bounding-sphere radius of the visual meshes an SDF names (OBJ files)."""
    vertices = []
    for uri in re.findall(r"<uri>([^<]+\.obj)</uri>", sdf):
        text = Path(unquote(urlparse(uri).path)).read_text(encoding="utf-8")
        vertices += [[float(v) for v in line.split()[1:4]] for line in text.splitlines() if line.startswith("v ")]
    points = np.asarray(vertices, dtype=float).reshape(-1, 3)
    low, high = points.min(axis=0), points.max(axis=0)
    return (low + high) / 2, float(np.linalg.norm(high - low) / 2)


def render_class_model(object_class: str, out: Path) -> Path:
    """Render `object_class`'s model (executive/drake/object_models.py; ObjectModelError if it has none) to
    the PNG `out`, written atomically."""
    from pydrake.geometry import (ClippingRange, ColorRenderCamera, DepthRange, DepthRenderCamera,
                                  MakeRenderEngineVtk, RenderCameraCore, RenderEngineVtkParams)
    from pydrake.math import RigidTransform
    from pydrake.multibody.plant import AddMultibodyPlantSceneGraph
    from pydrake.systems.framework import DiagramBuilder
    from pydrake.systems.sensors import CameraInfo, RgbdSensor

    from executive.drake.camera import look_at
    from executive.drake.models import make_parser

    sdf = object_model_sdf(WorldObject("model", object_class, (0.0, 0.0, 0.0)))
    centre, radius = mesh_extent(sdf)
    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlantSceneGraph(builder, time_step=0.0)
    scene_graph.AddRenderer("vtk", MakeRenderEngineVtk(RenderEngineVtkParams(
        backend="EGL", default_clear_color=np.asarray(BACKGROUND))))
    (model,) = make_parser(plant).AddModelsFromString(sdf, "sdf")
    plant.WeldFrames(plant.world_frame(), plant.GetFrameByName("body", model))
    plant.Finalize()
    distance = FRAME_MARGIN * radius / math.sin(FOV_Y / 2)
    direction = np.asarray(VIEW_DIRECTION) / np.linalg.norm(VIEW_DIRECTION)
    core = RenderCameraCore("vtk", CameraInfo(IMAGE_SIZE, IMAGE_SIZE, FOV_Y),
                            ClippingRange(0.01, 10.0 * distance), RigidTransform())
    sensor = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), look_at(centre + distance * direction, centre),
                                          ColorRenderCamera(core, False),
                                          DepthRenderCamera(core, DepthRange(0.02, 9.0 * distance))))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    rgba = sensor.color_image_output_port().Eval(sensor.GetMyContextFromRoot(context)).data
    out.parent.mkdir(parents=True, exist_ok=True)
    partial = out.with_name(f".{out.name}.partial.png")
    if not cv2.imwrite(str(partial), cv2.cvtColor(np.ascontiguousarray(rgba[:, :, :3]), cv2.COLOR_RGB2BGR)):
        raise OSError(f"cannot write {partial}")
    partial.replace(out)
    return out
