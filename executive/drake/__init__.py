"""The Drake simulation behind the Robot interface: models, world, diagram, actions (imports pydrake)."""
