# Anna's cup, ten days after moved_cup_before.yaml saw it on the floor-2 kitchen table (run that one into the
# same directory first): meanwhile Anna has taken it to her office. The robot starts upstairs, in the floor-3
# lab-kitchen, and searches by the unified belief (strategy belief, the optimal order): ten days on, the cup is
# as likely gone as still there (the two cups the earlier mission saw where the map had them taught it that cups
# here stay for days), so the kitchen table is no longer worth the trip first: once down, the robot searches the
# offices by the elevator on its way, and finds the cup, known by its logo, on Anna's desk before it gets there.
# Michael's mug is on the kitchen counter, where the earlier mission put it down.
name: moved_cup_later_10d
time: 2026-01-15T09:00:00Z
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
