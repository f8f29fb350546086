# Variant of cup_mission.yaml with Michael's cup removed from the world: the robot searches every known
# cup that does not contradict HasLogo(Cup, orbit), finds only other people's cups, and the mission
# fails cleanly (exit 1) with a report of every place it tried. The strategy is limited to the known
# instances, as in the paper's experiment, so that "every candidate" is the map's cups.
name: cup_mission_missing
task:
  object: Cup
  owner: Michael
start:
  place: f2-kitchen-counter-north
world_objects:
  - {name: cup-stripes, class: Cup, logo: stripes, on: f2-kitchen-table, at: [0.2, 0.1]}
  - {name: cup-plain, class: Cup, on: f2-office-michael-desk, at: [0.3, 0.1]}
  - {name: cup-chevron, class: Cup, logo: chevron, on: f2-lab-table, at: [-0.3, 0.15]}
strategy: known-instances
