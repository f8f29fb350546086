# Two floors, a hall along x and an office north of its west end; the lift stands north of the hall's
# east end with its doors south, onto the hall. East of the shaft there is no room: the side nearest
# its call panel, where the car was once entered from, opens onto nothing. (tests/test_elevator.py)
name: Side door lift
storey_height: 3.0
levels:
  - name: s1
    floor_number: 1
    rooms:
      - {name: s1-hall, types: [Hallway], at: [5.0, 1.5], size: [10.0, 3.0]}
      - name: s1-office
        types: [OfficeRoom]
        at: [3.0, 6.0]
        size: [6.0, 6.0]
        door: {side: south}
  - name: s2
    floor_number: 2
    rooms:
      - {name: s2-hall, types: [Hallway], at: [5.0, 1.5], size: [10.0, 3.0]}
      - name: s2-office
        types: [OfficeRoom]
        at: [3.0, 6.0]
        size: [6.0, 6.0]
        door: {side: south}
elevators:
  - {shaft: S, at: [8.0, 4.0], size: [2.0, 2.0], door: south}
