"""The knowledge layer: ontology, semantic maps, location models, path costs, utilities and queries.

Knows nothing of behaviour trees or of the simulator.
"""
