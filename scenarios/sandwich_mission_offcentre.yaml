# The sandwich mission with the sandwich 0.9 m east of the middle of the restaurant counter (3 m long
# along x). The robot stands in front of the counter's middle and searches the whole top, in the looks it
# plans over it: the sandwich is seen so obliquely that the head camera's light leaves its top face dark
# (perception judges the bread's colour with that shading undone). Out of reach from the place, the robot
# slides sideways along the counter before it grasps, then delivers as in sandwich_mission.yaml.
name: sandwich_mission_offcentre
task:
  object: Sandwich
start:
  place: f3-lab-kitchen-table-north
world_objects:
  - {name: sandwich, class: Sandwich, on: f1-restaurant-counter, at: [0.9, 0.0]}
greedy: true
