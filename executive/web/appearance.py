"""Images of an object's visual appearance for the location list (the paper: "if available an image").

Known instances: the latest camera crop from the perception events of the server's earlier missions. An
"observation" event names the map instance a detection was recorded as and its position; the perception event
before it holds that detection with the camera image. The crop is found in the image alone: the annotated
`<image>_detections.png` beside it differs from the raw image by the detection boxes (executive/drake/
perception.py draws them pure green, two pixels wide), so the box outlines are the green difference, cleaned of
the label text by keeping only straight runs longer than a label's letters. Boxes and detections are matched
left to right (a detection's image column follows its bearing from the robot, the head having no roll).
Without an annotated image (or boxes to match), the whole camera image stands for the object.

Classes: the class's model (executive/drake/object_models.py, or that of its nearest modelled ancestor),
rendered once by render_model.py in a child process and cached on disk.
"""
from __future__ import annotations

import asyncio
import hashlib
import json
import logging
import math
import multiprocessing
import threading
from concurrent.futures import Future
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Iterable

import cv2
import numpy as np

from executive.drake.object_classes import CLASSES
from executive.drake.object_models import model_cache_dir
from knowledge.semantic_map import TypeHierarchy

log = logging.getLogger(__name__)

BOX_COLOUR = (0, 255, 0)  # BGR of the detection boxes in *_detections.png
LABEL_LETTER = 14  # pixels: no stroke of the boxes' labels (OpenCV's simplex font at scale 0.5) is longer
SAME_DETECTION = 0.02  # metres between an observation's position and a detection's: the same object
CROP_MARGIN = 0.25  # of the box's size, kept round the box
CROP_SIZE = 160  # pixels: the longer side of a crop
RENDER_TIMEOUT = 120.0  # seconds a class picture may take (a cold Drake import included)


@dataclass(frozen=True)
class Sighting:
    """Where a known instance was last seen: a camera image and the detection in it."""

    image: Path
    annotated: Path
    index: int  # the detection's position left to right among `count` in the image
    count: int
    version: str  # changes with each new sighting (for the browser's cache)


def _bearing(robot: dict[str, Any], look_at: list[float], position: list[float]) -> float:
    """The detection's bearing left of the view direction (radians), seen from the robot's base."""
    ahead = math.atan2(look_at[1] - robot["y"], look_at[0] - robot["x"])
    return math.remainder(math.atan2(position[1] - robot["y"], position[0] - robot["x"]) - ahead, math.tau)


def sightings(run_dir: Path, events: Iterable[dict[str, Any]]) -> dict[str, Sighting]:
    """The last sighting of every instance a run's events recorded."""
    found: dict[str, Sighting] = {}
    perceptions: list[dict[str, Any]] = []
    for event in events:
        if event.get("kind") == "perception" and event.get("robot"):
            perceptions.append(event)
        elif event.get("kind") == "observation":
            # The recorded detection is the best view of the visit: in the latest image that shows it.
            for perception in reversed(perceptions):
                detections = [d for d in perception.get("detections", []) if d.get("image")]
                matching = [i for i, d in enumerate(detections)
                            if math.dist(d["position"], event["position"]) <= SAME_DETECTION]
                if matching:
                    break
            else:
                continue
            robot, look_at = perception["robot"], perception["look_at"]
            order = sorted(range(len(detections)), key=lambda i: -_bearing(robot, look_at, detections[i]["position"]))
            image = run_dir / "camera" / Path(detections[matching[0]]["image"]).name  # wherever the run was
            found[event["instance"]] = Sighting(image, image.with_name(f"{image.stem}_detections.png"),
                                                order.index(matching[0]), len(detections),
                                                f"{run_dir.name}-{perception['tick']}")
    return found


