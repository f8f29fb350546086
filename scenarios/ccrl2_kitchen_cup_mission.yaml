# The cup mission in KnowRob's CCRL kitchen (ccrl2_semantic_map of 2014, read from ../shared/data/knowrob/maps/):
# two counter tops on stacks of drawers, an oven, a dishwasher and a refrigerator, with no walls, no level and no
# room: one kitchen outlined by what it holds and the robot's clearance. The cup stands on CounterTop205; the robot,
# starting between the counters, searches the places generated in front of the counter tops and puts the cup down
# on CounterTop208.
name: ccrl2_kitchen_cup_mission
map: ../../shared/data/knowrob/maps/ccrl2_semantic_map.2014-06.iasIRI.owl
task:
  object: Cup
start: {floor: 0, x: -0.4, y: 1.1, yaw: 0}
deliver:
  on: CounterTop208
world_objects:
  - {name: cup, class: Cup, on: CounterTop205, at: [0.3, 0.0]}
