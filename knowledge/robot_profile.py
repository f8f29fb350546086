"""The robot's physical numbers in one place: footprint, arm reach, head camera, standoffs.

Everything that depends on the robot's body reads it from here — the building loader (where places
stand, which doors the robot can pass), the occupancy grid (the footprint it plans with), the trees
(how close to stand, when a logo is worth a closer look) and the simulation (the camera it renders,
where it presses the elevator's call panel). Values are those of the project's PR2
(drake_models/pr2/pr2.urdf); tests/test_robot_profile.py checks them against the model's kinematics,
so a changed model cannot silently disagree with the numbers the planners use.

Derived figures (the widest turning circle, the narrowest passable door, the place standoff) are
properties, computed from the measured ones rather than stored beside them.
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True)
class Footprint:
    """The base's outline on the floor: a rectangle centred on the base frame, x forward."""

    length: float  # along the base's x axis (m)
    width: float  # along its y axis (m)
    margin: float  # clearance the planners keep between the outline and any obstacle (m)

    @property
    def circumscribed_radius(self) -> float:
        """Half the diagonal: the circle the base sweeps turning on the spot."""
        return math.hypot(self.length, self.width) / 2

    @property
    def inscribed_radius(self) -> float:
        return min(self.length, self.width) / 2

    @property
    def symmetry(self) -> float:
        """The smallest rotation that maps the outline onto itself (a square: a quarter turn)."""
        return math.pi / 2 if math.isclose(self.length, self.width) else math.pi

    def min_passage(self, resolution: float) -> float:
        """The narrowest opening the grid planner can take the base through, head on.

        The base needs its width plus the margin on both sides; on a grid of cell centres
        `resolution` apart, an opening is only certain to hold a free centre line if it leaves at
        least one cell of play beyond that.
        """
        return self.width + 2 * self.margin + resolution


@dataclass(frozen=True)
class ArmProfile:
    """One arm's kinematic envelope (the right arm; the left mirrors it in y)."""

    shoulder_xy: tuple[float, float]  # shoulder-lift axis in the base frame (m)
    shoulder_height: float  # shoulder-lift axis above the floor with the torso down (m)
    reach: float  # shoulder-lift axis to the tool frame, arm stretched (m)
    torso_travel: tuple[float, float]  # torso lift joint range (m)
    upper_arm: float  # shoulder-lift axis to the elbow-flex axis (m)
    forearm: float  # elbow-flex axis to the wrist-flex axis (m)
    elbow_flex_limit: float  # how far the elbow folds from straight (rad; the joint's range is [-limit, 0])

    @property
    def hand(self) -> float:
        """Wrist-flex axis to the tool frame: what the stretched arm reaches beyond the forearm."""
        return self.reach - self.upper_arm - self.forearm

    @property
    def folded_reach(self) -> float:
        """The nearest the tool frame comes to the shoulder with the elbow folded to its limit and the
        wrist straight: inside it, a grasp pointing away from the shoulder cannot be held."""
        inner_angle = math.pi - self.elbow_flex_limit  # between the upper arm and the forearm
        wrist = math.sqrt(self.upper_arm ** 2 + self.forearm ** 2
                          - 2 * self.upper_arm * self.forearm * math.cos(inner_angle))
        return wrist + self.hand


@dataclass(frozen=True)
class CameraProfile:
    """The head camera: image size, field of view, ranges, and what its images can resolve."""

    width: int = 640  # pixels
    height: int = 480
    fov_y: float = math.radians(26.0)  # vertical field of view
    clip_near: float = 0.05  # m
    clip_far: float = 12.0
    depth_min: float = 0.15
    depth_max: float = 8.0
    logo_reading_distance: float = 0.9  # m from the base: farther, SIFT cannot read a cup's 6.6 cm logo

    @property
    def fov_x(self) -> float:
        return 2 * math.atan(self.width / self.height * math.tan(self.fov_y / 2))


@dataclass(frozen=True)
class RobotProfile:
    footprint: Footprint
    arm: ArmProfile
    camera: CameraProfile = field(default_factory=CameraProfile)
    place_gap: float = 0.116  # m between the base's front edge and the furniture at a place
    place_clear_floor: float = 1.2  # m of free floor a place needs in front of the furniture
    grasp_standoff: float = 0.55  # m from the base centre to an object after a straight approach
    panel_beside_door: float = 0.3  # m from the elevator door's edge to its call panel (along the wall)
    panel_height: float = 1.1  # m above the floor, where a map gives no call panel
    panel_reach: float = 0.85  # m from the panel's wall to the base centre while pressing
    grid_resolution: float = 0.1  # m per occupancy-grid cell

    @property
    def place_standoff(self) -> float:
        """Base centre to the furniture's face at a place: half the base plus the gap."""
        return self.footprint.length / 2 + self.place_gap

    @property
    def stand_clearance(self) -> float:
        """Side of the free square a base needs where it stands (its outline plus the margin all round)."""
        return max(self.footprint.length, self.footprint.width) + 2 * self.footprint.margin

    @property
    def min_door_width(self) -> float:
        """The narrowest door the robot can be planned through."""
        return self.footprint.min_passage(self.grid_resolution)


PR2 = RobotProfile(
    footprint=Footprint(length=0.668, width=0.668, margin=0.03),
    arm=ArmProfile(shoulder_xy=(0.05, -0.188), shoulder_height=0.791, reach=0.90, torso_travel=(0.0, 0.31),
                   upper_arm=0.4, forearm=0.321, elbow_flex_limit=2.3213),
)
