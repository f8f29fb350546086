"""Behaviours and subtrees of the mission: py_trees leaves over the knowledge layer and the robot interface."""
