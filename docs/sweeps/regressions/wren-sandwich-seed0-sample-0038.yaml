name: sample-0038
map: ../../../scenarios/buildings/wren_cottage.yaml
task:
  object: Sandwich
start:
  place: kitchen-table-east
deliver:
  place: dresser-1-north
  'on': dresser-1
  at:
  - 0.1662
  - -0.1004
world_objects:
- name: sought-object
  class: Sandwich
  'on': hall-console
  at:
  - -0.3733
  - 0.0098
  yaw: 267.18
remove_instances: all
