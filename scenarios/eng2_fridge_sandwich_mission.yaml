# The sandwich in the 7th-floor kitchen's refrigerator on the paper's own map (KnowRob's eng2.owl.in with the OMICS
# location tuples of 2011, read from ../shared/data/knowrob/). The map gives room 73b2's hitachi-fiesta refrigerator as
# a bare box; the import gives it one door (knowledge.articulation.bare_container_doors: over its west face, the one
# with free floor that the map's own places stand before, hinged on the edge the robot opens it best from) and one
# board (compartments as tall as the inside is deep), and its inside is a place to search with `search_insides`. The
# robot starts at the x-leg desk as in eng2_sandwich_mission; no sandwich is known, so places and insides are ranked
# together by expected utility, an inside's cost counting its opening and closing (the measured refrigerator-door
# time). The sandwich lies on the board, 0.12 m in from the door on the side its free edge uncovers first.
# What happens (docs/containers.md): with OMICS's tuples alone the location model ranks the fridge after the subway
# shop's tables, so the robot searches 73b2's places, rides down, searches the shop, rides back up, opens the fridge,
# takes the sandwich out, closes the door and delivers it. Each such run adds its sighting to the run directory's
# experience store; from the third run into the same directory (or with a store holding two such sightings:
# `experience_db`) the fridge ranks before the shop, and the sandwich is found before any ride.
name: eng2_fridge_sandwich_mission
map: ../../shared/data/knowrob/eng2.owl.in
commonsense: ../../shared/data/knowrob/omics_locations_2011.rdf
task:
  object: Sandwich
start:
  place: eng2-7f-room73B2-table-front
search_insides: true
world_objects:
  - {name: sandwich, class: Sandwich, in: room73b2-hitachi-fiesta-refrigerator-door-inside, shelf: 1, at: [0.18, -0.12]}
