"""PNG figures of the evaluation (matplotlib, Agg backend, no display needed).

- `path_cost_heatmap`: every floor's rooms coloured by the path cost from one room, like
  Kunze et al.'s figure 4;
- `strategy_comparison`: each strategy's distribution of travel costs over the same trials;
- `learning_plot`: each strategy's regret (its expected cost under the truth over the optimal order's on the
  truth) as experience accumulates;
- `sweep_floors`: a placement sweep's sampled object poses on each floor, coloured by outcome.
"""
from __future__ import annotations

import logging
import math
from pathlib import Path
from typing import Sequence

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402
from matplotlib.patches import Rectangle  # noqa: E402

from executive.batch import outcomes  # noqa: E402
from knowledge.evaluation import REGRET_WINDOW, Evaluation, LearningPoint, pooled_regret  # noqa: E402
from knowledge.model import Pose, Room, Size  # noqa: E402
from knowledge.semantic_map import SemanticMap  # noqa: E402
from knowledge.path_cost import RobotLocation  # noqa: E402
from knowledge.predicates import KnowledgeBase  # noqa: E402
from knowledge.semantic_map import UnknownTermError  # noqa: E402

log = logging.getLogger(__name__)
COLOURMAP = "RdYlGn_r"  # near = green, far = red, as in the paper's figure


def room_costs(kb: KnowledgeBase, from_room: str) -> tuple[np.ndarray, RobotLocation]:
    """Path cost from a room's centre to the centre of every map room (inf where unreachable)."""
    entity = kb.map.entity(from_room)
    rooms = kb.map.rooms
    if not isinstance(entity, Room):
        raise UnknownTermError("room", from_room, (room.name for room in rooms))
    start = RobotLocation.on_level(kb.map, entity.level, entity.pose.x, entity.pose.y)
    levels = kb.cost_model.level_indices([room.level for room in rooms])
    xy = np.array([room.pose.xy() for room in rooms]).reshape(-1, 2)
    return kb.cost_model.costs(start, levels, xy), start


