"""What the simulated world really holds beyond the map: the simulator's ground truth.

Scenarios list these; the Drake world builder turns them into free bodies. Nothing on the
perception side may read them.
"""
from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class WorldObject:
    name: str
    object_class: str  # ontology class, e.g. "Cup", "Sandwich"
    position: tuple[float, float, float]  # building frame: the centre of the object's bottom face
    yaw: float = 0.0
    logo: str | None = None  # logo texture name (drake_models/textures/logo_<name>.png)
