"""The PR2's head as one part of the body: its two cameras, the view planning over a furniture top, and
perception on the images alone (executive/drake/perception.py, detectors behind vision.Detector).

The head asks the base where the robot stands and lifts the torso where a view plan needs it higher; an inside of
a container it sees through the opening its door or drawer leaves (the robot's record of the containers).
"""
from __future__ import annotations

import dataclasses
import logging
import math
from pathlib import Path
from typing import Sequence

import cv2

from executive.contract.profile import DETECTION, RENDERING, VIEW_PLANNING
from executive.contract.results import FailureReason
from executive.contract.robot import (MERGE_RADIUS, NARROW, SEARCH, ActionUpdate, ContainerInside, Detection, LookTarget,
                                      ObjectQuery, PerceptionResult, Surface, View, merge_detections)
from executive.drake.actions import ActionFailure, Steps, in_slices, move_joints, running, succeeded
from executive.drake.base import Base
from executive.drake.containers import Containers
from executive.drake.camera import NARROW_CAMERA, SEARCH_CAMERA, HeadCameraSpec, capture
from executive.drake.legibility import logo_view
from executive.drake.object_classes import detected_classes, object_class
from executive.drake.object_models import ObjectExtent
from executive.drake.perception import Perceiver
from executive.drake.simulation import Simulation
from executive.drake.view_planning import HeadKinematics, ViewPlan, ViewPlanner, Window
from executive.drake.vision import BORDER_PX, MIN_SHADING, CutRegion

LOG = logging.getLogger(__name__)

SETTLE_STEP = 0.05  # s of simulated time between checks that the head (or torso) has come to rest
SETTLE_LIMIT = 1.0  # s: a joint still off its target after this long is left where it is
CAMERAS: dict[str, HeadCameraSpec] = {SEARCH: SEARCH_CAMERA, NARROW: NARROW_CAMERA}
READING_TORSO_STEP = 0.05  # m between the torso heights tried for a legible view of a logo


def _found(views: Sequence[View], query: ObjectQuery) -> bool:
    """Whether some view shows an object the query describes (its class or a subclass, and its logo if it names
    one)."""
    accepted = detected_classes(query.object_class)
    return any(d.object_class in accepted and (query.logo is None or d.logo == query.logo)
               for view in views for d in view.detections)



