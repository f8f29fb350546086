"""The task executive, by concern: the robot contract (contract/), its Drake body (drake/), the mission runtime
(mission/), batch experiments (batch/) and the front-ends (commands/, web/, cli.py); README, "How it is built"."""
