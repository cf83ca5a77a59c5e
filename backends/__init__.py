"""The backends: where a mission meets a robot (the binding), and the MuJoCo run path.

A binding (:mod:`backends.binding`) says which implementation runs each primitive and which
world predicate reads each physical variable; :mod:`backends.mujoco_run` runs a bound mission
in MuJoCo. The abstract backend is :mod:`planner.abstract_run`.
"""
