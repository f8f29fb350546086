# Fetch the cup with the orbit logo on the paper's own map (Kunze et al. 2012, section V-B): KnowRob's
# eng2.owl.in and the OMICS tuples of 2011, read from ../shared/data/knowrob/. The map knows two cups in
# room 73b2 on the 7th floor, both on the sink unit (room73b2-cup, and room73b2-mug-cup, a DrinkingMug,
# a kind of Cup), neither with a logo. The simulated world puts a cup where the map says each one is: the
# one at room73b2-cup's pose has another logo, the one at the mug's pose carries the orbit logo. Known
# instances come first, by utility; both are looked at from the place generated in front of the sink unit
# (the only one there the base fits: the gap between the sink unit and the shelves opposite is narrower
# than the base). The first, room73b2-cup, stands 2 m along the unit from there: its logo is not legible,
# no closer look has a path, so it is not the cup wanted ("logo mismatch"). The mug's carries the orbit
# logo, read from under a metre: the robot grasps it and puts it on the x-leg desk it started at.
name: eng2_cup_mission
map: ../../shared/data/knowrob/eng2.owl.in
commonsense: ../../shared/data/knowrob/omics_locations_2011.rdf
task:
  object: Cup
  logo: orbit
start:
  place: eng2-7f-room73B2-table-front
world_objects:
  # the map's poses of the two cups, on the sink unit's top (20.832 m: where the map's objects in it rest)
  - {name: cup-chevron, class: Cup, logo: chevron, position: [0.6, 10.2, 20.832]}
  - {name: cup-orbit, class: Cup, logo: orbit, position: [0.5, 8.6673, 20.832]}
strategy: try-in-order
