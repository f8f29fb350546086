# The sandwich in the 7th-floor kitchen's refrigerator on the paper's own map (KnowRob's eng2.owl.in with the OMICS
# location tuples of 2011, read from ../shared/data/knowrob/). The map gives room 73b2's hitachi-fiesta refrigerator as
# a bare box; the import gives it one door (knowledge.articulation.bare_container_doors: over its west face, the one
# with free floor that the map's own places stand before, hinged on the edge the robot opens it best from), and its
# inside is a place to search with `search_insides`. The robot starts at the x-leg desk as in eng2_sandwich_mission;
# no sandwich is known, so places and insides are ranked together by expected utility, an inside's cost counting its
# opening and closing (the measured container-door time). The sandwich lies on the refrigerator's bottom (8 cm above
# the floor: the map places no shelf in it), 0.12 m in from the door on the side its free edge uncovers first.
# What happens (docs/containers.md): the location model ranks the fridge after the subway shop's tables, so the robot
# searches 73b2's places, rides down, searches the shop, rides back up, opens the fridge and sees the sandwich, but
# the arm's IK finds no grasp of it on the fridge's bottom from any free stance (unreachable); it closes the door
# and the mission ends "not found". It is shipped as the must-show's mission, not yet delivering.
name: eng2_fridge_sandwich_mission
map: ../../shared/data/knowrob/eng2.owl.in
commonsense: ../../shared/data/knowrob/omics_locations_2011.rdf
task:
  object: Sandwich
start:
  place: eng2-7f-room73B2-table-front
search_insides: true
world_objects:
  - {name: sandwich, class: Sandwich, in: room73b2-hitachi-fiesta-refrigerator-door-inside, at: [0.18, -0.12]}
