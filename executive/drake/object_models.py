"""SDF models of the cups (wearing a logo) and the sandwich; the registry of classes is object_classes.py.

Visuals are textured OBJ meshes generated here (geometry, UVs and texture atlas) into a cache
directory, because VTK textures meshes reliably through an .mtl diffuse map and a cup needs its
logo wrapped around the wall so that it faces the camera from any yaw. Collision uses simple
convex shapes so the bodies rest stably on a table and can be grasped.

The appearance constants below are *class* knowledge (what any cup of this project looks like),
which perception may use; where a particular object stands is ground truth, which it may not.
"""
from __future__ import annotations

import hashlib
import logging
import math
import os
import tempfile
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np

from executive.contract.world_spec import WorldObject
from knowledge.package_data import MODELS_PACKAGE, shipped_path
from knowledge.robot_profile import PR2

LOG = logging.getLogger(__name__)

TEXTURE_DIR = shipped_path(MODELS_PACKAGE, "textures")


@dataclass(frozen=True)
class CupAppearance:
    radius: float = 0.045
    height: float = 0.13
    mass: float = 0.25
    glaze_rgb: tuple[int, int, int] = (30, 70, 200)  # a saturated blue glaze
    coffee_rgb: tuple[int, int, int] = (70, 40, 20)
    label_height: float = 0.066  # printed logo, centred on the wall
    logos_around: int = 4  # the logo repeats this often around the wall


@dataclass(frozen=True)
class SandwichAppearance:
    leg: float = 0.12  # a right-triangle wedge: both legs this long
    thickness: float = 0.05
    mass: float = 0.15
    bread_rgb: tuple[int, int, int] = (238, 214, 170)  # pale: less saturated than wooden furniture
    crust_rgb: tuple[int, int, int] = (150, 90, 40)
    lettuce_rgb: tuple[int, int, int] = (60, 170, 40)
    tomato_rgb: tuple[int, int, int] = (210, 40, 30)


CUP = CupAppearance()
SANDWICH = SandwichAppearance()


@dataclass(frozen=True)
class ObjectExtent:
    """How far an object reaches from its footprint centre (its `position`): what one image must hold
    to show it whole."""

    radius: float  # horizontally, to the farthest point of its outline (m)
    height: float  # above its bottom face (m)
    corners: tuple[tuple[float, float], ...] = ()  # its outline in its own frame, for a polygon (else round)
_CUP_SEGMENTS = 64
_FRICTION = (1.0, 0.8)  # static, dynamic


class ObjectModelError(ValueError):
    """The world asks for an object this module cannot model (unknown class or logo)."""


def model_cache_dir() -> Path:
    """Where generated meshes live: $OBJSEARCH_MODEL_CACHE or a per-user temp directory."""
    env = os.environ.get("OBJSEARCH_MODEL_CACHE")
    path = Path(env) if env else Path(tempfile.gettempdir()) / f"objsearch-models-{os.getuid()}"
    path.mkdir(parents=True, exist_ok=True)
    return path


def logo_names(texture_dir: Path = TEXTURE_DIR) -> list[str]:
    """The logos an object may wear: one texture logo_<name>.png each."""
    return sorted(p.stem.removeprefix("logo_") for p in texture_dir.glob("logo_*.png"))


def logo_path(name: str, texture_dir: Path = TEXTURE_DIR) -> Path:
    path = texture_dir / f"logo_{name}.png"
    if not path.is_file():
        raise ObjectModelError(f"no logo texture {path.name} in {texture_dir} (known logos: "
                               f"{', '.join(logo_names(texture_dir))})")
    return path


def _bgr(rgb: tuple[int, int, int]) -> tuple[int, int, int]:
    return (rgb[2], rgb[1], rgb[0])


