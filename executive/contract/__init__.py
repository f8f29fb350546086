"""What the layers above share and trees/ may use: the robot contract (robot.py), the simulated world's
ground truth as scenarios give it (world_spec.py) and the vocabulary of what happened (results.py).

Imports nothing of the rest of executive/ (tests/test_layers.py checks it), so trees/ can use it without
pulling in the application."""
