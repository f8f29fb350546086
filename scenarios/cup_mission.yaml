# Fetch Michael's cup and bring it back (Kunze et al. 2012, section V-B).
# The map knows several cups without their logos (and one with a "chevron" logo, which contradicts
# Owns(Michael, Cup) -> HasLogo(Cup, orbit) and is skipped). Ordered by utility from the start, the first
# known cup the robot looks at, in the floor-2 kitchen, is Anna's ("stripes"); it records that and goes
# on to the mug on Michael's desk, which carries his logo, grasps it and puts it on the kitchen counter.
name: cup_mission
task:
  object: Cup
  owner: Michael
start:
  place: f2-kitchen-counter-north
world_objects:
  - {name: cup-stripes, class: Cup, logo: stripes, on: f2-kitchen-table, at: [0.2, 0.1]}
  - {name: cup-orbit, class: Cup, logo: orbit, on: f2-office-michael-desk, at: [0.3, 0.1]}
  - {name: cup-chevron, class: Cup, logo: chevron, on: f2-lab-table, at: [-0.3, 0.15]}
strategy: try-in-order
