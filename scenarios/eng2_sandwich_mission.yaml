# Deliver a sandwich on the paper's own map (Kunze et al. 2012, section V-C, Table I): KnowRob's eng2.owl.in
# and the OMICS location tuples of 2011, read from ../shared/data/knowrob/. The robot starts in room 73b2 on
# the 7th floor (a LaboratoryRoom and a Kitchen), at the map's place in front of the x-leg desk. No sandwich
# is known, so it ranks places by EU = P(room type | Sandwich) x U(path cost): the 15 places of 73b2 come
# first (Table I's first row; 3 of the map's own have no path: one lies in the x-leg desk, two in the gap
# between the sink unit and the shelves, narrower than the base; 2 overlap a chair or a shelf and are looked
# from as near as the base fits); next come the places of the subway shop on the 2nd floor, two elevator
# floors away (the second row), generated in front of its tables (the map has none there). The sandwich
# lies on the table nearest the elevator; the robot brings it back up and puts it on the desk it started at.
name: eng2_sandwich_mission
map: ../../shared/data/knowrob/eng2.owl.in
commonsense: ../../shared/data/knowrob/omics_locations_2011.rdf
task:
  object: Sandwich
start:
  place: eng2-7f-room73B2-table-front
world_objects:
  - {name: sandwich, class: Sandwich, on: subway-table-54, at: [0.25, -0.25]}
