"""The plant's and the simulator's settings, as one typed configuration: what build_simulation builds the
world with (Simulation.settings keeps it), so that a world is described by its map, its objects and this,
and never by module constants read from afar. The defaults are the project's; each says why it is what it is.
"""
from __future__ import annotations

from dataclasses import dataclass, field, replace

Gains = tuple[float, float]  # kp, kd of a joint's PD controller

# PD gains (kp, kd) per joint name pattern (a pattern starting with "_" matches within a name); the robot's
# gravity is off, so these only track.
ROBOT_GAINS: tuple[tuple[tuple[str, ...], Gains], ...] = (
    (("x", "y"), (4.0e4, 6.0e3)),
    (("theta",), (8.0e3, 1.2e3)),
    (("z",), (2.0e5, 2.0e4)),
    (("torso_lift_joint",), (2.0e4, 3.0e3)),
    (("head_pan_joint", "head_tilt_joint"), (60.0, 4.0)),
    (("_finger",), (400.0, 15.0)),
    (("_wrist_", "_forearm_roll"), (150.0, 10.0)),
    (("_shoulder_", "_upper_arm_roll", "_elbow_"), (1500.0, 120.0)),
)


@dataclass(frozen=True)
class PlantSettings:
    """The MultibodyPlant: its step, its contact and the robot's and cars' controllers."""

    time_step: float = 0.01  # s: the discrete plant's step
    contact_approximation: str = "sap"
    contact_model: str = "point"
    # Point-contact stiffness of the building's surfaces. Left to Drake, it is estimated from the
    # heaviest body (the PR2's 116 kg base), which is so stiff for a 0.25 kg cup that a cup falling on
    # the floor gains energy and flies off; 1e5 N/m (a cup sinks 0.03 mm) keeps drops sane at 10 ms.
    point_stiffness: float = 1.0e5
    # Walls must stop a base whose PD actuators pull it on (kp 4e4 N/m) for the slice of driving (0.4 m)
    # before navigation sees the contact: 16 kN, which 1e7 N/m (in series with the base's own) resists
    # within a few millimetres of the 0.1 m wall; a softer wall lets the base through.
    wall_stiffness: float = 1.0e7
    friction: tuple[float, float] = (0.9, 0.7)  # static, dynamic, of the building's surfaces
    # How long a door or drawer left alone keeps within a handle's grip of where it was left under a load of its own
    # weight (executive/drake/detents.py): a mission's default budget of simulated time.
    detent_horizon: float = 3600.0
    robot_gains: tuple[tuple[tuple[str, ...], Gains], ...] = ROBOT_GAINS
    car_gains: Gains = (2.0e5, 4.0e4)

    def gains_of(self, joint: str) -> Gains:
        """The PD gains of one of the robot's joints."""
        for patterns, gains in self.robot_gains:
            if joint in patterns or any(p.startswith("_") and p in joint for p in patterns):
                return gains
        raise KeyError(f"no PD gains for joint {joint!r}")


# How the base's drives and the elevator rides are run (SimulatorSettings.transit; executive/drake/transit.py):
# "faithful" steps the contact solver throughout; "kinematic" sets the moving joints along their references where a
# scene-graph check finds nothing within reach of the robot, and steps the solver from the first place where it does.
FAITHFUL, KINEMATIC = "faithful", "kinematic"
TRANSIT_MODES = (FAITHFUL, KINEMATIC)
# Kinematic by default: on the issue-24 sweeps (40 samples each, docs/performance.md) every outcome, room found in,
# ride and attempt was the faithful one's and travel within 1 %, at 1.7-2.5 times the missions per hour. Manipulation,
# and any stretch where something is within reach, is stepped either way.
DEFAULT_TRANSIT = KINEMATIC


@dataclass(frozen=True)
class SimulatorSettings:
    """How the simulation is run for the robot's actions."""

    slice: float = 0.5  # s of simulated time per advance() of an action
    car_speed: float = 0.6  # m/s an elevator car travels at
    transit: str = DEFAULT_TRANSIT  # one of TRANSIT_MODES

    def __post_init__(self) -> None:
        if self.transit not in TRANSIT_MODES:
            raise ValueError(f"transit must be one of {', '.join(TRANSIT_MODES)}, got {self.transit!r}")


@dataclass(frozen=True)
class SimulationSettings:
    plant: PlantSettings = field(default_factory=PlantSettings)
    simulator: SimulatorSettings = field(default_factory=SimulatorSettings)


DEFAULT_SETTINGS = SimulationSettings()


def with_transit(transit: str, settings: SimulationSettings = DEFAULT_SETTINGS) -> SimulationSettings:
    """`settings` with the simulator's transit mode set to `transit`."""
    return replace(settings, simulator=replace(settings.simulator, transit=transit))
