"""Render the README's picture of the PR2 in the building: the sandwich mission's start, seen from inside its room.

The world is the one a mission simulates (executive/drake/world.py: the building, the robot where the scenario
starts it, the scenario's objects), rendered by the cameras' engine from a camera standing in the start room behind
the robot and to one side, looking at it.

    .venv/bin/python scripts/render_robot.py [SCENARIO] [--out docs/figures/pr2_in_building.png]
"""
from __future__ import annotations

import argparse
import math
from pathlib import Path

import cv2
import numpy as np
from pydrake.geometry import ClippingRange, ColorRenderCamera, DepthRange, DepthRenderCamera, RenderCameraCore
from pydrake.math import RigidTransform
from pydrake.multibody.plant import AddMultibodyPlant, MultibodyPlantConfig
from pydrake.systems.framework import DiagramBuilder
from pydrake.systems.sensors import CameraInfo, RgbdSensor

from executive.drake.camera import add_renderer, capture, look_at
from executive.drake.world import build_world, set_initial_state
from executive.mission.scenario import load_scenario, open_knowledge, resolve
from knowledge.building_geometry import room_rect
from knowledge.model import Pose
from knowledge.package_data import scenario_path

WIDTH, HEIGHT, FOV_Y = 960, 600, math.radians(55)
CAMERA_DISTANCE = 3.4  # m from the robot's base, on the floor plan
EYE_HEIGHT = 2.4  # m above the floor
WALL_CLEARANCE = 0.3  # m the camera keeps from the room's walls
ROBOT_CENTRE_HEIGHT = 0.8  # m above the floor: where the camera aims (the PR2's torso)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("scenario", nargs="?", default="sandwich_mission", type=scenario_path)
    parser.add_argument("--out", type=Path, default=Path("docs/figures/pr2_in_building.png"))
    args = parser.parse_args()
    scenario = load_scenario(args.scenario)
    mission = resolve(scenario, open_knowledge(scenario))
    semantic_map, start = mission.kb.map, mission.start
    level = semantic_map.level_by_floor(start.floor)
    room = room_rect(semantic_map.room_at(Pose(start.x, start.y, level.pose.z + 0.5)))

    builder = DiagramBuilder()
    plant, scene_graph = AddMultibodyPlant(MultibodyPlantConfig(time_step=0.001), builder)
    world = build_world(plant, semantic_map, mission.world_objects)
    renderer = add_renderer(scene_graph)
    # behind the robot and to one side, so that it is seen with what it faces; inside the room, clear of its walls
    def inside(xy: tuple[float, float]) -> bool:
        return (room.x_min + WALL_CLEARANCE <= xy[0] <= room.x_max - WALL_CLEARANCE
                and room.y_min + WALL_CLEARANCE <= xy[1] <= room.y_max - WALL_CLEARANCE)

    bearings = [start.yaw + math.pi + side for side in (math.radians(40), -math.radians(40), math.pi / 2, -math.pi / 2)]
    spots = [(start.x + CAMERA_DISTANCE * math.cos(b), start.y + CAMERA_DISTANCE * math.sin(b)) for b in bearings]
    corner = next((spot for spot in spots if inside(spot)),
                  (min(max(spots[0][0], room.x_min + WALL_CLEARANCE), room.x_max - WALL_CLEARANCE),
                   min(max(spots[0][1], room.y_min + WALL_CLEARANCE), room.y_max - WALL_CLEARANCE)))
    eye = (*corner, level.pose.z + EYE_HEIGHT)
    target = (start.x, start.y, level.pose.z + ROBOT_CENTRE_HEIGHT)
    core = RenderCameraCore(renderer, CameraInfo(WIDTH, HEIGHT, FOV_Y), ClippingRange(0.05, 60.0), RigidTransform())
    sensor = builder.AddSystem(RgbdSensor(scene_graph.world_frame_id(), look_at(eye, target),
                                          ColorRenderCamera(core, False), DepthRenderCamera(core, DepthRange(0.06, 59.0))))
    builder.Connect(scene_graph.get_query_output_port(), sensor.query_object_input_port())
    diagram = builder.Build()
    context = diagram.CreateDefaultContext()
    set_initial_state(world, plant.GetMyMutableContextFromRoot(context), level.pose.z, start.x, start.y, start.yaw)
    frame = capture(sensor, context)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    cv2.imwrite(str(args.out), cv2.cvtColor(np.ascontiguousarray(frame.rgb), cv2.COLOR_RGB2BGR))
    print(f"{args.out}: {WIDTH} x {HEIGHT}, from {np.round(eye, 2).tolist()} towards the robot at "
          f"{np.round(target, 2).tolist()}")


if __name__ == "__main__":
    main()
