# Issue 29's case: the cup with the wanted logo (stripes) stands at the far edge of Anna's desk, its rim 8 cm
# from the edge along the wall, 1.05 m from the place in front of the desk. Whether its logo is legible is judged
# from the narrow camera's intrinsics and the logo's printed size (executive/drake/legibility.py), not from a fixed
# reading distance: legible from the place, it is read there, grasped from a stance at the desk's front edge and
# put on the kitchen counter.
name: far_edge_cup_mission
task:
  object: Cup
  logo: stripes
start:
  place: f2-kitchen-counter-north
world_objects:
  - {name: cup-stripes, class: Cup, logo: stripes, on: f2-office-anna-desk, at: [0.0, 0.225]}
strategy: try-in-order
