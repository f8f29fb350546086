"""The task executive: robot interface, its Drake implementation, the mission runner and the CLI."""
