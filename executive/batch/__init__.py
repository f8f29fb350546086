"""Batch experiments over many missions: campaigns of missions in worker processes or on Ray
(campaign.py), the placement sweep (sweep.py), simulated evaluation trials (sim_eval.py), the outcome
classes of a mission report (outcomes.py) and the plots (plots.py)."""