@dataclass
class _Mesh:
    """Triangle soup with per-corner UVs and normals, written as OBJ + MTL."""

    vertices: list[tuple[float, float, float]]
    uvs: list[tuple[float, float]]
    normals: list[tuple[float, float, float]]
    faces: list[tuple[tuple[int, int, int], ...]]  # per corner: (v, vt, vn), 0-based

    def write(self, stem: Path, texture: np.ndarray) -> Path:
        """Write stem.obj/.mtl/.png atomically (several processes may build worlds at once)."""
        obj = stem.with_suffix(".obj")
        if obj.exists():
            return obj
        name = stem.name
        lines = [f"mtllib {name}.mtl", "usemtl skin"]
        lines += [f"v {x:.6f} {y:.6f} {z:.6f}" for x, y, z in self.vertices]
        lines += [f"vt {u:.6f} {v:.6f}" for u, v in self.uvs]
        lines += [f"vn {x:.6f} {y:.6f} {z:.6f}" for x, y, z in self.normals]
        lines += ["f " + " ".join(f"{v + 1}/{t + 1}/{n + 1}" for v, t, n in face) for face in self.faces]
        mtl = f"newmtl skin\nKa 1 1 1\nKd 1 1 1\nKs 0.1 0.1 0.1\nNs 10\nmap_Kd {name}.png\n"
        for suffix, writer in ((".png", lambda p: cv2.imwrite(str(p), texture)),
                               (".mtl", lambda p: p.write_text(mtl)),
                               (".obj", lambda p: p.write_text("\n".join(lines) + "\n"))):
            final = stem.with_suffix(suffix)
            tmp = final.with_name(f".{final.name}.{os.getpid()}.tmp{suffix}")
            writer(tmp)
            tmp.replace(final)
        LOG.debug("generated mesh %s", obj)
        return obj


