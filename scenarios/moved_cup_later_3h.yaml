# Anna's cup, three hours after moved_cup_before.yaml saw it on the floor-2 kitchen table (run that one into the
# same directory first): meanwhile Anna has taken it to her office. The robot starts upstairs, in the floor-3
# lab-kitchen, and searches by the unified belief (strategy belief, the optimal order, planned again after each
# miss): three hours on, the cup is very likely still where it was seen (P 0.98: the earlier mission taught it that
# cups here stay for days), so after the two places upstairs, right by it, it rides down to the kitchen table
# first; finds it empty (a miss, recorded), plans again with what that miss says, and finds the cup, known by its
# logo, on Anna's desk. Michael's mug is on the kitchen counter, where the earlier mission put it down.
name: moved_cup_later_3h
time: 2026-01-05T12:00:00Z
task:
  object: Cup
  owner: Anna
start:
  place: f3-lab-kitchen-table-north
world_objects:
  - {name: cup-stripes, class: Cup, logo: stripes, on: f2-office-anna-desk, at: [0.3, 0.0]}
  - {name: cup-orbit, class: Cup, logo: orbit, on: f2-kitchen-counter, at: [0.4, 0.0]}
  - {name: cup-chevron, class: Cup, logo: chevron, on: f2-lab-table, at: [-0.3, 0.15]}
strategy: belief
order: optimal
greedy: true
