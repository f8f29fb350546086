# Two floors and two lift shafts. Shaft A, nearer the hall's west end in a straight line, opens into a
# closet whose 0.75 m door the robot cannot pass (the loader warns); shaft B at the east end opens
# onto the hall. (tests/test_elevator.py)
name: Two shafts
storey_height: 3.0
levels:
  - name: t1
    floor_number: 1
    rooms:
      - {name: t1-hall, types: [Hallway], at: [10.0, 1.5], size: [20.0, 3.0]}
      - name: t1-closet
        types: [StorageRoom]
        at: [3.0, 5.0]
        size: [4.0, 4.0]
        door: {side: south, width: 0.75}
      - name: t1-office
        types: [OfficeRoom]
        at: [14.0, 5.5]
        size: [6.0, 5.0]
        door: {side: south}
  - name: t2
    floor_number: 2
    rooms:
      - {name: t2-hall, types: [Hallway], at: [10.0, 1.5], size: [20.0, 3.0]}
      - name: t2-closet
        types: [StorageRoom]
        at: [3.0, 5.0]
        size: [4.0, 4.0]
        door: {side: south, width: 0.75}
      - name: t2-office
        types: [OfficeRoom]
        at: [14.0, 5.5]
        size: [6.0, 5.0]
        door: {side: south}
elevators:
  - {shaft: A, at: [4.0, 8.0], size: [2.0, 2.0], door: south}
  - {shaft: B, at: [19.0, 4.0], size: [2.0, 2.0], door: south}