class Head:
    def __init__(self, sim: Simulation, base: Base, output_dir: Path, containers: Containers):
        self.sim, self.base, self.output_dir, self.containers = sim, base, Path(output_dir), containers
        self.images: list[Path] = []  # every camera image it took
        self._perceiver: Perceiver | None = None
        self._kinematics: dict[str, HeadKinematics] = {}

    def hold(self) -> None:
        """Cancel: every joint stays where it is."""
        self.sim.robot_reference.hold(self.sim.time)

    def kinematics(self, camera: str = SEARCH) -> HeadKinematics:
        """The head's kinematics for one of its cameras (SEARCH or NARROW), synced to the robot's current state."""
        kinematics = self._kinematics.get(camera)
        if kinematics is None:
            kinematics = self._kinematics[camera] = HeadKinematics(self.sim.plant, self.sim.world.robot,
                                                                   CAMERAS[camera].frame)
        kinematics.sync(self.sim.plant_context)
        return kinematics

    def head_angles(self, target: Sequence[float], camera: str = SEARCH) -> tuple[float, float]:
        """Pan and tilt that put `target` on a head camera's optical axis (from the robot's kinematics)."""
        return self.kinematics(camera).aim(target)

    def view_planner(self) -> ViewPlanner:
        """The view planner for this robot's search camera and its detector, synced to the current state."""
        return ViewPlanner(self.kinematics(SEARCH), SEARCH_CAMERA.intrinsics(), near=SEARCH_CAMERA.depth_min,
                           border_px=BORDER_PX + 1, min_shading=MIN_SHADING, look_seconds=self.look_seconds())

    def look_seconds(self) -> float:
        """Simulated time a look of the search camera costs, about: the head pans by a view's width at the
        joint's speed limit, then settles."""
        speed = self._joint("head_pan_joint").velocity_upper_limits()[0]
        return SEARCH_CAMERA.fov_x / speed + 2 * SETTLE_STEP

    def _joint(self, name: str):
        return self.sim.plant.GetJointByName(name, self.sim.world.robot)

    def perceive(self, target: LookTarget, query: ObjectQuery) -> Steps:
        """Search with the wide camera (the planned looks at a Surface, or one look at a point, and a look
        again at what an image's border cut), reading the wanted logo of each object found with the
        narrow camera as it goes; a Surface's looks stop once the wanted object is found. A point whose
        logo the narrow camera can read from here is looked at with the narrow camera alone, the wide one
        only if that image shows nothing of the class (the object stands elsewhere than the point)."""
        sim = self.sim
        if sim.search_camera is None:
            raise ActionFailure(FailureReason.NOT_DETECTED, "this simulation has no camera")
        try:
            self.perceiver().check(query)
            extent = object_class(query.object_class).extent
        except ValueError as error:  # PerceptionError, ObjectModelError: a class or logo perception does not know
            raise ActionFailure(FailureReason.INVALID_GOAL, str(error)) from None
        sim.show_level(self.base.level().name)
        if isinstance(target, ContainerInside):
            inside = self.containers.view(target.part)
            views: list[View] = []
            complete = True
            for surface in inside.surfaces:  # shelf by shelf, through the opening
                complete &= yield from self._cover(surface, extent, query, views, inside.window)
                if _found(views, query):
                    break
            return self._perceived(query, views, complete)
        if isinstance(target, Surface):
            views = []
            complete = yield from self._cover(target, extent, query, views)
            return self._perceived(query, views, complete)
        else:
            looks = [tuple(float(v) for v in target)]
            torso = self.reading_torso(looks[0], query.object_class) if self._reads_logos(query) else None
            if torso is not None:
                yield from self._move_torso(torso)
            cameras = (NARROW, SEARCH) if torso is not None else (SEARCH,)
        views = []
        for camera in cameras:
            complete = yield from self._sweep(camera, looks, target, extent, query, views)
            if any(d.object_class in detected_classes(query.object_class) for view in views for d in view.detections):
                break
        return self._perceived(query, views, complete)

    def _cover(self, surface: Surface, extent: ObjectExtent, query: ObjectQuery, views: list[View],
               window: Window | None = None) -> Steps:
        """Plan the looks that show `surface` (through `window`), lift the torso to the plan's height and take them;
        appends the views, returns whether every look was taken."""
        plan = yield from in_slices(self.view_planner().planning(surface, extent, window), 0.01, "planning the looks",
                                      self.sim.profile, VIEW_PLANNING)
        LOG.info("perceive %s on %s: %d looks at torso %.3f m (%.0f%% of the top seen whole)", query,
                 surface.name, len(plan.looks), plan.torso, 100 * plan.coverage)
        yield running(0.02, f"planned {len(plan.looks)} looks")
        yield from self._lift_torso(plan)
        return (yield from self._sweep(SEARCH, list(plan.looks), surface, extent, query, views))

    def _sweep(self, camera: str, looks: Sequence[tuple[float, float, float]], target: LookTarget,
               extent: ObjectExtent, query: ObjectQuery, views: list[View]) -> Steps:
        """Take `looks` with `camera`, reading logos after each, then look again at what the borders cut;
        appends the views, stops early at the object the query describes, returns whether every look was taken."""
        cut = []
        for k, look in enumerate(looks):
            progress = 0.1 + 0.8 * k / len(looks)
            view, view_cut = yield from self._look(camera, look, query, progress)
            views.append(view)
            cut += view_cut
            views += yield from self._read_attributes(views, query, progress)
            if k + 1 < len(looks) and _found(views, query):
                LOG.info("perceive %s: found after %d of %d looks, the rest not taken", query, k + 1, len(looks))
                return False
        if not _found(views, query):
            for centroid in self._to_recentre(cut, views, target, extent):
                LOG.info("perceive %s: looking again centred on a region the border cut at %s", query, centroid)
                view, _ = yield from self._look(camera, centroid, query, 0.9)
                views.append(view)
                views += yield from self._read_attributes(views, query, 0.9)
        return True

    @staticmethod
    def _perceived(query: ObjectQuery, views: list[View], complete: bool) -> ActionUpdate:
        detections = merge_detections(d for view in views for d in view.detections)
        LOG.info("perceive %s: %d detections in %d images", query, len(detections), len(views))
        return succeeded(f"{len(detections)} {query.object_class} detections in {len(views)} images",
                         PerceptionResult(detections, tuple(views), complete))

    def _reads_logos(self, query: ObjectQuery) -> bool:
        """Whether the query wants a logo read of a class that wears one."""
        return query.logo is not None and self.perceiver().reads_logos(query.object_class)

    def legible_from(self, base_xy_yaw: tuple[float, float, float] | None, torso: float, point: Sequence[float],
                     class_name: str) -> bool:
        """Whether the narrow camera, the base at `base_xy_yaw` (None: where it stands) and the torso at `torso`,
        the head aimed at `point`, sees the logo of a `class_name` object detected there legibly."""
        kinematics = self.kinematics(NARROW)
        if base_xy_yaw is not None:
            kinematics.stand_at(*base_xy_yaw)
        kinematics.set_torso(torso)
        camera = kinematics.camera_pose(*kinematics.aim(point)).translation()
        logo_height = object_class(class_name).logo_height
        if logo_height is None:
            return False
        return logo_view(camera, point, logo_height, NARROW_CAMERA.intrinsics().fy).legible(NARROW_CAMERA)

    def reading_torso(self, point: Sequence[float], class_name: str,
                      base_xy_yaw: tuple[float, float, float] | None = None) -> float | None:
        """The torso height, nearest the current one, from which the logo of the `class_name` object detected at
        `point` is legible (the base where it stands, or at `base_xy_yaw`); None if it is from none."""
        kinematics = self.kinematics(NARROW)
        (low, high), now = kinematics.torso_travel, kinematics.torso
        steps = int(math.floor((high - low) / READING_TORSO_STEP + 1e-9))
        heights = sorted({now, *(low + k * READING_TORSO_STEP for k in range(steps + 1)), high},
                         key=lambda h: abs(h - now))
        return next((h for h in heights if self.legible_from(base_xy_yaw, h, point, class_name)), None)

    def _read_attributes(self, views: list[View], query: ObjectQuery, progress: float) -> Steps:
        """Narrow looks at the objects found so far whose logo the query wants read and no narrow image has
        shown yet, nearest first, until the wanted one is found; returns their views. An object whose logo is
        legible from no torso height here is left unread (not `legible`): the tree looks for a stance nearer."""
        if not self._reads_logos(query):
            return []
        narrow = [p for view in views if view.camera == NARROW
                  for p in (view.look_at, *(d.position for d in view.detections))]
        base = self.base.pose()
        unread = [d for d in merge_detections(d for view in views for d in view.detections)
                  if d.object_class == query.object_class and d.logo is None
                  and all(math.dist(d.position, p) > MERGE_RADIUS for p in narrow)]
        read: list[View] = []
        for detection in sorted(unread, key=lambda d: math.hypot(d.position[0] - base.x, d.position[1] - base.y)):
            torso = self.reading_torso(detection.position, detection.object_class)
            if torso is None:
                continue
            yield from self._move_torso(torso)
            view, _ = yield from self._look(NARROW, detection.position, query, progress)
            read.append(view)
            if _found(read, query):
                break
        return read

    def _move_torso(self, height: float) -> Steps:
        """Move the torso to `height` (at the joint's speed), if it is not there."""
        joint = self._joint("torso_lift_joint")
        now = joint.get_translation(self.sim.plant_context)
        if abs(height - now) < 1e-3:
            return
        duration = abs(height - now) / joint.velocity_upper_limits()[0]
        yield from move_joints(self.sim, {"torso_lift_joint": height}, duration, 0.02, 0.1, settle=0.0,
                               message="lifting the torso" if height > now else "lowering the torso")
        yield from self._settle({"torso_lift_joint": height}, 1e-3, 0.1)

    def _lift_torso(self, plan: ViewPlan) -> Steps:
        """Move the torso to the plan's height, if the plan needs another one."""
        yield from self._move_torso(plan.torso)

    def _settle(self, targets: dict[str, float], tolerance: float, progress: float) -> Steps:
        """Wait until the joints are within `tolerance` of their targets (or SETTLE_LIMIT has passed)."""
        waited = 0.0
        while waited < SETTLE_LIMIT and any(abs(self.sim.joint_position(n) - q) > tolerance for n, q in targets.items()):
            self.sim.advance(SETTLE_STEP)
            waited += SETTLE_STEP
            yield running(progress, "settling")

    def _look(self, camera: str, look_at: tuple[float, float, float], query: ObjectQuery, progress: float) -> Steps:
        """Point `camera` (SEARCH or NARROW) at `look_at`, render, detect (reading logos where the camera
        can): the View and the regions the border cut."""
        sim, spec = self.sim, CAMERAS[camera]
        pan, tilt = self.head_angles(look_at, camera)
        targets = {"head_pan_joint": pan, "head_tilt_joint": tilt}
        duration = max(abs(q - sim.joint_position(n)) / self._joint(n).velocity_upper_limits()[0]
                       for n, q in targets.items())
        yield from move_joints(sim, targets, duration, progress, progress, settle=SETTLE_STEP,
                               message="pointing the head", transit=True, glide_arrival=True)
        # Rest to within a pixel's angle, so that the image is the one the plan counted on.
        yield from self._settle(targets, 1.0 / spec.intrinsics().fy, progress)
        with sim.profile.timing(RENDERING):
            frame = capture(sim.search_camera if camera == SEARCH else sim.narrow_camera, sim.context)
        camera_dir = self.output_dir / "camera"
        camera_dir.mkdir(parents=True, exist_ok=True)
        stem = f"{len(self.images) + 1:03d}_{camera}_{query.object_class.lower()}{'_' + query.logo if query.logo else ''}"
        image_path = camera_dir / f"{stem}.png"
        cv2.imwrite(str(image_path), cv2.cvtColor(frame.rgb, cv2.COLOR_RGB2BGR))
        self.images.append(image_path)
        with sim.profile.timing(DETECTION):
            analysis = self.perceiver().analyse(frame.rgb, frame.depth, frame.intrinsics.K,
                                                frame.X_WC.GetAsMatrix4(), query,
                                                debug_path=camera_dir / f"{stem}_detections.png",
                                                read_logos=spec.logo_min_px is not None, max_range=spec.depth_max)
        camera_xyz = frame.X_WC.translation()
        detections = tuple(dataclasses.replace(d, image_path=image_path, legible=self._legible_in(d, camera_xyz, spec))
                           for d in analysis.detections)
        LOG.debug("%s look at %s: %d detections, %d cut by the border (%s)", camera,
                  tuple(round(v, 3) for v in look_at), len(detections), len(analysis.cut), image_path.name)
        yield running(progress, f"looked at ({look_at[0]:.2f}, {look_at[1]:.2f}, {look_at[2]:.2f})")
        return View(look_at, image_path, detections, camera), analysis.cut

    @staticmethod
    def _legible_in(detection: Detection, camera_xyz: Sequence[float], spec: HeadCameraSpec) -> bool:
        """Whether the image, taken from `camera_xyz`, showed the detected object's logo legibly."""
        logo_height = object_class(detection.object_class).logo_height
        if logo_height is None:
            return False
        return logo_view(camera_xyz, detection.position, logo_height, spec.intrinsics().fy).legible(spec)

    @staticmethod
    def _to_recentre(cut: Sequence[CutRegion], views: list[View], target: LookTarget,
                     extent: ObjectExtent) -> list[tuple[float, float, float]]:
        """Centroids of cut regions worth a look of their own: where an object of the class could stand
        (over the surface, or about as high as the point looked at), not already seen whole in some
        view, one look per object."""
        whole = [d.position for view in views for d in view.detections]
        chosen: list[tuple[float, float, float]] = []
        for region in cut:
            x, y, z = region.centroid
            if isinstance(target, Surface):
                top = target.centre[2]
                if not (target.contains((x, y), inset=-extent.radius) and top - extent.height <= z <= top + 2 * extent.height):
                    continue
            elif abs(z - target[2]) > extent.height:
                continue
            if any(math.hypot(x - p[0], y - p[1]) <= extent.radius + MERGE_RADIUS for p in [*whole, *chosen]):
                continue
            chosen.append(region.centroid)
        return chosen

    def perceiver(self) -> Perceiver:
        if self._perceiver is None:
            self._perceiver = Perceiver()
        return self._perceiver
