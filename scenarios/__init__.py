"""The project's mission scenarios and their buildings, installed as the package data of `objsearch_scenarios`
(knowledge/package_data.py): `objsearch run NAME` runs one by its name wherever the project is installed."""
