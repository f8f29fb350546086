"""A floor of the semantic map as SVG: rooms, walls with their doorways, elevator shafts, furniture, places.

Drawn in the building frame with y flipped (SVG x = x, SVG y = -y, one unit a metre), so that the page can
draw the robot, its path and the candidates into the `#overlay` group with the same numbers the events carry.
"""
from __future__ import annotations

from html import escape

from knowledge.building_geometry import furniture_corners, level_geometry, room_rect
from knowledge.semantic_map import SemanticMap

MARGIN = 1.0  # metres of paper round the level's bounds
PLACE_RADIUS = 0.25  # metres: the drawn place marker (the PR2's base is about 0.67 m across)


def _number(value: float) -> str:
    return f"{value:.3f}".rstrip("0").rstrip(".")


def floor_plan_svg(semantic_map: SemanticMap, floor: int) -> str:
    """The SVG of floor `floor` (UnknownTermError for a floor the map does not have)."""
    level = semantic_map.level_by_floor(floor)
    geometry = level_geometry(semantic_map, level.name)
    b = geometry.bounds
    n = _number
    box = (b.x_min - MARGIN, -b.y_max - MARGIN, b.x_max - b.x_min + 2 * MARGIN, b.y_max - b.y_min + 2 * MARGIN)
    parts = [f'<svg xmlns="http://www.w3.org/2000/svg" class="floor-plan" viewBox="{" ".join(n(v) for v in box)}" '
             f'data-floor="{floor}" data-level="{escape(level.name)}" role="img" '
             f'aria-label="floor {floor} of {escape(semantic_map.name)}">',
             f'<title>Floor {floor} ({escape(level.name)})</title>', '<g class="rooms">']
    for room in semantic_map.rooms_on(level.name):
        r = room_rect(room)
        label = " ".join(part for part in (room.room_number, room.name) if part)
        parts.append(f'<rect class="room" data-room="{escape(room.name)}" x="{n(r.x_min)}" y="{n(-r.y_max)}" '
                     f'width="{n(r.x_max - r.x_min)}" height="{n(r.y_max - r.y_min)}">'
                     f'<title>{escape(label)} ({escape(", ".join(room.types))})</title></rect>')
    parts.append('</g><g class="shafts">')
    for shaft in geometry.shafts:
        parts.append(f'<rect class="shaft" x="{n(shaft.x_min)}" y="{n(-shaft.y_max)}" '
                     f'width="{n(shaft.x_max - shaft.x_min)}" height="{n(shaft.y_max - shaft.y_min)}"/>')
    parts.append('</g><g class="furniture">')
    for item in semantic_map.furniture:
        if item.level == level.name:
            points = " ".join(f"{n(x)},{n(-y)}" for x, y in furniture_corners(item))
            parts.append(f'<polygon class="furniture" data-furniture="{escape(item.name)}" points="{points}">'
                         f'<title>{escape(item.name)}</title></polygon>')
    parts.append('</g><g class="walls">')
    for wall in geometry.walls:
        (x0, y0), (x1, y1) = wall.start, wall.end
        parts.append(f'<line x1="{n(x0)}" y1="{n(-y0)}" x2="{n(x1)}" y2="{n(-y1)}" '
                     f'stroke-width="{n(wall.thickness)}"/>')
    parts.append('</g><g class="places">')
    for place in semantic_map.places:
        if place.level == level.name:
            parts.append(f'<circle class="place" data-place="{escape(place.name)}" cx="{n(place.pose.x)}" '
                         f'cy="{n(-place.pose.y)}" r="{n(PLACE_RADIUS)}"><title>{escape(place.name)}</title></circle>')
    parts.append('</g><g class="labels">')
    for room in semantic_map.rooms_on(level.name):
        x, y = room_rect(room).centre
        parts.append(f'<text class="room-label" x="{n(x)}" y="{n(-y)}">{escape(room.room_number or room.name)}</text>')
    parts.append('</g><g id="overlay"></g></svg>')
    return "\n".join(parts)
