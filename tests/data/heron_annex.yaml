# Heron Annex: a two-floor building of our own for the learning evaluation (docs/evaluation.md).
#
# Schema: knowledge/data/default_building.yaml's header. Layout of both floors: a 2 x 22 m corridor along y
# at x = 6, four 5 x 6 m rooms west of it (x 0-5) and four east of it (x 7-12), the elevator shaft A at
# the corridor's north end. Unlike Kestrel Hall's, the rooms open onto a north-south corridor, and two of
# them are of types the commonsense table knows nothing about (ServerRoom, ControlRoom).

name: Heron Annex
storey_height: 3.0
observed_at: 1767225600  # 2026-01-01T00:00:00Z

levels:
  - name: h1
    floor_number: 1
    elevation: 0.0
    rooms:
      - name: h1-corridor
        types: [Hallway]
        number: "1C"
        at: [6.0, 11.0]
        size: [2.0, 22.0]
      - name: h1-cafe
        types: [RestaurantSpace]
        number: "101"
        at: [2.5, 3.0]
        size: [5.0, 6.0]
        door: {side: east}
        furniture:
          - {name: h1-cafe-counter, types: [CounterTop], at: [-1.9, 0.0], size: [0.7, 2.4, 0.9]}
          - {name: h1-cafe-table-1, types: [EatingTable], at: [1.0, 1.6], size: [0.9, 0.9, 0.74]}
          - {name: h1-cafe-table-2, types: [EatingTable], at: [1.0, -1.6], size: [0.9, 0.9, 0.74]}
        places:
          - {in_front_of: h1-cafe-counter, side: east}
          - {in_front_of: h1-cafe-table-1, side: south}
          - {in_front_of: h1-cafe-table-2, side: north}
      - name: h1-kitchen
        types: [Kitchen]
        number: "102"
        at: [2.5, 9.0]
        size: [5.0, 6.0]
        door: {side: east}
        furniture:
          - {name: h1-kitchen-counter, types: [CounterTop], at: [-1.9, 0.3], size: [0.7, 2.4, 0.9]}
          - {name: h1-kitchen-fridge, types: [Refrigerator], at: [-1.9, -2.3], size: [0.7, 0.7, 1.8]}
          - {name: h1-kitchen-table, types: [KitchenTable], at: [1.0, 1.8], size: [1.0, 0.7, 0.74]}
        places:
          - {in_front_of: h1-kitchen-counter, side: east}
          - {in_front_of: h1-kitchen-table, side: south}
      - name: h1-office-1
        types: [OfficeRoom]
        number: "103"
        at: [2.5, 15.0]
        size: [5.0, 6.0]
        door: {side: east}
        furniture:
          - {name: h1-office-1-desk, types: [Desk], at: [-1.0, 2.2], size: [1.4, 0.7, 0.74]}
          - {name: h1-office-1-shelf, types: [ShelfInABuilding], at: [-2.25, -1.5], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: h1-office-1-desk, side: south}
          - {in_front_of: h1-office-1-shelf, side: east}
      - name: h1-workshop
        types: [Workshop]
        number: "104"
        at: [2.5, 21.0]
        size: [5.0, 6.0]
        door: {side: east}
        furniture:
          - {name: h1-workshop-bench, types: [Table-PieceOfFurniture], at: [-0.8, 2.3], size: [2.4, 0.8, 0.9]}
          - {name: h1-workshop-shelf, types: [ShelfInABuilding], at: [-2.25, -1.5], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: h1-workshop-bench, side: south}
          - {in_front_of: h1-workshop-shelf, side: east}
      - name: h1-mailroom
        types: [UtilityRoom]
        number: "105"
        at: [9.5, 3.0]
        size: [5.0, 6.0]
        door: {side: west}
        furniture:
          - {name: h1-mailroom-shelf, types: [ShelfInABuilding], at: [2.25, 0.0], size: [0.4, 2.0, 1.8]}
          - {name: h1-mailroom-table, types: [Table-PieceOfFurniture], at: [0.3, 2.3], size: [1.2, 0.6, 0.74]}
        places:
          - {in_front_of: h1-mailroom-shelf, side: west}
          - {in_front_of: h1-mailroom-table, side: south}
      - name: h1-office-2
        types: [OfficeRoom]
        number: "106"
        at: [9.5, 9.0]
        size: [5.0, 6.0]
        door: {side: west}
        furniture:
          - {name: h1-office-2-desk, types: [Desk], at: [1.0, 2.2], size: [1.4, 0.7, 0.74]}
          - {name: h1-office-2-shelf, types: [ShelfInABuilding], at: [2.25, -1.5], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: h1-office-2-desk, side: south}
          - {in_front_of: h1-office-2-shelf, side: west}
      - name: h1-storage
        types: [StorageRoom]
        number: "107"
        at: [9.5, 15.0]
        size: [5.0, 6.0]
        door: {side: west}
        furniture:
          - {name: h1-storage-shelf-1, types: [ShelfInABuilding], at: [2.25, 0.0], size: [0.4, 2.0, 1.8]}
          - {name: h1-storage-shelf-2, types: [ShelfInABuilding], at: [0.3, 2.75], size: [2.0, 0.4, 1.8]}
        places:
          - {in_front_of: h1-storage-shelf-1, side: west}
          - {in_front_of: h1-storage-shelf-2, side: south}
      - name: h1-server-room
        types: [ServerRoom]
        number: "108"
        at: [9.5, 21.0]
        size: [5.0, 6.0]
        door: {side: west}
        furniture:
          - {name: h1-server-rack, types: [Cupboard], at: [2.15, 0.0], size: [0.6, 2.0, 1.9]}
          - {name: h1-server-desk, types: [Desk], at: [0.3, 2.3], size: [1.2, 0.6, 0.74]}
        places:
          - {in_front_of: h1-server-rack, side: west}
          - {in_front_of: h1-server-desk, side: south}
  - name: h2
    floor_number: 2
    rooms:
      - name: h2-corridor
        types: [Hallway]
        number: "2C"
        at: [6.0, 11.0]
        size: [2.0, 22.0]
      - name: h2-lab-1
        types: [LaboratoryRoom]
        number: "201"
        at: [2.5, 3.0]
        size: [5.0, 6.0]
        door: {side: east}
        furniture:
          - {name: h2-lab-1-bench, types: [CounterTop], at: [-1.9, 0.0], size: [0.7, 3.0, 0.9]}
          - {name: h2-lab-1-table, types: [Table-PieceOfFurniture], at: [0.8, 2.1], size: [1.2, 0.8, 0.74]}
        places:
          - {in_front_of: h2-lab-1-bench, side: east}
          - {in_front_of: h2-lab-1-table, side: south}
      - name: h2-lab-2
        types: [LaboratoryRoom]
        number: "202"
        at: [2.5, 9.0]
        size: [5.0, 6.0]
        door: {side: east}
        furniture:
          - {name: h2-lab-2-bench, types: [CounterTop], at: [-1.9, 0.0], size: [0.7, 3.0, 0.9]}
          - {name: h2-lab-2-shelf, types: [ShelfInABuilding], at: [0.8, 2.75], size: [1.6, 0.4, 1.8]}
        places:
          - {in_front_of: h2-lab-2-bench, side: east}
          - {in_front_of: h2-lab-2-shelf, side: south}
      - name: h2-kitchenette
        types: [Kitchen]
        number: "203"
        at: [2.5, 15.0]
        size: [5.0, 6.0]
        door: {side: east}
        furniture:
          - {name: h2-kitchenette-counter, types: [CounterTop], at: [-1.9, 0.5], size: [0.7, 2.0, 0.9]}
          - {name: h2-kitchenette-fridge, types: [Refrigerator], at: [-1.9, -2.0], size: [0.7, 0.7, 1.8]}
        places:
          - {in_front_of: h2-kitchenette-counter, side: east}
      - name: h2-conference
        types: [ConferenceRoom]
        number: "204"
        at: [2.5, 21.0]
        size: [5.0, 6.0]
        door: {side: east}
        furniture:
          - {name: h2-conference-table, types: [Table-PieceOfFurniture], at: [-0.5, 0.0], size: [2.4, 1.2, 0.74]}
        places:
          - {in_front_of: h2-conference-table, side: north}
          - {in_front_of: h2-conference-table, side: south}
      - name: h2-office-3
        types: [OfficeRoom]
        number: "205"
        at: [9.5, 3.0]
        size: [5.0, 6.0]
        door: {side: west}
        furniture:
          - {name: h2-office-3-desk, types: [Desk], at: [1.0, 2.2], size: [1.4, 0.7, 0.74]}
          - {name: h2-office-3-shelf, types: [ShelfInABuilding], at: [2.25, -1.5], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: h2-office-3-desk, side: south}
          - {in_front_of: h2-office-3-shelf, side: west}
      - name: h2-prof-office
        types: [ProfessorsOffice]
        number: "206"
        at: [9.5, 9.0]
        size: [5.0, 6.0]
        door: {side: west}
        furniture:
          - {name: h2-prof-office-desk, types: [Desk], at: [1.0, 2.2], size: [1.6, 0.8, 0.74]}
          - {name: h2-prof-office-shelf, types: [ShelfInABuilding], at: [2.25, -1.5], size: [0.4, 1.2, 1.8]}
        places:
          - {in_front_of: h2-prof-office-desk, side: south}
          - {in_front_of: h2-prof-office-shelf, side: west}
      - name: h2-office-4
        types: [OfficeRoom]
        number: "207"
        at: [9.5, 15.0]
        size: [5.0, 6.0]
        door: {side: west}
        furniture:
          - {name: h2-office-4-desk, types: [Desk], at: [1.0, -2.2], size: [1.4, 0.7, 0.74]}
        places:
          - {in_front_of: h2-office-4-desk, side: north}
      - name: h2-control-room
        types: [ControlRoom]
        number: "208"
        at: [9.5, 21.0]
        size: [5.0, 6.0]
        door: {side: west}
        furniture:
          - {name: h2-control-console, types: [Table-PieceOfFurniture], at: [1.9, 0.0], size: [0.8, 2.4, 0.74]}
        places:
          - {in_front_of: h2-control-console, side: west}

elevators:
  - {shaft: A, at: [6.0, 23.0], door: south}
