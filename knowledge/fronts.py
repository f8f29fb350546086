"""Doors and drawers made on a piece's front, as model Parts: a YAML building's declared ones
(knowledge.building_yaml) and the one door a bare closed container of a KnowRob map gets (knowledge.articulation),
one construction for both, so that everything downstream (bodies, insides, opening) treats them as a map's own.

The front is the piece's local +x face (the way its yaw points); a door or drawer closing it is one board thick
(knowledge.furniture_bodies.PANEL_THICKNESS), its outer face the front's.
"""
from __future__ import annotations

import math

from knowledge.furniture_bodies import PANEL_THICKNESS
from knowledge.model import Fixture, Furniture, Joint, Part, Pose, Size

# A made door or drawer has a bar handle (a KnowRob map's own parts have the map's): HANDLE_LENGTH long (at most the
# front's extent less twice the inset), HANDLE_BAR square in section, standing HANDLE_GAP off the front; a
# side-hinged door's stands upright HANDLE_INSET in from its free edge (at half its height unless its maker says
# how high), a bottom-hinged door's lies HANDLE_INSET below its top edge, a drawer's across the middle of its front.
HANDLE_LENGTH, HANDLE_BAR, HANDLE_GAP, HANDLE_INSET = 0.12, 0.02, 0.02, 0.05


def front_frame(piece: Furniture, across: float, up: float, out: float) -> tuple[float, float, float]:
    """A point given on the piece's front (its local +x face, the way its yaw points): `across` from the front's
    left edge seen from in front of it, `up` from the piece's bottom, `out` from the front face outwards."""
    c, s = math.cos(piece.pose.yaw), math.sin(piece.pose.yaw)
    x, y = piece.size.depth / 2 + out, across - piece.size.width / 2  # the viewer's left is the piece's -y
    return (piece.pose.x + c * x - s * y, piece.pose.y + s * x + c * y, piece.pose.z - piece.size.height / 2 + up)


def _turned(piece: Furniture, local: tuple[float, float, float]) -> tuple[float, float, float]:
    c, s = math.cos(piece.pose.yaw), math.sin(piece.pose.yaw)
    return (c * local[0] - s * local[1], s * local[0] + c * local[1], local[2])


def front_door(piece: Furniture, name: str, outline: tuple[float, float, float, float], hinge: str,
               opens: float | None, handle_up: float | None = None) -> Part:
    """A door closing `outline` (left, right, bottom, top on the front, m), one board thick, its outer face the
    front's, turning about its `hinge` edge ("left", "right", "bottom") so that a positive angle swings its free edge
    out (model.Joint), opening `opens` rad at most (None: as far as knowledge.furniture_bodies lets a door the map
    gives no limit). `handle_up`: a side-hinged door's handle's middle above the piece's bottom (None: the door's
    middle)."""
    left, right, bottom, top = outline
    centre = front_frame(piece, (left + right) / 2, (bottom + top) / 2, -PANEL_THICKNESS / 2)
    if hinge == "bottom":  # an oven's: the free top edge falls out towards the viewer
        origin, axis = front_frame(piece, (left + right) / 2, bottom, 0.0), _turned(piece, (0.0, 1.0, 0.0))
    else:
        edge = left if hinge == "left" else right
        origin = front_frame(piece, edge, (bottom + top) / 2, 0.0)
        axis = _turned(piece, (0.0, 0.0, -1.0 if hinge == "left" else 1.0))
    if hinge == "bottom":
        handle = _handle(piece, name, (left + right) / 2, top - HANDLE_INSET, right - left, upright=False)
    else:
        free = right - HANDLE_INSET if hinge == "left" else left + HANDLE_INSET
        length = handle_length(top - bottom)
        up = (bottom + top) / 2 if handle_up is None else \
            min(max(handle_up, bottom + HANDLE_INSET + length / 2), top - HANDLE_INSET - length / 2)
        handle = _handle(piece, name, free, up, top - bottom, upright=True)
    return Part(name, ("Door",), Pose(*centre, piece.pose.yaw), Size(PANEL_THICKNESS, right - left, top - bottom),
                Joint(f"{name}-joint", "hinged", axis, origin, 0.0, opens), (handle,))


def handle_length(extent: float) -> float:
    """A bar handle's length on a front `extent` long along the bar."""
    return max(min(HANDLE_LENGTH, extent - 2 * HANDLE_INSET), HANDLE_BAR)


def _handle(piece: Furniture, part: str, across: float, up: float, extent: float, upright: bool) -> Fixture:
    """A part's bar handle (HANDLE_LENGTH's comment) centred `across` and `up` on the front; `extent`: the front's
    along the bar."""
    length = handle_length(extent)
    centre = front_frame(piece, across, up, HANDLE_GAP + HANDLE_BAR / 2)
    size = Size(HANDLE_BAR, HANDLE_BAR, length) if upright else Size(HANDLE_BAR, length, HANDLE_BAR)
    return Fixture(f"{part}-handle", ("Handle",), Pose(*centre, piece.pose.yaw), size)


def front_drawer(piece: Furniture, name: str, outline: tuple[float, float, float, float], depth: float,
                 slides: float | None) -> Part:
    """A drawer `depth` deep behind `outline` on the front, its front flush with it, sliding out along the front's
    normal (`slides` m at most; None: knowledge.furniture_bodies' default, its depth)."""
    left, right, bottom, top = outline
    centre = front_frame(piece, (left + right) / 2, (bottom + top) / 2, -depth / 2)
    handle = _handle(piece, name, (left + right) / 2, (bottom + top) / 2, right - left, upright=False)
    return Part(name, ("Drawer",), Pose(*centre, piece.pose.yaw), Size(depth, right - left, top - bottom),
                Joint(f"{name}-joint", "prismatic", _turned(piece, (1.0, 0.0, 0.0)), centre, 0.0, slides), (handle,))
