"""The task executive, by concern: the robot contract (contract/), its Drake body (drake/), the mission runtime
(mission/), batch experiments (batch/) and the front-ends (commands/, web/, cli.py); docs/architecture.md."""

__version__ = "0.1.0"  # the project's one version (pyproject.toml reads it; `objsearch --version` shows it)