def _cup_texture(logo: np.ndarray | None) -> np.ndarray:
    """Atlas: the wall (logo tiles on the glaze) above, the top's disk (coffee in a glazed rim) below."""
    tile_w = 256
    wall_w = tile_w * CUP.logos_around
    px_per_m = tile_w / (2 * math.pi * CUP.radius / CUP.logos_around)
    wall_h = int(round(CUP.height * px_per_m))
    cap = wall_w // 4
    atlas = np.zeros((wall_h + cap, wall_w, 3), np.uint8)
    atlas[:] = _bgr(CUP.glaze_rgb)
    if logo is not None:
        side = int(round(CUP.label_height * px_per_m))
        label = _prefiltered(cv2.resize(logo, (side, side), interpolation=cv2.INTER_AREA), px_per_m)
        y0 = (wall_h - side) // 2
        for k in range(CUP.logos_around):
            x0 = k * tile_w + (tile_w - side) // 2
            atlas[y0:y0 + side, x0:x0 + side] = label
    centre = (cap // 2, wall_h + cap // 2)
    cv2.circle(atlas, centre, cap // 2 - 2, _bgr(CUP.coffee_rgb), -1, cv2.LINE_AA)
    cv2.circle(atlas, centre, cap // 2 - 2, _bgr(CUP.glaze_rgb), max(2, cap // 16), cv2.LINE_AA)
    return atlas


# m: the range the logo textures are low-passed for, the narrow camera's distance to a tabletop from a place in
# front of it (the legible views are measured on textures so filtered: benchmarks/bench_sim.py --legibility)
PREFILTER_RANGE = 0.9


def _prefiltered(image: np.ndarray, texels_per_m: float) -> np.ndarray:
    """`image` (a texture of `texels_per_m`) low-passed to what the narrow camera resolves of it at
    PREFILTER_RANGE: Drake's RenderEngineGl samples textures at the nearest texel, without mipmaps, so finer
    detail would alias into the image as noise the SIFT matcher does not expect (a Gaussian of half the texels
    one of the camera's pixels spans there)."""
    texels_per_pixel = texels_per_m * PREFILTER_RANGE / PR2.camera.focal_px
    return cv2.GaussianBlur(image, (0, 0), texels_per_pixel / 2, borderType=cv2.BORDER_REPLICATE)


def _cup_mesh(atlas_shape: tuple[int, ...]) -> _Mesh:
    """Closed cylinder, origin at the centre of its bottom face, wall UVs wrapping once around."""
    h_px, w_px = atlas_shape[:2]
    cap_px = w_px // 4
    wall_v0 = cap_px / h_px  # the wall occupies v in [wall_v0, 1]
    n, r, h = _CUP_SEGMENTS, CUP.radius, CUP.height
    verts: list[tuple[float, float, float]] = []
    uvs: list[tuple[float, float]] = []
    normals: list[tuple[float, float, float]] = []
    faces: list[tuple[tuple[int, int, int], ...]] = []
    for i in range(n + 1):  # the seam repeats the first column with u = 1
        a = 2 * math.pi * i / n
        c, s = math.cos(a), math.sin(a)
        verts += [(r * c, r * s, 0.0), (r * c, r * s, h)]
        uvs += [(i / n, wall_v0), (i / n, 1.0)]
        normals.append((c, s, 0.0))
    for i in range(n):
        b0, t0, b1, t1 = 2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3
        faces += [((b0, b0, i), (b1, b1, i + 1), (t1, t1, i + 1)), ((b0, b0, i), (t1, t1, i + 1), (t0, t0, i))]
    cap_centre = (cap_px / 2 / w_px, cap_px / 2 / h_px)
    cap_radius = (cap_px / 2 - 2) / w_px, (cap_px / 2 - 2) / h_px
    for z, nz in ((h, 1.0), (0.0, -1.0)):
        centre = len(verts)
        verts.append((0.0, 0.0, z))
        uvs.append(cap_centre)
        normals.append((0.0, 0.0, nz))
        normal = len(normals) - 1
        ring0 = len(verts)
        for i in range(n):
            a = 2 * math.pi * i / n
            verts.append((r * math.cos(a), r * math.sin(a), z))
            uvs.append((cap_centre[0] + cap_radius[0] * math.cos(a), cap_centre[1] + cap_radius[1] * math.sin(a)))
        for i in range(n):
            j, k = ring0 + i, ring0 + (i + 1) % n
            tri = (centre, j, k) if nz > 0 else (centre, k, j)
            faces.append(tuple((v, v, normal) for v in tri))
    return _Mesh(verts, uvs, normals, faces)


def _sandwich_texture() -> np.ndarray:
    """Atlas: bread slice (crust rim, crumb speckles) on the left, layered side on the right."""
    rng = np.random.default_rng(5)
    size = 256
    atlas = np.zeros((size, 2 * size, 3), np.uint8)
    atlas[:, :size] = _bgr(SANDWICH.crust_rgb)
    cv2.rectangle(atlas, (10, 10), (size - 11, size - 11), _bgr(SANDWICH.bread_rgb), -1)
    for x, y in rng.integers(14, size - 14, size=(160, 2)):
        cv2.circle(atlas, (int(x), int(y)), int(rng.integers(1, 4)), _bgr(SANDWICH.crust_rgb), -1)
    layers = [(0.30, SANDWICH.bread_rgb), (0.10, SANDWICH.crust_rgb), (0.12, SANDWICH.tomato_rgb),
              (0.18, SANDWICH.lettuce_rgb), (0.30, SANDWICH.bread_rgb)]
    y = 0.0
    for fraction, rgb in layers:  # top of the image is the top of the sandwich
        y1 = y + fraction * size
        atlas[int(y):int(round(y1)), size:] = _bgr(rgb)
        y = y1
    for x in range(size, 2 * size, 18):  # wavy lettuce edge
        cv2.circle(atlas, (x, int(0.52 * size)), 9, _bgr(SANDWICH.lettuce_rgb), -1)
    return atlas


def wedge_corners() -> list[tuple[float, float]]:
    """The wedge's footprint corners, counter-clockwise, about the footprint's centroid."""
    leg = SANDWICH.leg
    c = leg / 3
    return [(-c, -c), (leg - c, -c), (-c, leg - c)]


def _sandwich_mesh() -> _Mesh:
    """Right-triangle wedge; origin at the bottom face's centroid so `position` is the footprint centre."""
    t = SANDWICH.thickness
    corners = wedge_corners()
    verts: list[tuple[float, float, float]] = []
    uvs: list[tuple[float, float]] = []
    normals: list[tuple[float, float, float]] = []
    faces: list[tuple[tuple[int, int, int], ...]] = []

    def quad_or_tri(points: list[tuple[float, float, float]], texcoords: list[tuple[float, float]],
                    normal: tuple[float, float, float]) -> None:
        base = len(verts)
        verts.extend(points)
        uvs.extend(texcoords)
        normals.append(normal)
        nidx = len(normals) - 1
        for k in range(1, len(points) - 1):
            faces.append(tuple((base + m, base + m, nidx) for m in (0, k, k + 1)))

    leg, c = SANDWICH.leg, SANDWICH.leg / 3
    slice_uv = [((x + c) / leg * 0.5, (y + c) / leg) for x, y in corners]
    quad_or_tri([(x, y, t) for x, y in corners], slice_uv, (0.0, 0.0, 1.0))
    quad_or_tri([(x, y, 0.0) for x, y in reversed(corners)], list(reversed(slice_uv)), (0.0, 0.0, -1.0))
    for i in range(3):
        (x0, y0), (x1, y1) = corners[i], corners[(i + 1) % 3]
        length = math.hypot(x1 - x0, y1 - y0)
        normal = ((y1 - y0) / length, -(x1 - x0) / length, 0.0)
        quad_or_tri([(x0, y0, 0.0), (x1, y1, 0.0), (x1, y1, t), (x0, y0, t)],
                    [(0.5, 0.0), (1.0, 0.0), (1.0, 1.0), (0.5, 1.0)], normal)
    return _Mesh(verts, uvs, normals, faces)


def _cached(kind: str, key_parts: list[bytes]) -> Path:
    """Cache stem for a generated mesh; this module's own source is part of the key, so that a
    change to how meshes are made never reuses stale files."""
    digest = hashlib.sha1(b"|".join([kind.encode(), Path(__file__).read_bytes(), *key_parts])).hexdigest()[:12]
    return model_cache_dir() / f"{kind}_{digest}"


def cup_mesh_path(logo: str | None, texture_dir: Path = TEXTURE_DIR) -> Path:
    """The textured OBJ of a cup wearing `logo` (None: a plain cup), generated on first use."""
    image = None
    key = [repr(CUP).encode()]
    if logo is not None:
        path = logo_path(logo, texture_dir)
        key.append(path.read_bytes())
        image = cv2.imread(str(path), cv2.IMREAD_COLOR)
        if image is None:
            raise ObjectModelError(f"{path} is not a readable image")
    atlas = _cup_texture(image)
    return _cup_mesh(atlas.shape).write(_cached("cup", key), atlas)


def sandwich_mesh_path() -> Path:
    return _sandwich_mesh().write(_cached("sandwich", [repr(SANDWICH).encode()]), _sandwich_texture())


def inertia_xml(mass: float, ixx: float, iyy: float, izz: float, com_z: float, ixy: float = 0.0) -> str:
    return (f"<inertial><pose>0 0 {com_z:.5f} 0 0 0</pose><mass>{mass}</mass><inertia>"
            f"<ixx>{ixx:.3e}</ixx><iyy>{iyy:.3e}</iyy><izz>{izz:.3e}</izz>"
            f"<ixy>{ixy:.3e}</ixy><ixz>0</ixz><iyz>0</iyz></inertia></inertial>")


PROXIMITY = (f"<drake:proximity_properties><drake:mu_static>{_FRICTION[0]}</drake:mu_static>"
              f"<drake:mu_dynamic>{_FRICTION[1]}</drake:mu_dynamic></drake:proximity_properties>")
_FOOT_RADIUS = 0.005
_FOOT_DROP = 0.001  # how far the feet reach below the bottom face


def feet(points: list[tuple[float, float]]) -> str:
    """Small collision spheres under the bottom face.

    Point contact gives a flat face on a table a single contact point, on which the body rocks
    and, under a gripper or in an elevator car, can blow up; several feet give it a stable stance.
    """
    z = _FOOT_RADIUS - _FOOT_DROP
    return "".join(f"<collision name='foot_{k}'><pose>{x:.5f} {y:.5f} {z:.5f} 0 0 0</pose><geometry><sphere>"
                   f"<radius>{_FOOT_RADIUS}</radius></sphere></geometry>{PROXIMITY}</collision>"
                   for k, (x, y) in enumerate(points))


@dataclass(frozen=True)
class BodyModel:
    """A class's body as SDF fragments of its link: inertial, visual(s), collision(s)."""

    inertial: str
    visual: str
    collision: str


def mesh_visual(mesh: Path, rgba: tuple[float, float, float, float] | None = None) -> str:
    """A visual of an OBJ mesh; `rgba`: its colour when the mesh has no material of its own."""
    material = "" if rgba is None else f"<material><diffuse>{' '.join(f'{c:g}' for c in rgba)}</diffuse></material>"
    return f"<visual name='visual'><geometry><mesh><uri>{mesh.as_uri()}</uri></mesh></geometry>{material}</visual>"


def convex_collision(mesh: Path, name: str = "collision") -> str:
    return (f"<collision name='{name}'><geometry><mesh><uri>{mesh.as_uri()}</uri>"
            f"<drake:declare_convex/></mesh></geometry>{PROXIMITY}</collision>")


def cylinder_collision(name: str, radius: float, length: float, z: float) -> str:
    """A collision cylinder about the body's z axis, centred `z` above its bottom face."""
    return (f"<collision name='{name}'><pose>0 0 {z:.5f} 0 0 0</pose><geometry><cylinder><radius>{radius}</radius>"
            f"<length>{length}</length></cylinder></geometry>{PROXIMITY}</collision>")


def cylinder_inertial(mass: float, radius: float, height: float) -> str:
    """A solid cylinder's inertia, standing on the body's bottom face."""
    lateral = mass * (3 * radius * radius + height * height) / 12
    return inertia_xml(mass, lateral, lateral, mass * radius * radius / 2, height / 2)


def tripod(radius: float) -> list[tuple[float, float]]:
    """Three feet just inside a round bottom of `radius`."""
    rim = radius - _FOOT_RADIUS
    return [(rim * math.cos(2 * math.pi * k / 3), rim * math.sin(2 * math.pi * k / 3)) for k in range(3)]


def cup_body(obj: WorldObject) -> BodyModel:
    mesh = cup_mesh_path(obj.logo)
    r, h = CUP.radius, CUP.height
    return BodyModel(cylinder_inertial(CUP.mass, r, h), mesh_visual(mesh),
                     cylinder_collision("collision", r, h, h / 2) + feet(tripod(r)))


def sandwich_body(obj: WorldObject) -> BodyModel:
    mesh = sandwich_mesh_path()
    m, a, t = SANDWICH.mass, SANDWICH.leg, SANDWICH.thickness
    # A right-triangle plate of legs a about its centroid: Ixx = Iyy = m a^2/18 (+ thickness), Ixy = m a^2/36.
    ixx = m * a * a / 18 + m * t * t / 12
    inertial = inertia_xml(m, ixx, ixx, m * a * a / 9, t / 2, ixy=m * a * a / 36)
    inset = 2 * _FOOT_RADIUS / a  # pull each corner towards the centroid by about a foot's diameter
    corners = [(x * (1 - 3 * inset), y * (1 - 3 * inset)) for x, y in wedge_corners()]
    return BodyModel(inertial, mesh_visual(mesh), convex_collision(mesh) + feet(corners))
