"""The backends: where a mission meets a robot, each with one run path and one campaign path.

- the abstract backend (contract-faithful primitives, no physics): :mod:`backends.abstract_backend`,
  its run and replay :mod:`backends.abstract_run`, its campaign :mod:`backends.abstract_campaign`;
- MuJoCo: a binding (:mod:`backends.binding`) says which implementation runs each primitive and
  which world predicate reads each physical variable; :mod:`backends.mujoco_run` runs a bound
  mission, :mod:`backends.mujoco_campaign` runs a campaign of them.

The planner (the decision program) never imports a backend; ``aprim`` composes them.
"""
