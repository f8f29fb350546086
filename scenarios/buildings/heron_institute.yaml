# Heron Institute: four floors, two elevator shafts at opposite ends of an L-shaped corridor (the schema is
# documented in knowledge/data/default_building.yaml).
#
# Every floor: a south corridor along x (x 3-30, y 6-9) and an east corridor along y (x 27-30, y 9-30), two
# Hallway rooms meeting at the corner, joined there by a door as wide as the corridor (3 m); shaft "west" at
# the south corridor's west end, shaft "north" at the east corridor's north end. South of the south corridor
# four 6 x 6 m rooms, north of it two 7 x 6 m rooms and a 10 x 6 m room in the corridor's inner corner (the
# cafeteria on floor 1, labs on floors 2 and 3, a staff cafe on floor 4), east of the east corridor three
# 7 x 7 m rooms. Kitchens on every floor; Cup and Sandwich have likely rooms on each.
#
# The shafts are 2.6 m deep behind their 2 m door walls, so that the side nearest the call panel (where the
# simulation cuts the car's entrance on this branch) is the side the map's `door:` names.

name: Heron Institute
storey_height: 3.2
observed_at: 1767225600
levels:
- name: f1
  floor_number: 1
  rooms:
  - {name: f1-corridor-south, types: [Hallway], number: 1S, at: [16.5, 7.5], size: [27.0, 3.0]}
  - name: f1-corridor-east
    types: [Hallway]
    number: 1E
    at: [28.5, 19.5]
    size: [3.0, 21.0]
    door: {side: south, width: 3.0}
    furniture:
    - {name: f1-corridor-shelf, types: [ShelfInABuilding], at: [1.3, 5.0], size: [0.4, 1.2, 1.0]}
    places:
    - {in_front_of: f1-corridor-shelf, side: west}
  - name: f1-storage-1
    types: &id005 [StorageRoom]
    number: '101'
    at: [6.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f1-storage-1-rack, types: [ShelfInABuilding], at: [-1.5, -2.75], size: [2.0, 0.4, 1.8]}
    - {name: f1-storage-1-shelf, types: [ShelfInABuilding], at: [2.75, 0.0], size: [0.4, 2.0, 1.2]}
    places:
    - {in_front_of: f1-storage-1-rack, side: north}
    - {in_front_of: f1-storage-1-shelf, side: west}
  - name: f1-office-1
    types: &id001 [OfficeRoom]
    number: '102'
    at: [12.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f1-office-1-desk, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f1-office-1-shelf, types: [ShelfInABuilding], at: [2.75, 0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f1-office-1-desk, side: north}
    - {in_front_of: f1-office-1-shelf, side: west}
  - name: f1-utility-1
    types: &id010 [UtilityRoom]
    number: '103'
    at: [18.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f1-utility-1-cabinet, types: [Cupboard], at: [0.0, -2.7], size: [2.0, 0.6, 0.9]}
    - {name: f1-utility-1-trash, types: [TrashContainer], at: [2.6, -2.6], size: [0.5, 0.5, 0.8]}
    places:
    - {in_front_of: f1-utility-1-cabinet, side: north}
  - name: f1-kitchen-1
    types: &id003 [Kitchen]
    number: '104'
    at: [24.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f1-kitchen-1-counter, types: [CounterTop], at: [-1.0, -2.7], size: [3.0, 0.6, 0.9]}
    - {name: f1-kitchen-1-table, types: [KitchenTable], at: [1.2, 0.3], size: [1.2, 0.8, 0.74]}
    - {name: f1-kitchen-1-fridge, types: [Refrigerator], at: [2.6, -2.6], size: [0.7, 0.7, 1.8]}
    - {name: f1-kitchen-1-cupboard, types: [Cupboard], at: [-2.7, 1.0], size: [0.6, 1.2, 0.9]}
    places:
    - {in_front_of: f1-kitchen-1-counter, side: north}
    - {in_front_of: f1-kitchen-1-table, side: west}
    - {in_front_of: f1-kitchen-1-table, side: north}
    - {in_front_of: f1-kitchen-1-cupboard, side: east}
  - name: f1-classroom-1
    types: [Classroom]
    number: '105'
    at: [6.5, 12.0]
    size: [7.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f1-classroom-1-table, types: [Table-PieceOfFurniture], at: [0.0, 1.8], size: [1.4, 0.7, 0.74]}
    - {name: f1-classroom-1-shelf, types: [ShelfInABuilding], at: [2.75, -0.0], size: [0.4, 1.2, 1.8]}
    places:
    - {in_front_of: f1-classroom-1-table, side: south}
    - {in_front_of: f1-classroom-1-shelf, side: west}
  - name: f1-meeting-1
    types: &id004 [MeetingSpace]
    number: '106'
    at: [13.5, 12.0]
    size: [7.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f1-meeting-1-table, types: [Table-PieceOfFurniture], at: [0.0, 0.5], size: [2.4, 1.2, 0.74]}
    places:
    - {in_front_of: f1-meeting-1-table, side: south}
    - {in_front_of: f1-meeting-1-table, side: north}
  - name: f1-cafeteria
    types: [RestaurantSpace]
    number: '107'
    at: [22.0, 12.0]
    size: [10.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f1-cafeteria-counter, types: [CounterTop], at: [-2.0, 2.65], size: [4.0, 0.7, 0.9]}
    - {name: f1-cafeteria-table-1, types: [EatingTable], at: [-3.0, -0.8], size: [0.9, 0.9, 0.74]}
    - {name: f1-cafeteria-table-2, types: [EatingTable], at: [3.0, -0.8], size: [0.9, 0.9, 0.74]}
    - {name: f1-cafeteria-table-3, types: [EatingTable], at: [1.0, 0.6], size: [0.9, 0.9, 0.74]}
    - {name: f1-cafeteria-fridge, types: [Refrigerator], at: [4.6, 2.6], size: [0.7, 0.7, 1.8]}
    places:
    - {in_front_of: f1-cafeteria-counter, side: south}
    - {in_front_of: f1-cafeteria-table-1, side: east}
    - {in_front_of: f1-cafeteria-table-2, side: west}
    - {in_front_of: f1-cafeteria-table-3, side: south}
  - name: f1-office-2
    types: *id001
    number: '108'
    at: [33.5, 12.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f1-office-2-desk, types: [Desk], at: [2.6, -1.5], size: [0.7, 1.4, 0.74]}
    - {name: f1-office-2-shelf, types: [ShelfInABuilding], at: [-0.0, 2.75], size: [1.2, 0.4, 1.2]}
    places:
    - {in_front_of: f1-office-2-desk, side: west}
    - {in_front_of: f1-office-2-shelf, side: south}
  - name: f1-professor-1
    types: &id002 [ProfessorsOffice]
    number: '109'
    at: [33.5, 19.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f1-professor-1-desk, types: [Desk], at: [2.6, -1.5], size: [0.7, 1.4, 0.74]}
    - {name: f1-professor-1-shelf, types: [ShelfInABuilding], at: [-0.0, 2.75], size: [1.2, 0.4, 1.2]}
    places:
    - {in_front_of: f1-professor-1-desk, side: west}
    - {in_front_of: f1-professor-1-shelf, side: south}
  - name: f1-workshop-1
    types: &id007 [Workshop]
    number: '110'
    at: [33.5, 26.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f1-workshop-1-workbench, types: [Table-PieceOfFurniture], at: [2.5, 0.0], size: [0.9, 2.4, 0.9]}
    - {name: f1-workshop-1-tool-cabinet, types: [Cupboard], at: [-0.0, 2.7], size: [1.4, 0.6, 1.1]}
    places:
    - {in_front_of: f1-workshop-1-workbench, side: west}
    - {in_front_of: f1-workshop-1-tool-cabinet, side: south}
- name: f2
  floor_number: 2
  rooms:
  - {name: f2-corridor-south, types: [Hallway], number: 2S, at: [16.5, 7.5], size: [27.0, 3.0]}
  - name: f2-corridor-east
    types: [Hallway]
    number: 2E
    at: [28.5, 19.5]
    size: [3.0, 21.0]
    door: {side: south, width: 3.0}
    furniture:
    - {name: f2-corridor-shelf, types: [ShelfInABuilding], at: [1.3, 5.0], size: [0.4, 1.2, 1.0]}
    places:
    - {in_front_of: f2-corridor-shelf, side: west}
  - name: f2-office-1
    types: *id001
    number: '201'
    at: [6.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f2-office-1-desk, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f2-office-1-shelf, types: [ShelfInABuilding], at: [2.75, 0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f2-office-1-desk, side: north}
    - {in_front_of: f2-office-1-shelf, side: west}
  - name: f2-office2-1
    types: &id009 [OfficeRoom]
    number: '202'
    at: [12.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f2-office2-1-desk-1, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f2-office2-1-desk-2, types: [Desk], at: [1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f2-office2-1-cabinet, types: [Cupboard], at: [-2.7, 0.6], size: [0.6, 1.2, 0.75]}
    places:
    - {in_front_of: f2-office2-1-desk-1, side: north}
    - {in_front_of: f2-office2-1-desk-2, side: north}
    - {in_front_of: f2-office2-1-cabinet, side: east}
  - name: f2-professor-1
    types: *id002
    number: '203'
    at: [18.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f2-professor-1-desk, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f2-professor-1-shelf, types: [ShelfInABuilding], at: [2.75, 0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f2-professor-1-desk, side: north}
    - {in_front_of: f2-professor-1-shelf, side: west}
  - name: f2-office-2
    types: *id001
    number: '204'
    at: [24.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f2-office-2-desk, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f2-office-2-shelf, types: [ShelfInABuilding], at: [2.75, 0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f2-office-2-desk, side: north}
    - {in_front_of: f2-office-2-shelf, side: west}
  - name: f2-kitchen-1
    types: *id003
    number: '205'
    at: [6.5, 12.0]
    size: [7.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f2-kitchen-1-counter, types: [CounterTop], at: [-1.0, 2.7], size: [3.0, 0.6, 0.9]}
    - {name: f2-kitchen-1-table, types: [KitchenTable], at: [1.2, -0.3], size: [1.2, 0.8, 0.74]}
    - {name: f2-kitchen-1-fridge, types: [Refrigerator], at: [2.6, 2.6], size: [0.7, 0.7, 1.8]}
    - {name: f2-kitchen-1-cupboard, types: [Cupboard], at: [-2.7, -1.0], size: [0.6, 1.2, 0.9]}
    places:
    - {in_front_of: f2-kitchen-1-counter, side: south}
    - {in_front_of: f2-kitchen-1-table, side: west}
    - {in_front_of: f2-kitchen-1-table, side: south}
    - {in_front_of: f2-kitchen-1-cupboard, side: east}
  - name: f2-conference-1
    types: &id011 [ConferenceRoom]
    number: '206'
    at: [13.5, 12.0]
    size: [7.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f2-conference-1-table, types: [Table-PieceOfFurniture], at: [0.0, 0.5], size: [2.4, 1.2, 0.74]}
    places:
    - {in_front_of: f2-conference-1-table, side: south}
    - {in_front_of: f2-conference-1-table, side: north}
  - name: f2-lab
    types: &id008 [LaboratoryRoom]
    number: '207'
    at: [22.0, 12.0]
    size: [10.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f2-lab-bench-1, types: [Table-PieceOfFurniture], at: [-2.5, 0.5], size: [2.4, 0.9, 0.9]}
    - {name: f2-lab-bench-2, types: [Table-PieceOfFurniture], at: [2.5, 0.5], size: [2.4, 0.9, 0.9]}
    - {name: f2-lab-shelf, types: [ShelfInABuilding], at: [0.0, 2.75], size: [1.6, 0.4, 1.2]}
    places:
    - {in_front_of: f2-lab-bench-1, side: south}
    - {in_front_of: f2-lab-bench-2, side: south}
    - {in_front_of: f2-lab-shelf, side: south}
  - name: f2-office-3
    types: *id001
    number: '208'
    at: [33.5, 12.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f2-office-3-desk, types: [Desk], at: [2.6, -1.5], size: [0.7, 1.4, 0.74]}
    - {name: f2-office-3-shelf, types: [ShelfInABuilding], at: [-0.0, 2.75], size: [1.2, 0.4, 1.2]}
    places:
    - {in_front_of: f2-office-3-desk, side: west}
    - {in_front_of: f2-office-3-shelf, side: south}
  - name: f2-meeting-1
    types: *id004
    number: '209'
    at: [33.5, 19.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f2-meeting-1-table, types: [Table-PieceOfFurniture], at: [0.5, 0.0], size: [1.2, 2.4, 0.74]}
    places:
    - {in_front_of: f2-meeting-1-table, side: west}
    - {in_front_of: f2-meeting-1-table, side: east}
  - name: f2-storage-1
    types: *id005
    number: '210'
    at: [33.5, 26.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f2-storage-1-rack, types: [ShelfInABuilding], at: [2.75, -1.5], size: [0.4, 2.0, 1.8]}
    - {name: f2-storage-1-shelf, types: [ShelfInABuilding], at: [-0.0, 2.75], size: [2.0, 0.4, 1.2]}
    places:
    - {in_front_of: f2-storage-1-rack, side: west}
    - {in_front_of: f2-storage-1-shelf, side: south}
- name: f3
  floor_number: 3
  rooms:
  - {name: f3-corridor-south, types: [Hallway], number: 3S, at: [16.5, 7.5], size: [27.0, 3.0]}
  - name: f3-corridor-east
    types: [Hallway]
    number: 3E
    at: [28.5, 19.5]
    size: [3.0, 21.0]
    door: {side: south, width: 3.0}
    furniture:
    - {name: f3-corridor-shelf, types: [ShelfInABuilding], at: [1.3, 5.0], size: [0.4, 1.2, 1.0]}
    places:
    - {in_front_of: f3-corridor-shelf, side: west}
  - name: f3-lab-1
    types: &id006 [LaboratoryRoom]
    number: '301'
    at: [6.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f3-lab-1-bench, types: [Table-PieceOfFurniture], at: [0.0, -2.5], size: [3.0, 0.9, 0.9]}
    - {name: f3-lab-1-shelf, types: [ShelfInABuilding], at: [2.75, 1.0], size: [0.4, 1.2, 1.2]}
    - {name: f3-lab-1-cabinet, types: [Cupboard], at: [-2.7, 0.5], size: [0.6, 1.2, 0.9]}
    places:
    - {in_front_of: f3-lab-1-bench, side: north}
    - {in_front_of: f3-lab-1-shelf, side: west}
    - {in_front_of: f3-lab-1-cabinet, side: east}
  - name: f3-lab-2
    types: *id006
    number: '302'
    at: [12.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f3-lab-2-bench, types: [Table-PieceOfFurniture], at: [0.0, -2.5], size: [3.0, 0.9, 0.9]}
    - {name: f3-lab-2-shelf, types: [ShelfInABuilding], at: [2.75, 1.0], size: [0.4, 1.2, 1.2]}
    - {name: f3-lab-2-cabinet, types: [Cupboard], at: [-2.7, 0.5], size: [0.6, 1.2, 0.9]}
    places:
    - {in_front_of: f3-lab-2-bench, side: north}
    - {in_front_of: f3-lab-2-shelf, side: west}
    - {in_front_of: f3-lab-2-cabinet, side: east}
  - name: f3-office-1
    types: *id001
    number: '303'
    at: [18.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f3-office-1-desk, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f3-office-1-shelf, types: [ShelfInABuilding], at: [2.75, 0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f3-office-1-desk, side: north}
    - {in_front_of: f3-office-1-shelf, side: west}
  - name: f3-kitchen-1
    types: *id003
    number: '304'
    at: [24.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f3-kitchen-1-counter, types: [CounterTop], at: [-1.0, -2.7], size: [3.0, 0.6, 0.9]}
    - {name: f3-kitchen-1-table, types: [KitchenTable], at: [1.2, 0.3], size: [1.2, 0.8, 0.74]}
    - {name: f3-kitchen-1-fridge, types: [Refrigerator], at: [2.6, -2.6], size: [0.7, 0.7, 1.8]}
    - {name: f3-kitchen-1-cupboard, types: [Cupboard], at: [-2.7, 1.0], size: [0.6, 1.2, 0.9]}
    places:
    - {in_front_of: f3-kitchen-1-counter, side: north}
    - {in_front_of: f3-kitchen-1-table, side: west}
    - {in_front_of: f3-kitchen-1-table, side: north}
    - {in_front_of: f3-kitchen-1-cupboard, side: east}
  - name: f3-office-2
    types: *id001
    number: '305'
    at: [6.5, 12.0]
    size: [7.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f3-office-2-desk, types: [Desk], at: [-1.5, 2.6], size: [1.4, 0.7, 0.74]}
    - {name: f3-office-2-shelf, types: [ShelfInABuilding], at: [2.75, -0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f3-office-2-desk, side: south}
    - {in_front_of: f3-office-2-shelf, side: west}
  - name: f3-workshop-1
    types: *id007
    number: '306'
    at: [13.5, 12.0]
    size: [7.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f3-workshop-1-workbench, types: [Table-PieceOfFurniture], at: [0.0, 2.5], size: [2.4, 0.9, 0.9]}
    - {name: f3-workshop-1-tool-cabinet, types: [Cupboard], at: [2.7, -0.0], size: [0.6, 1.4, 1.1]}
    places:
    - {in_front_of: f3-workshop-1-workbench, side: south}
    - {in_front_of: f3-workshop-1-tool-cabinet, side: west}
  - name: f3-lab
    types: *id008
    number: '307'
    at: [22.0, 12.0]
    size: [10.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f3-lab-bench-1, types: [Table-PieceOfFurniture], at: [-2.5, 0.5], size: [2.4, 0.9, 0.9]}
    - {name: f3-lab-bench-2, types: [Table-PieceOfFurniture], at: [2.5, 0.5], size: [2.4, 0.9, 0.9]}
    - {name: f3-lab-shelf, types: [ShelfInABuilding], at: [0.0, 2.75], size: [1.6, 0.4, 1.2]}
    places:
    - {in_front_of: f3-lab-bench-1, side: south}
    - {in_front_of: f3-lab-bench-2, side: south}
    - {in_front_of: f3-lab-shelf, side: south}
  - name: f3-office2-1
    types: *id009
    number: '308'
    at: [33.5, 12.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f3-office2-1-desk-1, types: [Desk], at: [2.6, -1.5], size: [0.7, 1.4, 0.74]}
    - {name: f3-office2-1-desk-2, types: [Desk], at: [2.6, 1.5], size: [0.7, 1.4, 0.74]}
    - {name: f3-office2-1-cabinet, types: [Cupboard], at: [-0.6, -2.7], size: [1.2, 0.6, 0.75]}
    places:
    - {in_front_of: f3-office2-1-desk-1, side: west}
    - {in_front_of: f3-office2-1-desk-2, side: west}
    - {in_front_of: f3-office2-1-cabinet, side: north}
  - name: f3-professor-1
    types: *id002
    number: '309'
    at: [33.5, 19.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f3-professor-1-desk, types: [Desk], at: [2.6, -1.5], size: [0.7, 1.4, 0.74]}
    - {name: f3-professor-1-shelf, types: [ShelfInABuilding], at: [-0.0, 2.75], size: [1.2, 0.4, 1.2]}
    places:
    - {in_front_of: f3-professor-1-desk, side: west}
    - {in_front_of: f3-professor-1-shelf, side: south}
  - name: f3-utility-1
    types: *id010
    number: '310'
    at: [33.5, 26.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f3-utility-1-cabinet, types: [Cupboard], at: [2.7, 0.0], size: [0.6, 2.0, 0.9]}
    - {name: f3-utility-1-trash, types: [TrashContainer], at: [2.6, 2.6], size: [0.5, 0.5, 0.8]}
    places:
    - {in_front_of: f3-utility-1-cabinet, side: west}
- name: f4
  floor_number: 4
  rooms:
  - {name: f4-corridor-south, types: [Hallway], number: 4S, at: [16.5, 7.5], size: [27.0, 3.0]}
  - name: f4-corridor-east
    types: [Hallway]
    number: 4E
    at: [28.5, 19.5]
    size: [3.0, 21.0]
    door: {side: south, width: 3.0}
    furniture:
    - {name: f4-corridor-shelf, types: [ShelfInABuilding], at: [1.3, 5.0], size: [0.4, 1.2, 1.0]}
    places:
    - {in_front_of: f4-corridor-shelf, side: west}
  - name: f4-office-1
    types: *id001
    number: '401'
    at: [6.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f4-office-1-desk, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f4-office-1-shelf, types: [ShelfInABuilding], at: [2.75, 0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f4-office-1-desk, side: north}
    - {in_front_of: f4-office-1-shelf, side: west}
  - name: f4-office2-1
    types: *id009
    number: '402'
    at: [12.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f4-office2-1-desk-1, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f4-office2-1-desk-2, types: [Desk], at: [1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f4-office2-1-cabinet, types: [Cupboard], at: [-2.7, 0.6], size: [0.6, 1.2, 0.75]}
    places:
    - {in_front_of: f4-office2-1-desk-1, side: north}
    - {in_front_of: f4-office2-1-desk-2, side: north}
    - {in_front_of: f4-office2-1-cabinet, side: east}
  - name: f4-professor-1
    types: *id002
    number: '403'
    at: [18.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f4-professor-1-desk, types: [Desk], at: [-1.5, -2.6], size: [1.4, 0.7, 0.74]}
    - {name: f4-professor-1-shelf, types: [ShelfInABuilding], at: [2.75, 0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f4-professor-1-desk, side: north}
    - {in_front_of: f4-professor-1-shelf, side: west}
  - name: f4-conference-1
    types: *id011
    number: '404'
    at: [24.0, 3.0]
    size: [6.0, 6.0]
    door: {side: north}
    furniture:
    - {name: f4-conference-1-table, types: [Table-PieceOfFurniture], at: [0.0, -0.5], size: [2.4, 1.2, 0.74]}
    places:
    - {in_front_of: f4-conference-1-table, side: north}
    - {in_front_of: f4-conference-1-table, side: south}
  - name: f4-kitchen-1
    types: *id003
    number: '405'
    at: [6.5, 12.0]
    size: [7.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f4-kitchen-1-counter, types: [CounterTop], at: [-1.0, 2.7], size: [3.0, 0.6, 0.9]}
    - {name: f4-kitchen-1-table, types: [KitchenTable], at: [1.2, -0.3], size: [1.2, 0.8, 0.74]}
    - {name: f4-kitchen-1-fridge, types: [Refrigerator], at: [2.6, 2.6], size: [0.7, 0.7, 1.8]}
    - {name: f4-kitchen-1-cupboard, types: [Cupboard], at: [-2.7, -1.0], size: [0.6, 1.2, 0.9]}
    places:
    - {in_front_of: f4-kitchen-1-counter, side: south}
    - {in_front_of: f4-kitchen-1-table, side: west}
    - {in_front_of: f4-kitchen-1-table, side: south}
    - {in_front_of: f4-kitchen-1-cupboard, side: east}
  - name: f4-office-2
    types: *id001
    number: '406'
    at: [13.5, 12.0]
    size: [7.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f4-office-2-desk, types: [Desk], at: [-1.5, 2.6], size: [1.4, 0.7, 0.74]}
    - {name: f4-office-2-shelf, types: [ShelfInABuilding], at: [2.75, -0.0], size: [0.4, 1.2, 1.2]}
    places:
    - {in_front_of: f4-office-2-desk, side: south}
    - {in_front_of: f4-office-2-shelf, side: west}
  - name: f4-staff-cafe
    types: [RestaurantSpace]
    number: '407'
    at: [22.0, 12.0]
    size: [10.0, 6.0]
    door: {side: south}
    furniture:
    - {name: f4-staff-cafe-counter, types: [CounterTop], at: [2.5, 2.65], size: [3.0, 0.7, 0.9]}
    - {name: f4-staff-cafe-table-1, types: [EatingTable], at: [-2.5, -0.5], size: [1.2, 0.8, 0.74]}
    - {name: f4-staff-cafe-cabinet, types: [Cupboard], at: [-4.7, 1.5], size: [0.6, 1.4, 0.9]}
    places:
    - {in_front_of: f4-staff-cafe-counter, side: south}
    - {in_front_of: f4-staff-cafe-table-1, side: east}
    - {in_front_of: f4-staff-cafe-table-1, side: north}
    - {in_front_of: f4-staff-cafe-cabinet, side: east}
  - name: f4-lab-1
    types: *id006
    number: '408'
    at: [33.5, 12.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f4-lab-1-bench, types: [Table-PieceOfFurniture], at: [2.5, 0.0], size: [0.9, 3.0, 0.9]}
    - {name: f4-lab-1-shelf, types: [ShelfInABuilding], at: [-1.0, 2.75], size: [1.2, 0.4, 1.2]}
    - {name: f4-lab-1-cabinet, types: [Cupboard], at: [-0.5, -2.7], size: [1.2, 0.6, 0.9]}
    places:
    - {in_front_of: f4-lab-1-bench, side: west}
    - {in_front_of: f4-lab-1-shelf, side: south}
    - {in_front_of: f4-lab-1-cabinet, side: north}
  - name: f4-office-3
    types: *id001
    number: '409'
    at: [33.5, 19.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f4-office-3-desk, types: [Desk], at: [2.6, -1.5], size: [0.7, 1.4, 0.74]}
    - {name: f4-office-3-shelf, types: [ShelfInABuilding], at: [-0.0, 2.75], size: [1.2, 0.4, 1.2]}
    places:
    - {in_front_of: f4-office-3-desk, side: west}
    - {in_front_of: f4-office-3-shelf, side: south}
  - name: f4-storage-1
    types: *id005
    number: '410'
    at: [33.5, 26.5]
    size: [7.0, 7.0]
    door: {side: west}
    furniture:
    - {name: f4-storage-1-rack, types: [ShelfInABuilding], at: [2.75, -1.5], size: [0.4, 2.0, 1.8]}
    - {name: f4-storage-1-shelf, types: [ShelfInABuilding], at: [-0.0, 2.75], size: [2.0, 0.4, 1.2]}
    places:
    - {in_front_of: f4-storage-1-rack, side: west}
    - {in_front_of: f4-storage-1-shelf, side: south}
elevators:
- {shaft: west, at: [1.7, 7.0], size: [2.6, 2.0], door: east}
- {shaft: north, at: [28.0, 31.3], size: [2.0, 2.6], door: south}
people:
- {name: Ines, logo: orbit, workplace: f2-office-1}
- {name: Tomas, logo: stripes, workplace: f3-office2-1}
objects:
- {name: cup-f2-kitchen, types: [Cup], size: [0.09, 0.09, 0.11], on_top_of: f2-kitchen-1-table, at: [0.2, 0.1]}
- {name: cup-f3-lab, types: [Cup], size: [0.09, 0.09, 0.11], on_top_of: f3-lab-1-bench, at: [-0.5, 0.1], logo: chevron}
- {name: mug-f2-office, types: [DrinkingMug], size: [0.09, 0.09, 0.11], on_top_of: f2-office-1-desk, at: [0.3, 0.0], owner: Ines}
