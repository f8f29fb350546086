# Deliver a sandwich (Kunze et al. 2012, section V-C, Table I). The robot starts at the table of the
# floor-3 lab-kitchen (LaboratoryRoom and Kitchen). No sandwich is known, so it ranks places by
# EU = P(room type | Sandwich) x U(path cost): its own kitchen comes first (it is right there) but holds
# no sandwich; next come the places of the fast-food restaurant on floor 1 (an elevator ride away), where
# the sandwich lies on the counter. It brings the sandwich back up and puts it on the lab-kitchen table.
# Greedy: after each unsuccessful look the rest is re-ranked from where the robot stands, so once in the
# restaurant it searches the restaurant's places before anything upstairs (the static ranking from the
# start would interleave the lab-kitchen's other places, nearly as good from there, with the restaurant's).
name: sandwich_mission
task:
  object: Sandwich
start:
  place: f3-lab-kitchen-table-north
world_objects:
  - {name: sandwich, class: Sandwich, on: f1-restaurant-counter}
greedy: true
