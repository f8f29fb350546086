"""Models of the eng2 map's kitchenware: a drinking mug, an eating bowl, a kettle and a serving tray.

Each visual is one OBJ mesh of flat-coloured parts (a material per part, no texture), generated here into
the model cache: surfaces of revolution for the round bodies, boxes for handles, rims and spouts. Every
class has a saturated glaze of its own hue, apart from the cups' blue and the sandwich's bread and lettuce,
so the detectors (kitchenware_detectors.py) segment by colour and then judge shape from depth.

Grasps (object_classes.py) need something for the fingers: the mug is held from the side at its body, as a
cup; the bowl from above at its rim; the kettle from above by the knob on its lid, the tray by the knob of
its centre post (a carrier tray), both knobs standing high enough that the fingertips, which reach 2 cm
below the tool frame, stay clear of the body under them.

The appearance constants below are class knowledge (perception may use them).
"""
from __future__ import annotations

import hashlib
import math
import os
from dataclasses import dataclass
from pathlib import Path
from typing import Sequence

import numpy as np

from executive.drake.object_models import (PROXIMITY, BodyModel, cylinder_collision, cylinder_inertial, feet,
                                           inertia_xml, mesh_visual, model_cache_dir, tripod)
from executive.contract.world_spec import WorldObject

RGB = tuple[int, int, int]
_SEGMENTS = 48


@dataclass(frozen=True)
class MugAppearance:
    radius: float = 0.04
    height: float = 0.105
    mass: float = 0.3
    grasp_height: float = 0.065  # as a cup's: the side grasp's palm stays above the table
    handle_reach: float = 0.03  # beyond the wall
    handle_bar: float = 0.012  # thickness of the handle's bars
    glaze_rgb: RGB = (140, 30, 200)  # violet
    coffee_rgb: RGB = (70, 40, 20)


@dataclass(frozen=True)
class BowlAppearance:
    rim_radius: float = 0.042  # the rim's outside: the gripper opens to 12 cm
    foot_radius: float = 0.028
    height: float = 0.05
    wall: float = 0.004
    pinch_depth: float = 0.012  # the tool frame this far below the rim, fingers round its outside
    mass: float = 0.2
    glaze_rgb: RGB = (20, 160, 170)  # teal


@dataclass(frozen=True)
class KettleAppearance:
    radius: float = 0.075
    body_height: float = 0.152  # the lid's top, round the knob
    height: float = 0.20  # the knob's top
    knob_radius: float = 0.018
    knob_height: float = 0.03  # the part of the knob above the stem the fingers hold
    spout_reach: float = 0.04  # beyond the body
    mass: float = 0.6
    glaze_rgb: RGB = (210, 30, 150)  # magenta


@dataclass(frozen=True)
class TrayAppearance:
    length: float = 0.30
    width: float = 0.22
    base: float = 0.012  # thickness of its floor
    rim: float = 0.03  # height of its rim above the bottom
    rim_wall: float = 0.01
    post_radius: float = 0.012
    knob_radius: float = 0.018
    height: float = 0.125  # the knob's top
    knob_height: float = 0.03
    mass: float = 0.4
    glaze_rgb: RGB = (220, 200, 20)  # yellow


MUG = MugAppearance()
BOWL = BowlAppearance()
KETTLE = KettleAppearance()
TRAY = TrayAppearance()


@dataclass
class _Part:
    material: str
    vertices: list[tuple[float, float, float]]
    faces: list[tuple[int, int, int]]  # counter-clockwise seen from outside


def _lathe(material: str, profile: Sequence[tuple[float, float]]) -> _Part:
    """The surface swept by turning `profile` ((radius, z) points, bottom to top along the outside) about z."""
    vertices, faces = [], []
    for i in range(_SEGMENTS):
        a = 2 * math.pi * i / _SEGMENTS
        vertices += [(r * math.cos(a), r * math.sin(a), z) for r, z in profile]
    n = len(profile)
    for i in range(_SEGMENTS):
        j = (i + 1) % _SEGMENTS
        for k in range(n - 1):
            a, b, c, d = i * n + k, j * n + k, j * n + k + 1, i * n + k + 1
            faces += [(a, b, c), (a, c, d)]
    return _Part(material, vertices, faces)


