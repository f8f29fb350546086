# The cup mission in the TUM kitchen (KnowRob's ias_semantic_map of 2014, the PR2's kitchen at TUM, read from
# ../shared/data/knowrob/maps/): a map of cupboards, drawers and appliances with no level and no room, imported as one
# kitchen on a floor at z 0.17 m (its walls' bottom). No cup is known, so the robot searches the places generated in
# front of the cupboards by commonsense (a cup is in a kitchen) and expected utility; the cup stands on cupboard7,
# beside the dishwasher. Grasped there, it is put down on cupboard9, across the kitchen. Every cupboard is built
# hollow with its doors on hinges, every drawer on its slide, all held closed.
name: tum_kitchen_cup_mission
map: ../../shared/data/knowrob/maps/ias_semantic_map.2014-06.iasIRI.owl
task:
  object: Cup
start: {floor: 0, x: 3.0, y: 2.5, yaw: 180}
deliver:
  on: cupboard9
world_objects:
  - {name: cup, class: Cup, on: cupboard7, at: [0.0, 0.05]}
