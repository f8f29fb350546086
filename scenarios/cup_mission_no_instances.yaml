# Variant of cup_mission.yaml in which the map knows no cup at all: the known-instances strategy has
# nothing to offer, so the try-in-order selector falls back to commonsense: P(room type | Cup) from the
# OMICS-style table, places ranked by expected utility from the start. Michael's cup stands on the
# floor-2 kitchen table.
name: cup_mission_no_instances
task:
  object: Cup
  owner: Michael
start:
  place: f2-kitchen-counter-north
world_objects:
  - {name: cup-orbit, class: Cup, logo: orbit, on: f2-kitchen-table, at: [0.2, 0.1]}
remove_instances: all