def _box(material: str, centre: Sequence[float], size: Sequence[float], pitch: float = 0.0) -> _Part:
    """A box about `centre`, turned by `pitch` about the y axis."""
    c, s = math.cos(pitch), math.sin(pitch)
    vertices = []
    for dx in (-1, 1):
        for dy in (-1, 1):
            for dz in (-1, 1):
                x, y, z = dx * size[0] / 2, dy * size[1] / 2, dz * size[2] / 2
                vertices.append((centre[0] + c * x + s * z, centre[1] + y, centre[2] - s * x + c * z))
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    return _Part(material, vertices, [f for a, b, c_, d in quads for f in ((a, b, c_), (a, c_, d))])


def _write(kind: str, parts: Sequence[_Part], colours: dict[str, RGB], key: str) -> Path:
    """Write the parts as one OBJ with an MTL of flat colours, cached by this module's source and `key`."""
    digest = hashlib.sha1(b"|".join([kind.encode(), Path(__file__).read_bytes(), key.encode()])).hexdigest()[:12]
    stem = model_cache_dir() / f"{kind}_{digest}"
    obj = stem.with_suffix(".obj")
    if obj.exists():
        return obj
    lines, base, normals = [f"mtllib {stem.name}.mtl"], 0, 0
    for part in parts:
        lines.append(f"usemtl {part.material}")
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in part.vertices]
        for a, b, c in part.faces:  # flat shading: one normal per face, from its winding
            p, q, r = (np.asarray(part.vertices[i]) for i in (a, b, c))
            normal = np.cross(q - p, r - p)
            length = float(np.linalg.norm(normal))
            if length < 1e-12:
                continue  # a degenerate triangle at the axis
            normals += 1
            lines.append("vn {:.6f} {:.6f} {:.6f}".format(*(normal / length)))
            lines.append(f"f {a + base + 1}//{normals} {b + base + 1}//{normals} {c + base + 1}//{normals}")
        base += len(part.vertices)
    mtl = "".join(f"newmtl {name}\nKa 1 1 1\nKd {r / 255:.4f} {g / 255:.4f} {b / 255:.4f}\nKs 0.1 0.1 0.1\nNs 10\n"
                  for name, (r, g, b) in colours.items())
    for suffix, text in ((".mtl", mtl), (".obj", "\n".join(lines) + "\n")):
        final = stem.with_suffix(suffix)
        tmp = final.with_name(f".{final.name}.{os.getpid()}.tmp{suffix}")
        tmp.write_text(text)
        tmp.replace(final)
    return obj


def _box_collision(name: str, centre: Sequence[float], size: Sequence[float]) -> str:
    return (f"<collision name='{name}'><pose>{centre[0]:.5f} {centre[1]:.5f} {centre[2]:.5f} 0 0 0</pose><geometry>"
            f"<box><size>{size[0]} {size[1]} {size[2]}</size></box></geometry>{PROXIMITY}</collision>")


def mug_body(obj: WorldObject) -> BodyModel:
    """A closed cylinder (coffee on top) with a C-shaped handle on its +x side."""
    m = MUG
    r, h, bar, reach = m.radius, m.height, m.handle_bar, m.handle_reach
    body = _lathe("glaze", [(0.0, 0.0), (r, 0.0), (r, h), (r - 0.004, h), (0.0, h)])
    coffee = _lathe("coffee", [(r - 0.006, h + 0.0005), (0.0, h + 0.0005)])
    top, bottom = h - 0.02, 0.025
    handle = [_box("glaze", (r + reach / 2 - 0.002, 0.0, top), (reach + 0.004, bar, bar)),
              _box("glaze", (r + reach / 2 - 0.002, 0.0, bottom), (reach + 0.004, bar, bar)),
              _box("glaze", (r + reach - bar / 2, 0.0, (top + bottom) / 2), (bar, bar, top - bottom + bar))]
    mesh = _write("mug", [body, coffee, *handle], {"glaze": m.glaze_rgb, "coffee": m.coffee_rgb}, repr(m))
    collision = (cylinder_collision("collision", r, h, h / 2)
                 + _box_collision("handle", (r + reach - bar / 2, 0.0, (top + bottom) / 2), (bar, bar, top - bottom))
                 + feet(tripod(r)))
    return BodyModel(cylinder_inertial(m.mass, r, h), mesh_visual(mesh), collision)


