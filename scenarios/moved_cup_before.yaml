# The earlier mission of the moved-cup pair (moved_cup_later_3h.yaml, moved_cup_later_10d.yaml): the cup
# mission's world and search (Michael's cup, try-in-order) at a given time on the mission's clock. On the way
# the robot looks at Anna's cup on the floor-2 kitchen table (the map's cup-f2-kitchen, which it now knows by
# its "stripes" logo and saw there at this time), then fetches Michael's mug from his desk to the kitchen
# counter. Run the later missions into the same directory: they share its experience store.
name: moved_cup_before
time: 2026-01-05T09:00:00Z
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
