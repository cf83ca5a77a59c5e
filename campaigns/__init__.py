"""Fault-injection campaigns over the decision program (`planner/`).

What a campaign is made of, apart from the backends that run it (`backends/abstract_campaign.py`,
`backends/mujoco_campaign.py`): fault plans (`fault_plans`), the worker side of a chunk of runs
(`chunk_runs`), where chunks run — in process, local workers or Ray (`runners`,
`worker_pool`), one-run-per-task campaigns over an expensive backend (`world_campaign`), the one
shrinker (`shrink`), what a campaign reports (`summary`, `world_summary`, `report`) and the
outcome rates a campaign measured against the table's prediction (`calibration`).
"""
