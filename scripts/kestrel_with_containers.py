"""Kestrel Hall with containers, for the container sweeps and eval (docs/containers.md, docs/evaluation.md): its four
refrigerators get a door and three shelves, its two locker cupboards four doors and four shelves. The shipped
building keeps its closed boxes: a building with doors is built on a welded body, which makes every shipped mission
a third slower (docs/containers.md, "Why the shipped Kestrel Hall still has closed boxes").
Usage: scripts/kestrel_with_containers.py OUT.yaml"""
import sys
from pathlib import Path

DEFAULT_BUILDING = Path(__file__).resolve().parents[1] / "knowledge" / "data" / "default_building.yaml"
text = DEFAULT_BUILDING.read_text(encoding="utf-8")
fridge_doors = ", doors: [{hinge: right}], shelves: [0.5, 1.0, 1.4]}"
left_fridge_doors = fridge_doors.replace("right", "left")  # free edge away from the wall next to it
lockers = ("types: [Cupboard], at: [1.5, 2.65], size: [2.0, 0.5, 1.9]}",
           "types: [Cupboard], at: [1.5, 2.65], size: [0.5, 2.0, 1.9], yaw: -90, doors: [{hinge: left, width: 0.5}, "
           "{hinge: right, left: 0.5, width: 0.5}, {hinge: left, left: 1.0, width: 0.5}, {hinge: right, left: 1.5}], "
           "shelves: [0.4, 0.8, 1.2, 1.6]}")
edits = [
    ("{name: f1-restaurant-fridge, types: [Refrigerator], at: [-6.9, -2.4], size: [0.7, 0.7, 1.8]}",
     "{name: f1-restaurant-fridge, types: [Refrigerator], at: [-6.9, -2.4], size: [0.7, 0.7, 1.8]" + left_fridge_doors),
    ("{name: f2-kitchen-fridge, types: [Refrigerator], at: [3.3, -2.5], size: [0.7, 0.7, 1.8]}",
     "{name: f2-kitchen-fridge, types: [Refrigerator], at: [3.3, -2.5], size: [0.7, 0.7, 1.8], yaw: 90" + left_fridge_doors),
    ("{name: f3-lab-kitchen-fridge, types: [Refrigerator], at: [3.3, -2.5], size: [0.7, 0.7, 1.8]}",
     "{name: f3-lab-kitchen-fridge, types: [Refrigerator], at: [3.3, -2.5], size: [0.7, 0.7, 1.8], yaw: 90" + left_fridge_doors),
    ("{name: f3-kitchen-fridge, types: [Refrigerator], at: [2.9, 1.5], size: [0.7, 0.7, 1.8]}",
     "{name: f3-kitchen-fridge, types: [Refrigerator], at: [2.9, 1.5], size: [0.7, 0.7, 1.8], yaw: -90" + fridge_doors),
    ("{name: f1-lockers, " + lockers[0], "{name: f1-lockers, " + lockers[1]),
    ("{name: f3-lockers, " + lockers[0], "{name: f3-lockers, " + lockers[1]),
    ("name: Kestrel Hall", "name: Kestrel Hall with containers"),
]
for old, new in edits:
    if text.count(old) != 1:
        sys.exit(f"{DEFAULT_BUILDING}: expected one line with '{old}' (the building changed; update this script)")
    text = text.replace(old, new)
Path(sys.argv[1]).write_text(text, encoding="utf-8")
