# Variant of cup_mission.yaml with the cups at other places (the paper's permutations): the kitchen cup
# has no logo, Anna's cup stands on Michael's desk, and Michael's cup is on the desk in the floor-3
# office. The robot checks the known cups by utility, rides the elevator to floor 3 for the last one,
# and brings it back down to the floor-2 kitchen counter.
name: cup_mission_permuted
task:
  object: Cup
  owner: Michael
start:
  place: f2-kitchen-counter-north
world_objects:
  - {name: cup-plain, class: Cup, on: f2-kitchen-table, at: [0.2, 0.1]}
  - {name: cup-stripes, class: Cup, logo: stripes, on: f2-office-michael-desk, at: [0.3, 0.1]}
  - {name: cup-orbit, class: Cup, logo: orbit, on: f3-office-2-desk, at: [-0.2, -0.1]}
  - {name: cup-chevron, class: Cup, logo: chevron, on: f2-lab-table, at: [-0.3, 0.15]}