def path_cost_heatmap(kb: KnowledgeBase, from_room: str, path: Path) -> Path:
    """One panel per floor, top floor first; the start room is outlined in black."""
    costs, _ = room_costs(kb, from_room)
    levels = sorted(kb.map.levels, key=lambda level: -level.floor_number)
    finite = costs[np.isfinite(costs)]
    norm = matplotlib.colors.Normalize(vmin=0.0, vmax=float(finite.max()) if len(finite) else 1.0)
    cmap = matplotlib.colormaps[COLOURMAP]
    columns = min(2, len(levels))
    rows = math.ceil(len(levels) / columns)
    figure, axes = plt.subplots(rows, columns, figsize=(6.5 * columns, 3.6 * rows), squeeze=False)
    boxes = [(e.pose, e.size) for e in (*kb.map.rooms, *kb.map.elevators)]
    low = np.min([(p.x - s.depth / 2, p.y - s.width / 2) for p, s in boxes], axis=0) - 1.0
    high = np.max([(p.x + s.depth / 2, p.y + s.width / 2) for p, s in boxes], axis=0) + 1.0
    for ax, level in zip(axes.flat, levels):
        for room, cost in zip(kb.map.rooms, costs):
            if room.level != level.name:
                continue
            depth, width = room.size.depth, room.size.width
            corner = (room.pose.x - depth / 2, room.pose.y - width / 2)
            colour = cmap(norm(cost)) if math.isfinite(cost) else "lightgrey"
            start = room.name == from_room
            ax.add_patch(Rectangle(corner, depth, width, angle=math.degrees(room.pose.yaw), rotation_point="center",
                                   facecolor=colour, edgecolor="black" if start else "white",
                                   linewidth=2.5 if start else 0.6))
            if depth * width > 8:
                ax.text(room.pose.x, room.pose.y, f"{cost:.0f}" if math.isfinite(cost) else "-",
                        ha="center", va="center", fontsize=6)
        for door in kb.map.elevators_on(level.name):
            ax.add_patch(Rectangle((door.pose.x - door.size.depth / 2, door.pose.y - door.size.width / 2),
                                   door.size.depth, door.size.width, facecolor="gold", edgecolor="black"))
        ax.set_title(f"floor {level.floor_number} ({level.name})", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(low[0], high[0])  # one frame for every floor, so the panels line up
        ax.set_ylim(low[1], high[1])
        ax.tick_params(labelsize=7)
    for ax in list(axes.flat)[len(levels):]:
        ax.axis("off")
    figure.colorbar(matplotlib.cm.ScalarMappable(norm=norm, cmap=cmap), ax=axes, shrink=0.8,
                    label=f"path cost from {from_room}")
    figure.suptitle(f"{kb.map.name}: path costs from {from_room} (elevators in yellow)")
    return _save(figure, path)


def strategy_comparison(evaluation: Evaluation, title: str, path: Path) -> Path:
    """Box plots of travel cost until found, with the sampled mean (dot) and the exact expectation (x)."""
    names = [r.strategy for r in evaluation.results]
    data = [evaluation.outcomes.costs[name] for name in names]
    figure, ax = plt.subplots(figsize=(1.4 * len(names) + 2.5, 4.2))
    ax.boxplot(data, showfliers=False, whis=(5, 95))
    ax.set_xticks(range(1, len(names) + 1), names)
    positions = np.arange(1, len(names) + 1)
    ax.plot(positions, [r.mean_cost for r in evaluation.results], "o", color="tab:blue", label="sampled mean")
    ax.plot(positions, [r.expected_cost for r in evaluation.results], "x", color="tab:red", markersize=9,
            label="exact expected cost (belief)")
    ax.axhline(evaluation.budget, color="grey", linestyle=":", label=f"budget {evaluation.budget:.0f}")
    ax.set_ylabel("travel cost until found")
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7, loc="upper left")
    return _save(figure, path)


def learning_plot(points: Sequence[LearningPoint], title: str, path: Path) -> Path:
    """Regret per strategy against missions learned from: the exact expected cost under the truth of the
    order planned on the learned belief, over that of the optimal order planned on the truth (1 = as good
    as knowing the truth); the experience weight of the room-type model on the right axis."""
    trials = np.array([p.trial for p in points])
    figure, ax = plt.subplots(figsize=(7.0, 4.0))
    moving = any(p.target is not None for p in points)
    for index, name in enumerate(points[0].regret if points else ()):
        if moving:  # each moment's truth: the regret pooled over the last REGRET_WINDOW missions
            windows = [points[max(0, k - REGRET_WINDOW + 1):k + 1] for k in range(len(points))]
            ax.plot(trials, [pooled_regret(window, name) for window in windows], color=f"C{index}", label=name)
        else:
            ax.plot(trials, [p.regret[name] for p in points], color=f"C{index}", label=name)
    ax.axhline(1.0, color="grey", linestyle=":", linewidth=0.8)
    ax.set_xlabel("missions learned from")
    ax.set_ylabel("regret: E[cost | truth] / optimal on the truth (log scale)")
    ax.set_yscale("log")
    ticks = [t for t in (1.0, 1.1, 1.2, 1.5, 2.0, 3.0, 5.0, 10.0)
             if t <= max((max(p.regret.values()) for p in points), default=1.0) * 1.1]
    ax.set_yticks(ticks, [f"{t:g}" for t in ticks])
    ax.minorticks_off()
    ax.legend(fontsize=7, loc="upper right")
    weight_axis = ax.twinx()
    weight_axis.plot(trials, [p.experience_weight for p in points], color="black", linewidth=0.8, alpha=0.4)
    weight_axis.set_ylim(0, 1)
    weight_axis.set_ylabel("experience weight (room types)", fontsize=8)
    cost = points[0].truth_optimal_cost if points else math.nan
    bound = (f"objects moving; regret over the last {REGRET_WINDOW} missions against each mission's truth" if moving
             else f"optimal order on the truth: expected cost {cost:.1f}")
    ax.set_title(f"{title}\n{bound}", fontsize=9)
    return _save(figure, path)


