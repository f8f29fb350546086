# Wren Cottage (scenarios/buildings/wren_cottage.yaml): the robot starts in the upstairs hall and is asked for
# a cup. None is known; commonsense ranks the kitchen and the study downstairs first. The cup is on the
# ground-floor hall's console; the robot takes the lift down and back and puts it on the landing shelf.
# On this branch the 1.0 m doors leave no free cell in the planner's inflated grid, so every room behind a
# door is "no path" and only the halls can be searched (see the note in the building's header).
name: wren_cup_mission
map: buildings/wren_cottage.yaml
task:
  object: Cup
start:
  place: landing-shelf-east
world_objects:
  - {name: cup, class: Cup, on: hall-console, at: [0.2, 0.0]}
