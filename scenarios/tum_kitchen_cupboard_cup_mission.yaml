# The cup mission in the TUM kitchen with the cup inside a closed cupboard (KnowRob's ias_semantic_map of 2014, read
# from ../shared/data/knowrob/maps/): the cup stands on the floor of cupboard7 behind its door door10, between a mug
# and a bowl, and no cup is known. The robot searches the tops and the containers' insides by commonsense (the
# furniture level: cups are stored in cupboards) and expected utility, each inside's cost counting the opening and
# closing; it opens a door as far as its camera needs to see the inside, looks in, takes the cup out among the others,
# closes the door again and puts the cup down on cupboard9, across the kitchen.
name: tum_kitchen_cupboard_cup_mission
map: ../../shared/data/knowrob/maps/ias_semantic_map.2014-06.iasIRI.owl
task:
  object: Cup
start: {floor: 0, x: 3.0, y: 2.5, yaw: 180}
deliver:
  on: cupboard9
search_insides: true
world_objects:
  - {name: cup, class: Cup, in: door10-inside}
  - {name: mug, class: DrinkingMug, in: door10-inside, at: [0.0, 0.15]}
  - {name: bowl, class: Bowl-Eating, in: door10-inside, at: [0.0, -0.17]}
