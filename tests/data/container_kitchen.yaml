# A small test building with containers (doors, drawers, shelves inside; the YAML schema's container keys):
# a kitchen with a two-door cupboard and a refrigerator, an office with a drawer unit. Not the default building.
name: container-test
levels:
  - name: ground
    floor_number: 1
    rooms:
      - name: hall
        types: [Hallway]
        at: [5.0, 7.0]
        size: [10.0, 2.0]
      - name: kitchen
        types: [Kitchen]
        at: [2.5, 3.0]
        size: [5.0, 6.0]
        door: {side: north}
        furniture:
          - {name: counter, types: [CounterTop], at: [0.0, -2.6], size: [2.0, 0.6, 0.9]}
          - name: cupboard
            types: [Cupboard]
            at: [-2.2, 0.0]
            size: [0.5, 1.2, 0.9]
            doors:
              - {hinge: left, width: 0.6}
              - {hinge: right, left: 0.6}
            shelves: [0.45]
          - name: fridge
            types: [Refrigerator]
            at: [2.15, 1.5]
            size: [0.6, 0.7, 1.8]
            yaw: 180
            doors: [{hinge: right}]
            shelves: [0.6, 1.2]
        places:
          - {in_front_of: counter, side: north}
          - {in_front_of: cupboard, side: east}
      - name: office
        types: [OfficeRoom]
        at: [7.5, 3.0]
        size: [5.0, 6.0]
        door: {side: north}
        furniture:
          - {name: desk, types: [Desk], at: [0.0, -2.3], size: [1.6, 0.8, 0.74]}
          - name: drawers
            types: [Cabinet-PieceOfFurniture]
            at: [2.25, 1.0]
            size: [0.5, 0.5, 0.7]
            yaw: 180
            drawers:
              - {bottom: 0.05, height: 0.3, depth: 0.45}
              - {bottom: 0.37, height: 0.3, depth: 0.45}
        places:
          - {in_front_of: desk, side: north}
