"""Which arm a grasp takes (executive/drake/arm.py Arm.arms_for): the nearer shoulder's, unless an open part needs
that arm to close it (the opener's record, Opener.closing_arms): then the other first, so that the arm that opened
the part is free to run its path back (the TUM Cup sweep's door6, door7 and drawer3 were left open: the opening arm
held the cup, the other held their handles from no stance). The base is a stand-in with a planning pose only; the
arms' reach is Drake's (tests/test_containers_drake.py)."""
from __future__ import annotations

import pytest

pytest.importorskip("pydrake")
from executive.drake.arm import Arm  # noqa: E402
from executive.drake.opener import Opener, _Plan  # noqa: E402


class _Base:
    """The base at the origin facing +x: the right shoulder is on -y."""

    def planning_pose(self) -> tuple[float, float, float, float]:
        return (0.0, 0.0, 0.0, 0.0)


def _robot() -> tuple[Arm, Opener]:
    arm = Arm(None, None, _Base(), None)  # type: ignore[arg-type]
    opener = Opener(None, None, _Base(), arm, None, None)  # type: ignore[arg-type]
    arm.closing_arms = opener.closing_arms
    return arm, opener


def _opened(opener: Opener, part: str, *arms: str) -> None:
    opener._opened_with[part] = [_Plan(None, arm, 0.0, 1.0, []) for arm in arms]  # type: ignore[arg-type]


def test_the_nearer_shoulders_arm_grasps_where_no_open_part_needs_it():
    arm, _ = _robot()
    assert arm.arms_for((0.6, -0.4, 0.9)) == ("r", "l")
    assert arm.arms_for((0.6, 0.4, 0.9)) == ("l", "r")


def test_the_arm_that_opened_a_part_still_open_grasps_last():
    arm, opener = _robot()
    _opened(opener, "door6", "r")
    assert arm.arms_for((0.6, -0.4, 0.9)) == ("l", "r")
    _opened(opener, "door7", "l", "r")  # both arms hold some open part's path: the nearer again
    assert arm.arms_for((0.6, -0.4, 0.9)) == ("r", "l")
    opener._opened_with.clear()  # closed
    assert arm.arms_for((0.6, -0.4, 0.9)) == ("r", "l")
