"""Where a mission's wall time goes: seconds per component, measured by explicit timers where the work is done.

The runner times what it does itself (set-up, world building, the trees' ticks, writing outputs); a robot times
the work it does (physics per activity, rendering, detection, planning) into its own `WallProfile`
(Robot.wall_profile), which the runner takes over once the robot is built and times its own components into from
then on. Timers are exclusive (an inner one pauses the outer: "tree ticking" is what a tick took beyond the
robot's work inside it), so that the components add up to the mission's wall time, less what no timer covers
("other").
"""
from __future__ import annotations

import time
from contextlib import contextmanager
from dataclasses import dataclass, field
from typing import Iterable, Iterator, Mapping

# The components, in the order a profile lists them (one source of truth for their names).
SETUP = "mission set-up"  # scenario, knowledge base, experience store
WORLD = "world building"  # plant, scene graph, cameras (the robot factory)
PHYSICS = "physics"  # prefix: "physics: driving", "physics: riding", ... (Simulation.activity)
DRIVING, RIDING, LOOKING, GRASPING, PLACING = "driving", "riding", "looking", "grasping", "placing"
OPENING = "opening and closing"  # a container's door or drawer, handle grasp included
TRANSIT = "kinematic transit"  # drives and rides set along their references (executive/drake/transit.py)
RENDERING = "rendering"
DETECTION = "detection"
VIEW_PLANNING = "view planning"
INVERSE_KINEMATICS = "inverse kinematics"  # grasp, put-down and carry IK, the stance search's checks included
PATH_PLANNING = "path planning"  # footprint plans, path lengths and reachability on the grids
GRIDS = "occupancy grids"  # building a level's grid for an outline
TREE_TICKING = "tree ticking"  # the behaviours' own work per tick: ranking and planning, blackboard, status
WRITING = "writing outputs"  # tree pictures, event log flushes at the end, belief, report
OTHER = "other"  # what no timer covers


def physics(activity: str) -> str:
    return f"{PHYSICS}: {activity}"


ORDER = (SETUP, WORLD, *(physics(a) for a in (DRIVING, RIDING, LOOKING, GRASPING, PLACING, OPENING)), TRANSIT,
         RENDERING, DETECTION, VIEW_PLANNING, INVERSE_KINEMATICS, PATH_PLANNING, GRIDS, TREE_TICKING, WRITING, OTHER)


@dataclass
class _Timer:
    """An open timer of `WallProfile.timing`: its component and since when it counts (reset when an inner one ends)."""

    component: str
    since: float


@dataclass
class WallProfile:
    """Wall seconds per component (a plain accumulator; each robot and each mission owns one)."""

    seconds: dict[str, float] = field(default_factory=dict)
    _running: list[_Timer] = field(default_factory=list, repr=False)  # the timers open now, innermost last

    def add(self, component: str, seconds: float) -> None:
        self.seconds[component] = self.seconds.get(component, 0.0) + seconds

    @contextmanager
    def timing(self, component: str) -> Iterator[None]:
        """Time the block as `component`, exclusively: while a timer runs inside it, the outer one is paused
        (a path plan inside the stance search counts once, as path planning)."""
        now = time.perf_counter()
        if self._running:
            outer = self._running[-1]
            self.add(outer.component, now - outer.since)
        timer = _Timer(component, now)
        self._running.append(timer)
        try:
            yield
        finally:
            now = time.perf_counter()
            self._running.pop()
            self.add(component, now - timer.since)
            if self._running:
                self._running[-1].since = now

    def take_over(self, other: "WallProfile") -> "WallProfile":
        """This profile with `other`'s seconds added (the runner's before the robot existed); `other` must have
        no timer running."""
        assert not other._running, "a profile is taken over while one of its timers runs"
        for component, seconds in other.seconds.items():
            self.add(component, seconds)
        return self

    def total(self) -> float:
        return sum(self.seconds.values())

    def rounded(self) -> dict[str, float]:
        """The figures in ORDER (unknown components after), to the millisecond."""
        names = [c for c in ORDER if c in self.seconds] + sorted(set(self.seconds) - set(ORDER))
        return {name: round(self.seconds[name], 3) for name in names}


def summed(profiles: Iterable[Mapping[str, float]]) -> dict[str, float]:
    """Several missions' profiles added up, in ORDER."""
    total = WallProfile()
    for profile in profiles:
        for name, seconds in profile.items():
            total.add(name, seconds)
    return total.rounded()
