"""The project's robot (pr2/) and object textures (textures/), installed as the package data of
`objsearch_models` (knowledge/package_data.py); package.xml makes the folder Drake's package://objsearch_models."""