def bowl_body(obj: WorldObject) -> BodyModel:
    """An open bowl: the outside flares from its foot to the rim, the inside follows it a wall's thickness in."""
    b = BOWL
    t = b.wall
    profile = [(0.0, 0.0), (b.foot_radius, 0.0), (b.rim_radius, b.height), (b.rim_radius - t, b.height),
               (b.foot_radius - t, t), (0.0, t)]
    mesh = _write("bowl", [_lathe("glaze", profile)], {"glaze": b.glaze_rgb}, repr(b))
    collision = (f"<collision name='collision'><geometry><mesh><uri>{mesh.as_uri()}</uri><drake:declare_convex/>"
                 f"</mesh></geometry>{PROXIMITY}</collision>" + feet(tripod(b.foot_radius)))
    return BodyModel(cylinder_inertial(b.mass, (b.rim_radius + b.foot_radius) / 2, b.height), mesh_visual(mesh),
                     collision)


def kettle_body(obj: WorldObject) -> BodyModel:
    """A round kettle with a domed lid, a knob on a stem on the lid and a spout on its +x side."""
    k = KETTLE
    r, knob, stem = k.radius, k.knob_radius, 0.6 * k.knob_radius
    profile = [(0.0, 0.0), (r - 0.005, 0.0), (r, 0.015), (r, 0.125), (0.055, k.body_height - 0.004),
               (stem, k.body_height), (stem, k.height - k.knob_height), (knob, k.height - k.knob_height + 0.004),
               (knob, k.height), (0.0, k.height)]
    spout = _box("glaze", (r + k.spout_reach / 2 - 0.01, 0.0, 0.09), (k.spout_reach + 0.03, 0.022, 0.022),
                 pitch=-math.radians(45))
    mesh = _write("kettle", [_lathe("glaze", profile), spout], {"glaze": k.glaze_rgb}, repr(k))
    collision = (cylinder_collision("collision", r, k.body_height, k.body_height / 2)
                 + cylinder_collision("knob", knob, k.height - k.body_height, (k.height + k.body_height) / 2)
                 + feet(tripod(r - 0.005)))
    return BodyModel(cylinder_inertial(k.mass, r, k.body_height), mesh_visual(mesh), collision)


def tray_body(obj: WorldObject) -> BodyModel:
    """A rectangular tray with a rim, and a post in its middle topped by a knob to carry it by."""
    t = TRAY
    half_l, half_w, wall = t.length / 2, t.width / 2, t.rim_wall
    parts = [_box("glaze", (0.0, 0.0, t.base / 2), (t.length, t.width, t.base))]
    rims = [((0.0, s * (half_w - wall / 2)), (t.length, wall)) for s in (-1, 1)] + \
           [((s * (half_l - wall / 2), 0.0), (wall, t.width - 2 * wall)) for s in (-1, 1)]
    parts += [_box("glaze", (x, y, t.rim / 2), (sx, sy, t.rim)) for (x, y), (sx, sy) in rims]
    knob_bottom = t.height - t.knob_height
    parts.append(_lathe("glaze", [(t.post_radius, t.base), (t.post_radius, knob_bottom), (t.knob_radius, knob_bottom + 0.004),
                                  (t.knob_radius, t.height), (0.0, t.height)]))
    mesh = _write("tray", parts, {"glaze": t.glaze_rgb}, repr(t))
    collision = _box_collision("collision", (0.0, 0.0, t.base / 2), (t.length, t.width, t.base))
    collision += "".join(_box_collision(f"rim_{k}", (x, y, t.rim / 2), (sx, sy, t.rim))
                         for k, ((x, y), (sx, sy)) in enumerate(rims))
    collision += cylinder_collision("knob", t.knob_radius, t.height - t.base, (t.height + t.base) / 2)
    collision += feet([(sx * (half_l - 0.02), sy * (half_w - 0.02)) for sx in (-1, 1) for sy in (-1, 1)])
    lateral_x = t.mass * (t.width ** 2 + t.rim ** 2) / 12
    lateral_y = t.mass * (t.length ** 2 + t.rim ** 2) / 12
    inertial = inertia_xml(t.mass, lateral_x, lateral_y, t.mass * (t.length ** 2 + t.width ** 2) / 12, t.base)
    return BodyModel(inertial, mesh_visual(mesh), collision)
