name: sample-0015
task:
  object: Bowl-Eating
start:
  place: f3-locker-room-bench-south
deliver:
  place: f3-kitchen-table-west
  'on': f3-kitchen-table
  at:
  - 0.2162
  - 0.0167
world_objects:
- name: sought-object
  class: Bowl-Eating
  'on': f2-meeting-table
  at:
  - -0.3135
  - 0.2486
  yaw: 66.5
remove_instances: all
