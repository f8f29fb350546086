# The cup mission in the IAI kitchen (KnowRob's iai_room_v1 of 2020, in the SOMA ontology, read from
# ../shared/data/knowrob/maps/): poses and boxes as SOMA localizations and shapes, walls, a sink block and an island
# with drawers, a dishwasher, a fridge and an oven block. The island and the pancake table cut the room in two; the
# robot starts between the island and the sink block, finds the cup on the sink block's counter top and puts it down
# on the island's.
name: iai_kitchen_cup_mission
map: ../../shared/data/knowrob/maps/iai_room_v1.2020.owl
task:
  object: Cup
start: {floor: 0, x: 0.25, y: 0.66, yaw: 0}
deliver:
  on: kitchen_island_counter_top
world_objects:
  - {name: cup, class: Cup, on: kitchen_sink_block_counter_top, at: [-0.1, 0.6]}
