"""What the plant is told to do (simulation.JointReference): the knots the actions append, evaluated in C++ by a
TrajectorySource at every step, give the same desired [q; v] as the knots themselves."""
from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("pydrake")
from executive.drake.simulation import JointReference  # noqa: E402

pytestmark = pytest.mark.drake


def _desired(reference: JointReference, t: float) -> np.ndarray:
    context = reference.source.CreateDefaultContext()
    context.SetTime(t)
    return reference.source.get_output_port().Eval(context)


def test_the_source_follows_the_knots_through_appends_holds_and_restarts():
    reference = JointReference(["x", "z"], np.array([0.0, 1.0]))
    np.testing.assert_allclose(_desired(reference, 0.5), [0.0, 1.0, 0.0, 0.0])  # one knot: held, at rest
    end = reference.append(2.0, {"x": 4.0})
    np.testing.assert_allclose(_desired(reference, 0.5), [1.0, 1.0, 2.0, 0.0])  # a quarter of the way, at 2 m/s
    np.testing.assert_allclose(_desired(reference, end + 1.0), [4.0, 1.0, 0.0, 0.0])  # past the end: at rest there
    np.testing.assert_allclose(_desired(reference, end), [4.0, 1.0, 0.0, 0.0])  # at rest from the end's instant
    reference.hold(1.0, {"z": 2.0})  # stop at t = 1 (x 2 m) and raise z at once
    np.testing.assert_allclose(_desired(reference, 1.0), [2.0, 2.0, 0.0, 0.0])  # stopped at once, not next step
    np.testing.assert_allclose(_desired(reference, 1.5), [2.0, 2.0, 0.0, 0.0])
    reference.start_at(3.0)
    reference.append(1.0, {"z": 0.0})
    for t in (3.0, 3.25, 4.0, 5.0):
        np.testing.assert_allclose(_desired(reference, t)[:2], reference.value(t))
    np.testing.assert_allclose(_desired(reference, 3.0)[2:], [0.0, -2.0])  # a knot starts the segment after it
    np.testing.assert_allclose(_desired(reference, 3.5)[2:], [0.0, -2.0])
    assert reference.target("z") == 0.0


def test_the_rate_is_the_velocity_the_source_gives():
    """Kinematic transit sets the joints' velocities from `rate`: they must be what the plant's PD is told."""
    reference = JointReference(["x", "z"], np.array([0.0, 1.0]))
    end = reference.append(2.0, {"x": 4.0})
    reference.start_at(end + 1.0)
    reference.append(0.5, {"z": 0.0})
    for t in (0.0, 0.5, end, end + 0.5, end + 1.0, end + 1.25, end + 1.5, end + 3.0):
        np.testing.assert_allclose(reference.rate(t), _desired(reference, t)[2:], err_msg=f"t = {t}")
    reference.hold(0.75)
    np.testing.assert_allclose(reference.rate(0.75), [0.0, 0.0])  # a hold stops at once

