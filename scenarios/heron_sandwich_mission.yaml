# Heron Institute (scenarios/buildings/heron_institute.yaml): the robot starts at the bench of a floor-3 lab
# and is asked for a sandwich. None is known; commonsense ranks the two restaurants (floor 4's staff cafe,
# floor 1's cafeteria) and the kitchens. The sandwich is on the floor-1 cafeteria's counter, round the corner
# of the L-shaped corridor; the robot brings it back up to the lab bench.
name: heron_sandwich_mission
map: buildings/heron_institute.yaml
task:
  object: Sandwich
start:
  place: f3-lab-1-bench-north
world_objects:
  - {name: sandwich, class: Sandwich, on: f1-cafeteria-counter, at: [0.5, 0.0]}
greedy: true
