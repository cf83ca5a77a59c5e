# A fidelity campaign: what the primitives achieve on their own in randomised worlds.
#   aprim campaign --backend sim --faults examples/campaigns/fidelity.yaml --runs 100
# Every world is still drawn from the run's seed (the target's shelf, slot and placement; the
# books' poses), the base still slips and the appearance gap is on (both at their defaults:
# omitted fields keep the built-in ranges, docs/mission.md). What is off is every fault that
# makes GOAL impossible or is injected from outside: no vanishing or moved target, no forced
# Fail or Give up, no hidden obstacle coming in. Every run's GOAL is then possible, so the
# overall GOAL rate is the primitives' own figure.
kind: sim-campaign
absent: 0          # the target never vanishes from its shelf
moved: 0           # nor starts on another shelf than the world file's
max_forced: 0      # no forced primitive failures
obstacle: 0        # no hidden obstacle comes in
