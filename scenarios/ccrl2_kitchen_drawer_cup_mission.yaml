# The cup mission in the CCRL kitchen with the cup in a closed drawer (KnowRob's ccrl2_semantic_map of 2014, read from
# ../shared/data/knowrob/maps/): the map gives the drawers as their fronts; each is built with a tray behind it, and
# the cup stands in the tray of Door118 (the middle drawer of Drawer115). No cup is known: the robot searches the
# counter tops and the drawers' insides by commonsense and expected utility (each inside's cost counting the pulling
# out and pushing back), pulls a drawer out as far as its camera needs to see into the tray, takes the cup out,
# pushes the drawer back and puts the cup down on CounterTop208.
name: ccrl2_kitchen_drawer_cup_mission
map: ../../shared/data/knowrob/maps/ccrl2_semantic_map.2014-06.iasIRI.owl
task:
  object: Cup
start: {floor: 0, x: -0.4, y: 1.1, yaw: 0}
deliver:
  on: CounterTop208
search_insides: true
world_objects:
  - {name: cup, class: Cup, in: Door118-inside}
