# Wren Cottage: a small two-storey house with a lift (the schema is documented in
# knowledge/data/default_building.yaml). Each floor: a 2 m wide hall along x at y = 5, rooms north and
# south of it joined to it by 1.0 m doors, and the lift shaft at the hall's east end.
#
# NOTE: the doors are 1.0 m, the narrowest the loader accepts on this branch. Once the loader takes its
# door rule from the robot's footprint (PR2.min_door_width, below 0.85 m), make them 0.9 m, as a house's
# doors are: change every `width: 1.0` below to `width: 0.9`.
# The shaft is 2.6 m deep behind its 2 m door wall, so that the side nearest the call panel (where the
# simulation cuts the car's entrance on this branch) is the side the map's `door:` names.

name: Wren Cottage
storey_height: 2.8
observed_at: 1767225600  # 2026-01-01T00:00:00Z

levels:
  - name: ground
    floor_number: 1
    rooms:
      - name: ground-hall
        types: [Hallway]
        at: [5.5, 5.0]
        size: [11.0, 2.0]
        furniture:
          - {name: hall-console, types: [Table-PieceOfFurniture], at: [-4.9, 0.7], size: [0.9, 0.4, 0.8]}
        places:
          - {in_front_of: hall-console, side: south}
      - name: kitchen
        types: [Kitchen]
        at: [2.5, 2.0]
        size: [5.0, 4.0]
        door: {side: north, offset: 1.0, width: 1.0}
        furniture:
          - {name: kitchen-counter, types: [CounterTop], at: [-0.6, -1.7], size: [3.6, 0.6, 0.9]}
          - {name: kitchen-cabinet, types: [Cupboard], at: [-2.2, 0.6], size: [0.6, 1.2, 0.9]}
          - {name: kitchen-fridge, types: [Refrigerator], at: [2.15, -1.6], size: [0.7, 0.7, 1.8]}
          - {name: kitchen-table, types: [KitchenTable], at: [0.3, 0.3], size: [1.0, 0.8, 0.74]}
        places:
          - {in_front_of: kitchen-counter, side: north}
          - {in_front_of: kitchen-cabinet, side: east}
          - {in_front_of: kitchen-table, side: east}
      - name: living-room
        types: [LivingRoom]
        at: [8.0, 2.0]
        size: [6.0, 4.0]
        door: {side: north, offset: -1.5, width: 1.0}
        furniture:
          - {name: coffee-table, types: [Table-PieceOfFurniture], at: [0.5, -0.3], size: [1.0, 0.6, 0.45]}
          - {name: sideboard, types: [Cupboard], at: [2.7, 0.0], size: [0.5, 1.6, 0.8]}
          - {name: living-room-shelf, types: [ShelfInABuilding], at: [-1.5, -1.8], size: [1.2, 0.4, 1.8]}
        places:
          - {in_front_of: coffee-table, side: north}
          - {in_front_of: sideboard, side: west}
      - name: study
        types: [OfficeRoom]
        at: [2.0, 8.0]
        size: [4.0, 4.0]
        door: {side: south, width: 1.0}
        furniture:
          - {name: study-desk, types: [Desk], at: [0.0, 1.6], size: [1.4, 0.7, 0.74]}
          - {name: study-shelf, types: [ShelfInABuilding], at: [-1.8, 0.0], size: [0.4, 1.2, 1.2]}
        places:
          - {in_front_of: study-desk, side: south}
          - {in_front_of: study-shelf, side: east}
      - name: ground-bathroom
        types: [Bathroom]
        at: [5.5, 7.5]
        size: [3.0, 3.0]
        door: {side: south, width: 1.0}
        furniture:
          - {name: ground-bathroom-cabinet, types: [Cupboard], at: [0.9, 1.2], size: [0.8, 0.5, 0.85]}
        places:
          - {in_front_of: ground-bathroom-cabinet, side: south}

  - name: upstairs
    floor_number: 2
    rooms:
      - name: upstairs-hall
        types: [Hallway]
        at: [5.5, 5.0]
        size: [11.0, 2.0]
        furniture:
          - {name: landing-shelf, types: [ShelfInABuilding], at: [-5.1, 0.0], size: [0.4, 1.0, 1.0]}
        places:
          - {in_front_of: landing-shelf, side: east}
      - name: bedroom-1
        types: [BedRoom]
        at: [2.5, 2.0]
        size: [5.0, 4.0]
        door: {side: north, offset: 1.0, width: 1.0}
        furniture:
          - {name: bed-1, types: [Bed-PieceOfFurniture], at: [-1.4, -0.9], size: [2.0, 1.6, 0.5]}
          - {name: nightstand-1, types: [Table-PieceOfFurniture], at: [-2.2, 0.55], size: [0.45, 0.45, 0.55]}
          - {name: dresser-1, types: [Cupboard], at: [1.4, -1.7], size: [1.2, 0.5, 0.9]}
        places:
          - {in_front_of: nightstand-1, side: east}
          - {in_front_of: dresser-1, side: north}
      - name: bedroom-2
        types: [BedRoom]
        at: [8.0, 2.0]
        size: [6.0, 4.0]
        door: {side: north, offset: -1.5, width: 1.0}
        furniture:
          - {name: bed-2, types: [Bed-PieceOfFurniture], at: [1.8, -0.9], size: [2.0, 1.6, 0.5]}
          - {name: desk-2, types: [Desk], at: [-1.6, -1.6], size: [1.2, 0.6, 0.74]}
          - {name: nightstand-2, types: [Table-PieceOfFurniture], at: [2.6, 0.55], size: [0.45, 0.45, 0.55]}
        places:
          - {in_front_of: desk-2, side: north}
          - {in_front_of: nightstand-2, side: west}
      - name: upstairs-bathroom
        types: [Bathroom]
        at: [2.5, 8.0]
        size: [5.0, 4.0]
        door: {side: south, width: 1.0}
        furniture:
          - {name: vanity, types: [CounterTop], at: [0.0, 1.65], size: [1.4, 0.6, 0.85]}
        places:
          - {in_front_of: vanity, side: south}
      - name: box-room
        types: [StorageRoom]
        at: [6.5, 7.5]
        size: [3.0, 3.0]
        door: {side: south, width: 1.0}
        furniture:
          - {name: box-room-shelf, types: [ShelfInABuilding], at: [0.0, 1.25], size: [1.6, 0.4, 1.2]}
        places:
          - {in_front_of: box-room-shelf, side: south}

elevators:
  - {shaft: lift, at: [9.0, 7.3], size: [2.0, 2.6], door: south}

people:
  - {name: Sam, logo: orbit, workplace: study}
