# A fault campaign: the built-in ranges written out (the same draws as no --faults at all),
# a starting point for hammering recovery harder.
#   aprim campaign --backend sim --faults examples/campaigns/faults.yaml --runs 100
# Every field is optional; an omitted one keeps the value below (docs/mission.md).
kind: sim-campaign
slip: [0.0, 0.06]      # WheelSlip: each run's mean wheel-slip ratio, uniform in [lo, hi]
                       #   (0 <= lo <= hi < 0.95)
obstacle: 0.25         # each hidden obstacle of the world comes in with this probability,
                       #   at a random time in [0, horizon] (once it is clear of the robot)
obstacle_jitter: 0.3   #   at its world-file pose moved by up to this many metres in x and y
absent: 0.1            # the target vanishes from its shelf (GOAL is then impossible) ...
absent_until: 25.0     #   at a random time before this (simulated s; before any pick starts)
moved: 0.1             # the target starts on another shelf (absent + moved <= 1)
max_forced: 2          # 0..max_forced forced primitive failures a run, uniformly (0..10),
                       #   each hitting whatever primitive runs at a random time in [0, horizon]
forced_giveup: 0.1     #   each a Give up with this probability, else a Fail
# horizon: 90          # fault times are drawn in [0, horizon] simulated seconds; omitted:
                       #   the binding's campaign.horizon, else 90 (a book mission's length)
appearance: on         # the appearance gap (template photo, camera noise, lighting,
                       #   calibration and map error, each drawn from the run's seed): on / off,
                       #   or a mapping as in a sim fault plan's appearance block
world:                 # how each run's world varies (sim.world_variants.MissionRanges)
  target_along: 0.002     # the target deeper into / out of its slot, up to this (m)
  target_across: 0.008    # the target along its row, up to this (m)
  target_yaw_deg: 1.0     # the target turned by up to this (degrees)
  neighbour_shift: 0.003  # the target's neighbours off their slots, up to this (m)
  move_shelf: true        # the target may start on any shelf, in a random slot
