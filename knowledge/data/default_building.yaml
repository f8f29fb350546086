# Kestrel Hall: the project's default building (three floors joined by one elevator).
#
# Conventions (KnowRob's): metres and the building frame, x east, y north, z up. A box's `size` is
# [depth along x, width along y(, height)]; rooms and elevators are axis-aligned. A level's elevation
# is the z of its floor (Level.pose.z); an entity's pose is its box centre (so a room's z is its
# floor + height / 2), except places, which stand on the floor.
#
# Keys (`?` = optional):
#   name                building name
#   storey_height?      storey height in m (default 3.0); also each room's default height
#   observed_at?        default timestamp (s since the epoch) of the objects' perception events
#   levels:             list of
#     name              individual name of the LevelOfAConstruction
#     floor_number      integer floor number (KnowRob floorNumber)
#     elevation?        z of the floor (default (floor_number - 1) * storey_height)
#     footprint?        {at: [x, y], size: [depth, width]} (default: the box round the rooms)
#     rooms:            list of
#       name            individual name
#       types           OWL class name(s) below RoomInAConstruction, e.g. [LaboratoryRoom, Kitchen]
#       number?         roomNumber
#       at, size        centre [x, y] and [depth, width]; rooms of a level must not overlap. Every edge
#                        of a room is a wall, except where two Hallway rooms share it: hallways that
#                        meet are one corridor (an L- or T-shaped corridor is written as boxes that meet)
#       height?         default storey_height
#       door            {side: north|south|east|west, offset?: along the wall from its middle (0),
#                        width?: clear opening in m (1.5)}; must open onto another room (the corridor).
#                        Optional for a Hallway only. A door narrower than the robot can pass (its
#                        base's width, a margin either side and a grid cell: 0.828 m for the PR2) loads
#                        with a warning naming it; the rooms behind it are out of the robot's reach.
#       furniture?:     list of {name, types, at: [dx, dy] from the room centre, size: [d, w, h],
#                        yaw?: degrees (0)}; stands on the floor, inside the room, out of doorways
#                       A container (a class below Box-Container or Drawer) may also have, on its front (the
#                        face its yaw points to, across its depth; left and right as seen from in front):
#         doors?:       list of {hinge: left|right|bottom, left?: m from the front's left edge (0),
#                        width?: m (to the right edge), bottom?: m above the piece's bottom (0), height?: m
#                        (to the top), opens?: degrees it may open to (a right angle), name?: default
#                        "<piece>-door-<n>"}: a board-thick door on a hinge along that edge
#         drawers?:     list of {depth?: m (the piece's depth less a board), left?, width?, bottom?, height?
#                        as for doors, slides?: m it may slide out (its depth), name?: "<piece>-drawer-<n>"}
#         shelves?:     heights in m above the piece's bottom of the shelf boards' top faces, rising
#                        Parts must fit the front without overlapping; each door's and drawer's inside is a
#                        location searched after opening it (knowledge/insides.py)
#       places?:        list of either
#                         {in_front_of: furniture in this room, side: north|south|east|west,
#                          offset?: along that side (0), name?: default "<furniture>-<side>"}
#                          -> a lookForAt pose 0.45 m off that side, facing the furniture
#                          (the PR2 base's front edge ~0.1 m from it), with 1.2 m free floor
#                         {name, at: [dx, dy] from the room centre, yaw?: degrees (0)}
#                        (the 1.2 m free floor is clear of furniture the base can run into: one that
#                        starts below its top, 0.36 m; a wall shelf above may overhang it). A room
#                        without places gets one in front of each table, desk, counter, shelf and
#                        cupboard, as for imported maps (knowledge/places.py)
#   elevators?:         list of {shaft: name, at: [x, y], size?: [d, w] (2 x 2), height?: car (2.4),
#                        door: side its doors open to, floors?: floor numbers (all)}; one Elevator
#                        individual per floor, named "<shaft>-<level>"; the car is entered through the
#                        `door` side, which must open onto a room; its call panel is 1.1 m up on the wall
#                        beside the doors (left of them looking out, unless only the right leaves the
#                        robot room to stand and press it)
#   objects?:           list of {name, types, size: [d, w, h], on_top_of: furniture, at?: [dx, dy] from the
#                        furniture centre, logo?: hasLogo, owner?: person, seen_at?: timestamp}
#                        -> rests on the furniture's top; one perception event at seen_at
#   people?:            list of {name, logo?: the logo on their things, workplace?: room}
#
# Layout of every floor: a 30 x 3 m corridor along x at y = 8; four rooms south of it (7.5 x 6 m),
# four north of it (7 x 6 m) with the elevator shaft A (2 x 2 m) between the second and third.
# The robot starts on floor 3 in the lab-kitchen f3-lab-kitchen; the restaurant is on floor 1.