OUTCOME_COLOURS = {outcomes.DELIVERED: "tab:green", outcomes.NOT_DETECTED: "tab:orange",
                   outcomes.UNREACHABLE: "tab:purple", outcomes.BLOCKED: "tab:red", outcomes.NO_PATH: "tab:brown",
                   outcomes.ELEVATOR: "tab:blue", outcomes.BAD_TASK: "tab:olive", outcomes.BUDGET: "tab:grey",
                   outcomes.CRASH: "black"}


def sweep_floors(semantic_map: SemanticMap, samples: Sequence[tuple[dict, str]], out_dir: Path,
                 title: str) -> list[Path]:
    """DIR/floor-<n>.png for every floor: rooms, furniture, elevators and the sampled object poses
    (`samples`: each sample's object record, with its floor and position, and its outcome class)."""
    written = []
    for level in sorted(semantic_map.levels, key=lambda l: l.floor_number):
        rooms = semantic_map.rooms_on(level.name)
        boxes = [(r.pose, r.size) for r in rooms] or [(level.pose, level.size)]
        low = np.min([(p.x - s.depth / 2, p.y - s.width / 2) for p, s in boxes], axis=0) - 0.5
        high = np.max([(p.x + s.depth / 2, p.y + s.width / 2) for p, s in boxes], axis=0) + 0.5
        scale = 12.0 / max(high[0] - low[0], high[1] - low[1])
        figure, ax = plt.subplots(figsize=((high[0] - low[0]) * scale + 2.5, (high[1] - low[1]) * scale + 1.0))
        for room in rooms:
            ax.add_patch(_box(room.pose, room.size, facecolor="whitesmoke", edgecolor="dimgrey", linewidth=0.8))
            ax.text(room.pose.x, room.pose.y, room.name, ha="center", va="center", fontsize=5, color="dimgrey")
        for piece in semantic_map.furniture:
            if piece.level == level.name:
                ax.add_patch(_box(piece.pose, piece.size, facecolor="tan", edgecolor="saddlebrown", linewidth=0.5))
        for door in semantic_map.elevators_on(level.name):
            ax.add_patch(_box(door.pose, door.size, facecolor="gold", edgecolor="black", linewidth=0.5))
        counts: dict[str, int] = {}
        for record, outcome in samples:
            if record["floor"] == level.floor_number:
                counts[outcome] = counts.get(outcome, 0) + 1
                ax.plot(*record["position"][:2], "o", markersize=4, markeredgewidth=0.4, markeredgecolor="white",
                        color=OUTCOME_COLOURS.get(outcome, "black"))
        handles = [Line2D([], [], marker="o", linestyle="", color=colour, label=f"{outcome} ({counts.get(outcome, 0)})")
                   for outcome, colour in OUTCOME_COLOURS.items()]
        ax.legend(handles=handles, fontsize=6, loc="upper left", bbox_to_anchor=(1.01, 1.0), title="outcome",
                  title_fontsize=7)
        ax.set_aspect("equal")
        ax.set_xlim(low[0], high[0])
        ax.set_ylim(low[1], high[1])
        ax.tick_params(labelsize=6)
        ax.set_title(f"{title} - floor {level.floor_number} ({level.name})", fontsize=8)
        written.append(_save(figure, Path(out_dir) / f"floor-{level.floor_number}.png"))
    return written


def _box(pose: Pose, size: Size, **style) -> Rectangle:
    return Rectangle((pose.x - size.depth / 2, pose.y - size.width / 2), size.depth, size.width,
                     angle=math.degrees(pose.yaw), rotation_point="center", **style)


def _save(figure: plt.Figure, path: Path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    figure.savefig(path, dpi=110, bbox_inches="tight")
    plt.close(figure)
    log.info("wrote %s", path)
    return path