def place_views(run_dir: Path, events: Iterable[dict[str, Any]]) -> dict[str, Sighting]:
    """The last camera image a run took of each place it searched (the robot's view of what the place faces):
    the picture of the place's row in the list, whole (no detection to cut out)."""
    found: dict[str, Sighting] = {}
    for event in events:
        if event.get("kind") == "perception" and event.get("images") and event.get("candidate"):
            image = run_dir / "camera" / Path(event["images"][-1]).name
            found[event["candidate"]] = Sighting(image, image.with_name(f"{image.stem}_detections.png"), 0, 0,
                                                 f"{run_dir.name}-{event.get('tick', 0)}")
    return found


def detection_boxes(raw: np.ndarray, annotated: np.ndarray) -> list[tuple[int, int, int, int]]:
    """The detection boxes drawn into `annotated` over `raw`, as (x0, y0, x1, y1), left to right."""
    drawn = np.all(annotated == BOX_COLOUR, axis=2) & np.any(raw != BOX_COLOUR, axis=2)
    mask = drawn.astype(np.uint8)
    length = LABEL_LETTER + 1
    lines = cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((1, length), np.uint8)) | \
        cv2.morphologyEx(mask, cv2.MORPH_OPEN, np.ones((length, 1), np.uint8))
    contours, _ = cv2.findContours(lines, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    boxes = [cv2.boundingRect(c) for c in contours]
    return sorted(((x, y, x + w, y + h) for x, y, w, h in boxes if w >= length and h >= length), key=lambda b: b[0])


def crop_png(sighting: Sighting) -> bytes:
    """The sighting's object cut out of its camera image (or the whole image), as PNG."""
    raw = cv2.imread(str(sighting.image), cv2.IMREAD_COLOR)
    if raw is None:
        raise FileNotFoundError(f"{sighting.image}: no readable camera image")
    annotated = cv2.imread(str(sighting.annotated), cv2.IMREAD_COLOR) if sighting.annotated.is_file() else None
    picture = raw
    if annotated is not None and annotated.shape == raw.shape:
        boxes = detection_boxes(raw, annotated)
        if sighting.count and (len(boxes) == sighting.count or len(boxes) == 1):
            x0, y0, x1, y1 = boxes[sighting.index if len(boxes) == sighting.count else 0]
            mx, my = int(CROP_MARGIN * (x1 - x0)), int(CROP_MARGIN * (y1 - y0))
            height, width = raw.shape[:2]
            picture = raw[max(0, y0 - my):min(height, y1 + my), max(0, x0 - mx):min(width, x1 + mx)]
    scale = CROP_SIZE / max(picture.shape[:2])
    picture = cv2.resize(picture, None, fx=scale, fy=scale,
                         interpolation=cv2.INTER_AREA if scale < 1 else cv2.INTER_CUBIC)
    ok, png = cv2.imencode(".png", picture)
    if not ok:
        raise ValueError(f"cannot encode a crop of {sighting.image}")
    return png.tobytes()


class InstanceImages:
    """The latest sighting of each known instance over the server's missions, and their crops (cached); and the
    latest view of each place searched (`place_views`), which stands for a place's row."""

    def __init__(self) -> None:
        self._sightings: dict[str, Sighting] = {}
        self._places: dict[str, Sighting] = {}
        self._crops: dict[Sighting, bytes] = {}

    def add_run(self, run_dir: Path) -> None:
        """Take in a finished run's events (later runs replace earlier sightings)."""
        path = run_dir / "events.jsonl"
        try:
            lines = path.read_text(encoding="utf-8").splitlines()
        except OSError:
            return
        events = []
        for line in lines:
            try:
                events.append(json.loads(line))
            except json.JSONDecodeError:  # a run killed mid-line leaves a partial last line
                log.debug("%s: skipping a partial line", path)
        self._sightings.update(sightings(run_dir, events))
        self._places.update(place_views(run_dir, events))

    def _of(self, name: str, place: bool) -> Sighting | None:
        return (self._places if place else self._sightings).get(name)

    def version(self, name: str, place: bool = False) -> str | None:
        sighting = self._of(name, place)
        return sighting.version if sighting is not None and sighting.image.is_file() else None

    def png(self, name: str, place: bool = False) -> bytes | None:
        sighting = self._of(name, place)
        if sighting is None or not sighting.image.is_file():
            return None
        if sighting not in self._crops:
            self._crops[sighting] = crop_png(sighting)
        return self._crops[sighting]


def _model_digest() -> str:
    """Changes whenever the models or the way they are drawn change, so no stale picture is served."""
    from executive.drake import kitchenware_models, object_classes, object_models
    from executive.web import render_model

    sources = b"".join(Path(module.__file__).read_bytes()
                       for module in (object_classes, object_models, kitchenware_models, render_model))
    return hashlib.sha1(sources).hexdigest()[:12]


def _render_in_child(object_class: str, out: Path) -> None:
    """The child process: render, or log why not (the parent sees no picture and says so)."""
    logging.basicConfig(level=logging.INFO, format="%(asctime)s %(levelname)s %(name)s: %(message)s",
                        datefmt="%H:%M:%S")
    from executive.web.render_model import render_class_model

    try:
        render_class_model(object_class, out)
    except Exception:  # noqa: BLE001 - the exit code tells the parent
        log.exception("rendering the %s model failed", object_class)
        raise SystemExit(1) from None


class ClassImages:
    """Rendered pictures of class models, one per class, cached in `cache_dir` (by default beside the generated
    meshes, executive/drake/object_models.py's cache, so that every server renders a class once); rendered in a
    child process."""

    def __init__(self, hierarchy: TypeHierarchy, cache_dir: Path | None = None):
        self.cache_dir, self.hierarchy = cache_dir or model_cache_dir() / "pictures", hierarchy
        self.digest = _model_digest()  # in the pictures' names and URLs: a changed model is never served stale
        self._modelled: dict[str, str | None] = {}
        self._renders: dict[str, Future] = {}
        self._children: set[multiprocessing.process.BaseProcess] = set()

    def modelled_class(self, concept: str) -> str | None:
        """The class whose model shows `concept`: itself, else its most specific ancestor with a model."""
        if concept not in self._modelled:
            ancestors = sorted(self.hierarchy.ancestors.get(concept, frozenset()) - {concept},
                               key=lambda a: (-len(self.hierarchy.ancestors.get(a, ())), a))
            self._modelled[concept] = next((c for c in (concept, *ancestors) if self._has_model(c)), None)
        return self._modelled[concept]

    @staticmethod
    def _has_model(object_class: str) -> bool:
        return object_class in CLASSES

    def path(self, modelled: str) -> Path:
        return self.cache_dir / f"model-{modelled}-{self.digest}.png"

    async def rendered(self, modelled: str) -> Path:
        """The class's picture, rendering it first if it is not cached (RuntimeError if that fails)."""
        target = self.path(modelled)
        if target.is_file():
            return target
        future = self._renders.get(modelled)
        if future is None or future.cancelled() or (future.done() and future.exception() is not None):
            future = self._renders[modelled] = self._render(modelled, target)
        try:
            await asyncio.shield(asyncio.wrap_future(future))  # a browser that leaves does not stop the render
        except RuntimeError as error:  # a broken renderer leaves the list without the picture
            log.warning("rendering the %s model failed: %s", modelled, error)
            raise RuntimeError(f"rendering the {modelled} model failed: {error}") from None
        return target

    def _render(self, modelled: str, target: Path) -> Future:
        """Render in a fresh child process (a crash or a hang in VTK stays there), watched by a thread."""
        future: Future = Future()
        process = multiprocessing.get_context("forkserver").Process(target=_render_in_child, args=(modelled, target),
                                                                     name=f"render {modelled}", daemon=True)

        def watch() -> None:
            process.join(RENDER_TIMEOUT)
            if process.is_alive():
                process.kill()
                process.join()
            self._children.discard(process)
            if future.cancelled():
                return
            if target.is_file():
                future.set_result(target)
            else:
                future.set_exception(RuntimeError(f"the renderer ended with exit code {process.exitcode}"))

        process.start()
        self._children.add(process)
        threading.Thread(target=watch, name=f"render {modelled}", daemon=True).start()
        return future

    def close(self) -> None:
        for process in list(self._children):
            process.kill()