name: Kestrel Hall
storey_height: 3.0
observed_at: 1767225600  # 2026-01-01T00:00:00Z

levels:
  - name: f1
    floor_number: 1
    elevation: 0.0
    rooms:
      - name: f1-corridor
        types: [Hallway]
        number: "1C"
        at: [15.0, 8.0]
        size: [30.0, 3.0]
        furniture:
          - {name: f1-corridor-shelf, types: [ShelfInABuilding], at: [-13.5, 1.25], size: [1.2, 0.4, 1.2]}
        places:
          - {in_front_of: f1-corridor-shelf, side: south}
      - name: f1-restaurant
        types: [FastFoodRestaurantSpace]
        number: "101"
        at: [7.5, 3.5]
        size: [15.0, 6.0]
        door: {side: north}
        furniture:
          - {name: f1-restaurant-counter, types: [CounterTop], at: [-4.0, -2.4], size: [3.0, 0.7, 0.9]}
          - {name: f1-restaurant-table-1, types: [EatingTable], at: [2.5, -1.0], size: [0.9, 0.9, 0.74]}
          - {name: f1-restaurant-table-2, types: [EatingTable], at: [5.0, -1.0], size: [0.9, 0.9, 0.74]}
          - {name: f1-restaurant-fridge, types: [Refrigerator], at: [-6.9, -2.4], size: [0.7, 0.7, 1.8], doors: [{hinge: left}], shelves: [0.5, 1.0, 1.4]}
        places:
          - {in_front_of: f1-restaurant-counter, side: north}
          - {in_front_of: f1-restaurant-table-1, side: west}
          - {in_front_of: f1-restaurant-table-2, side: north}
      - name: f1-lecture-hall
        types: [LectureHall]
        number: "102"
        at: [22.5, 3.5]
        size: [15.0, 6.0]
        door: {side: north}
        furniture:
          - {name: f1-lecture-hall-lectern, types: [Table-PieceOfFurniture], at: [-5.5, 0.0], size: [1.2, 0.6, 0.74]}
          - {name: f1-lecture-hall-desk-1, types: [Desk], at: [1.5, -1.5], size: [3.0, 0.5, 0.74]}
          - {name: f1-lecture-hall-shelf, types: [ShelfInABuilding], at: [7.05, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f1-lecture-hall-lectern, side: east}
          - {in_front_of: f1-lecture-hall-desk-1, side: south}
          - {in_front_of: f1-lecture-hall-shelf, side: west}
      - name: f1-storage
        types: [StorageRoom]
        number: "103"
        at: [3.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f1-storage-shelf-1, types: [ShelfInABuilding], at: [-1.5, 2.7], size: [2.0, 0.4, 1.8]}
          - {name: f1-storage-shelf-2, types: [ShelfInABuilding], at: [3.2, 0.0], size: [0.4, 2.0, 1.8]}
        places:
          - {in_front_of: f1-storage-shelf-1, side: south}
          - {in_front_of: f1-storage-shelf-2, side: west}
      - name: f1-locker-room
        types: [LockerRoom]
        number: "104"
        at: [10.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f1-lockers, types: [Cupboard], at: [1.5, 2.65], size: [0.5, 2.0, 1.9], yaw: -90, doors: [{hinge: left, width: 0.5}, {hinge: right, left: 0.5, width: 0.5}, {hinge: left, left: 1.0, width: 0.5}, {hinge: right, left: 1.5}], shelves: [0.4, 0.8, 1.2, 1.6]}
          - {name: f1-locker-room-shelf, types: [ShelfInABuilding], at: [-2.0, 2.7], size: [1.2, 0.4, 1.2]}
          - {name: f1-locker-room-bench, types: [Table-PieceOfFurniture], at: [-1.5, 0.0], size: [1.6, 0.4, 0.45]}
        places:
          - {in_front_of: f1-locker-room-shelf, side: south}
          - {in_front_of: f1-locker-room-bench, side: south}
      - name: f1-utility
        types: [UtilityRoom]
        number: "105"
        at: [19.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f1-utility-shelf, types: [ShelfInABuilding], at: [0.0, 2.7], size: [2.0, 0.4, 1.8]}
          - {name: f1-utility-trash, types: [TrashContainer], at: [3.1, 2.6], size: [0.5, 0.5, 0.8]}
        places:
          - {in_front_of: f1-utility-shelf, side: south}
      - name: f1-classroom
        types: [Classroom]
        number: "106"
        at: [26.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f1-classroom-table, types: [Table-PieceOfFurniture], at: [0.0, 1.8], size: [1.4, 0.7, 0.74]}
          - {name: f1-classroom-shelf, types: [ShelfInABuilding], at: [3.2, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f1-classroom-table, side: south}
          - {in_front_of: f1-classroom-shelf, side: west}

  - name: f2
    floor_number: 2
    elevation: 3.0
    rooms:
      - name: f2-corridor
        types: [Hallway]
        number: "2C"
        at: [15.0, 8.0]
        size: [30.0, 3.0]
        furniture:
          - {name: f2-corridor-shelf, types: [ShelfInABuilding], at: [-13.5, 1.25], size: [1.2, 0.4, 1.2]}
        places:
          - {in_front_of: f2-corridor-shelf, side: south}
      - name: f2-kitchen
        types: [Kitchen]
        number: "201"
        at: [3.75, 3.5]
        size: [7.5, 6.0]
        door: {side: north}
        furniture:
          - {name: f2-kitchen-counter, types: [CounterTop], at: [-1.5, -2.6], size: [2.4, 0.6, 0.9]}
          - {name: f2-kitchen-table, types: [KitchenTable], at: [1.5, 0.0], size: [1.2, 0.8, 0.74]}
          - {name: f2-kitchen-cupboard, types: [Cupboard], at: [0.5, -2.7], size: [0.55, 0.8, 0.9], yaw: 90, doors: [{hinge: left, width: 0.4}, {hinge: right, left: 0.4}], shelves: [0.45]}
          - {name: f2-kitchen-fridge, types: [Refrigerator], at: [3.3, -2.5], size: [0.7, 0.7, 1.8], yaw: 90, doors: [{hinge: left}], shelves: [0.5, 1.0, 1.4]}
        places:
          - {in_front_of: f2-kitchen-counter, side: north}
          - {in_front_of: f2-kitchen-cupboard, side: north}
          - {in_front_of: f2-kitchen-table, side: west}
          - {in_front_of: f2-kitchen-table, side: north}
      - name: f2-office-michael
        types: [OfficeRoom]
        number: "202"
        at: [11.25, 3.5]
        size: [7.5, 6.0]
        door: {side: north}
        furniture:
          - {name: f2-office-michael-desk, types: [Desk], at: [-1.5, -2.2], size: [1.4, 0.7, 0.74]}
          - {name: f2-office-michael-shelf, types: [ShelfInABuilding], at: [3.45, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f2-office-michael-desk, side: north}
          - {in_front_of: f2-office-michael-shelf, side: west}
      - name: f2-lab
        types: [LaboratoryRoom]
        number: "203"
        at: [18.75, 3.5]
        size: [7.5, 6.0]
        door: {side: north}
        furniture:
          - {name: f2-lab-table, types: [Table-PieceOfFurniture], at: [0.0, -1.5], size: [1.8, 0.8, 0.74]}
          - {name: f2-lab-shelf, types: [ShelfInABuilding], at: [3.45, 0.5], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f2-lab-table, side: north}
          - {in_front_of: f2-lab-shelf, side: west}
      - name: f2-conference
        types: [ConferenceRoom]
        number: "204"
        at: [26.25, 3.5]
        size: [7.5, 6.0]
        door: {side: north}
        furniture:
          - {name: f2-conference-table, types: [Table-PieceOfFurniture], at: [0.0, -0.8], size: [2.4, 1.2, 0.74]}
          - {name: f2-conference-shelf, types: [ShelfInABuilding], at: [-3.45, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f2-conference-table, side: north}
          - {in_front_of: f2-conference-shelf, side: east}
      - name: f2-office-anna
        types: [OfficeRoom]
        number: "205"
        at: [3.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f2-office-anna-desk, types: [Desk], at: [-1.5, 2.2], size: [1.4, 0.7, 0.74]}
          - {name: f2-office-anna-shelf, types: [ShelfInABuilding], at: [3.2, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f2-office-anna-desk, side: south}
          - {in_front_of: f2-office-anna-shelf, side: west}
      - name: f2-prof-office
        types: [ProfessorsOffice]
        number: "206"
        at: [10.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f2-prof-office-desk, types: [Desk], at: [-1.5, 2.2], size: [1.6, 0.8, 0.74]}
          - {name: f2-prof-office-shelf, types: [ShelfInABuilding], at: [3.2, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f2-prof-office-desk, side: south}
          - {in_front_of: f2-prof-office-shelf, side: west}
      - name: f2-office-3
        types: [OfficeRoom]
        number: "207"
        at: [19.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f2-office-3-desk, types: [Desk], at: [-1.5, 2.2], size: [1.4, 0.7, 0.74]}
          - {name: f2-office-3-shelf, types: [ShelfInABuilding], at: [3.2, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f2-office-3-desk, side: south}
          - {in_front_of: f2-office-3-shelf, side: west}
      - name: f2-meeting
        types: [MeetingSpace]
        number: "208"
        at: [26.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f2-meeting-table, types: [Table-PieceOfFurniture], at: [0.0, 0.8], size: [1.6, 1.0, 0.74]}
        places:
          - {in_front_of: f2-meeting-table, side: south}

  - name: f3
    floor_number: 3
    elevation: 6.0
    rooms:
      - name: f3-corridor
        types: [Hallway]
        number: "3C"
        at: [15.0, 8.0]
        size: [30.0, 3.0]
        furniture:
          - {name: f3-corridor-shelf, types: [ShelfInABuilding], at: [-13.5, 1.25], size: [1.2, 0.4, 1.2]}
        places:
          - {in_front_of: f3-corridor-shelf, side: south}
      - name: f3-lab-kitchen
        types: [LaboratoryRoom, Kitchen]
        number: "301"
        at: [3.75, 3.5]
        size: [7.5, 6.0]
        door: {side: north}
        furniture:
          - {name: f3-lab-kitchen-counter, types: [CounterTop], at: [-1.5, -2.6], size: [2.4, 0.6, 0.9]}
          - {name: f3-lab-kitchen-table, types: [Table-PieceOfFurniture], at: [1.5, 0.0], size: [1.6, 0.8, 0.74]}
          - {name: f3-lab-kitchen-fridge, types: [Refrigerator], at: [3.3, -2.5], size: [0.7, 0.7, 1.8], yaw: 90, doors: [{hinge: left}], shelves: [0.5, 1.0, 1.4]}
          - {name: f3-lab-kitchen-shelf, types: [ShelfInABuilding], at: [-3.45, 1.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f3-lab-kitchen-counter, side: north}
          - {in_front_of: f3-lab-kitchen-table, side: north}
          - {in_front_of: f3-lab-kitchen-shelf, side: east}
      - name: f3-office-1
        types: [OfficeRoom]
        number: "302"
        at: [11.25, 3.5]
        size: [7.5, 6.0]
        door: {side: north}
        furniture:
          - {name: f3-office-1-desk, types: [Desk], at: [-1.5, -2.2], size: [1.4, 0.7, 0.74]}
          - {name: f3-office-1-shelf, types: [ShelfInABuilding], at: [3.45, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f3-office-1-desk, side: north}
          - {in_front_of: f3-office-1-shelf, side: west}
      - name: f3-prof-office
        types: [ProfessorsOffice]
        number: "303"
        at: [18.75, 3.5]
        size: [7.5, 6.0]
        door: {side: north}
        furniture:
          - {name: f3-prof-office-desk, types: [Desk], at: [-1.5, -2.2], size: [1.6, 0.8, 0.74]}
          - {name: f3-prof-office-shelf, types: [ShelfInABuilding], at: [3.45, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f3-prof-office-desk, side: north}
          - {in_front_of: f3-prof-office-shelf, side: west}
      - name: f3-classroom
        types: [Classroom]
        number: "304"
        at: [26.25, 3.5]
        size: [7.5, 6.0]
        door: {side: north}
        furniture:
          - {name: f3-classroom-table, types: [Table-PieceOfFurniture], at: [0.0, -2.0], size: [1.4, 0.7, 0.74]}
          - {name: f3-classroom-shelf, types: [ShelfInABuilding], at: [3.45, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f3-classroom-table, side: north}
          - {in_front_of: f3-classroom-shelf, side: west}
      - name: f3-locker-room
        types: [LockerRoom]
        number: "305"
        at: [3.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f3-lockers, types: [Cupboard], at: [1.5, 2.65], size: [0.5, 2.0, 1.9], yaw: -90, doors: [{hinge: left, width: 0.5}, {hinge: right, left: 0.5, width: 0.5}, {hinge: left, left: 1.0, width: 0.5}, {hinge: right, left: 1.5}], shelves: [0.4, 0.8, 1.2, 1.6]}
          - {name: f3-locker-room-shelf, types: [ShelfInABuilding], at: [-2.0, 2.7], size: [1.2, 0.4, 1.2]}
          - {name: f3-locker-room-bench, types: [Table-PieceOfFurniture], at: [-1.5, 0.0], size: [1.6, 0.4, 0.45]}
        places:
          - {in_front_of: f3-locker-room-shelf, side: south}
          - {in_front_of: f3-locker-room-bench, side: south}
      - name: f3-office-2
        types: [OfficeRoom]
        number: "306"
        at: [10.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f3-office-2-desk, types: [Desk], at: [-1.5, 2.2], size: [1.4, 0.7, 0.74]}
          - {name: f3-office-2-shelf, types: [ShelfInABuilding], at: [3.2, 0.0], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: f3-office-2-desk, side: south}
          - {in_front_of: f3-office-2-shelf, side: west}
      - name: f3-conference
        types: [ConferenceRoom]
        number: "307"
        at: [19.5, 12.5]
        size: [7.0, 6.0]
        door: {side: south}
        furniture:
          - {name: f3-conference-table, types: [Table-PieceOfFurniture], at: [0.0, 0.8], size: [1.6, 1.0, 0.74]}
        places:
          - {in_front_of: f3-conference-table, side: south}
      - name: f3-kitchen
        types: [Kitchen]
        number: "308"
        at: [26.5, 11.5]
        size: [7.0, 4.0]
        door: {side: south}
        furniture:
          - {name: f3-kitchen-counter, types: [CounterTop], at: [-1.5, 1.6], size: [2.4, 0.6, 0.9]}
          - {name: f3-kitchen-table, types: [KitchenTable], at: [1.5, -0.5], size: [1.0, 0.7, 0.74]}
          - {name: f3-kitchen-cupboard, types: [Cupboard], at: [0.5, 1.7], size: [0.55, 0.8, 0.9], yaw: -90, doors: [{hinge: left, width: 0.4}, {hinge: right, left: 0.4}], shelves: [0.45]}
          - {name: f3-kitchen-fridge, types: [Refrigerator], at: [2.9, 1.5], size: [0.7, 0.7, 1.8], yaw: -90, doors: [{hinge: right}], shelves: [0.5, 1.0, 1.4]}
        places:
          - {in_front_of: f3-kitchen-counter, side: south}
          - {in_front_of: f3-kitchen-cupboard, side: south}
          - {in_front_of: f3-kitchen-table, side: west}

elevators:
  - {shaft: A, at: [15.0, 10.5], size: [2.0, 2.0], door: south}

people:
  - {name: Michael, logo: orbit, workplace: f2-office-michael}
  - {name: Anna, logo: stripes, workplace: f2-office-anna}

# Known cups (no sandwich is known). Only cup-f2-lab has a known logo.
objects:
  - {name: cup-f2-kitchen, types: [Cup], size: [0.09, 0.09, 0.11], on_top_of: f2-kitchen-table, at: [0.2, 0.1]}
  - {name: cup-f2-lab, types: [Cup], size: [0.09, 0.09, 0.11], on_top_of: f2-lab-table, at: [-0.3, 0.15], logo: chevron}
  - {name: mug-f2-office, types: [DrinkingMug], size: [0.09, 0.09, 0.11], on_top_of: f2-office-michael-desk, at: [0.3, 0.1]}
  - {name: cup-f3-office, types: [Cup], size: [0.09, 0.09, 0.11], on_top_of: f3-office-2-desk, at: [-0.2, -0.1]}
