"""The sim campaign's fault ranges as a file (``aprim campaign --backend sim --faults FILE``).

A :class:`~sim.campaign_faults.CampaignFaultRanges` says how likely each drawn fault of a
campaign run is (:func:`~sim.campaign_faults.draw_run`). The file is YAML; every field is
optional and an omitted one keeps the built-in value (``examples/campaigns/faults.yaml``
writes them all out)::

    kind: sim-campaign        # optional; a sim fault *plan* (kind: sim-faults) is refused
    slip: [0.0, 0.06]         # WheelSlip: each run's mean slip ratio, uniform in [lo, hi]
    obstacle: 0.25            # each hidden obstacle comes in with this probability
    obstacle_jitter: 0.3      #   at its world-file pose moved by up to this (m)
    absent: 0.1               # the target vanishes from its shelf ...
    absent_until: 25.0        #   at a random time before this (simulated s)
    moved: 0.1                # the target starts on another shelf (absent + moved <= 1)
    max_forced: 2             # 0..max_forced forced primitive failures a run (int 0..10)
    forced_giveup: 0.1        #   each a Give up with this probability (else a Fail)
    horizon: 90               # fault times in [0, horizon] s (default: the binding's
                              #   campaign.horizon, else 90)
    appearance: on            # on / off (YAML booleans: true / false too), or a mapping
                              #   as in a sim fault plan's appearance block
    world: {target_along: 0.002, target_across: 0.008, target_yaw_deg: 1.0,
            neighbour_shift: 0.003, move_shelf: true}   # MissionRanges (metres, degrees)

Unknown fields, wrong types and values out of range are located
:class:`~spec.errors.SpecError`\\ s (``r.yaml:3:10: absent: must be <= 1, got 1.5``), read by
the project's one field reader, :mod:`spec.yaml_fields`.
"""

from __future__ import annotations

import math
from dataclasses import asdict, replace
from pathlib import Path
from typing import Any

from sim.appearance import AppearanceGap
from sim.campaign_faults import CampaignFaultRanges
from sim.fault_file import read_appearance
from sim.world_variants import MissionRanges
from spec.errors import SpecError
from spec.yaml_fields import Fields, as_seq, scalar_float
from spec.yaml_source import YNode, YScalar, kind_of, parse_yaml, read_yaml_file

__all__ = ["KIND", "MAX_SLIP", "campaign_ranges_json", "load_campaign_ranges",
           "parse_campaign_ranges"]

KIND = "sim-campaign"
MAX_SLIP = 0.95    # slip ratios are < this: at 1 the wheels turn and the base does not move
MAX_HORIZON = 3600.0  # the binding's campaign.horizon has the same cap


def _slip(f: Fields, default: tuple[float, float]) -> tuple[float, float]:
    node = f.raw("slip")
    if node is None:
        return default
    seq = as_seq(node, "slip")
    if len(seq.items) != 2:
        raise SpecError(seq.loc, "slip", f"expected [lo, hi], got {len(seq.items)} numbers")
    lo, hi = (scalar_float(x, f"slip[{i}]", lo=0.0) for i, x in enumerate(seq.items))
    if hi >= MAX_SLIP:
        raise SpecError(seq.items[1].loc, "slip[1]", f"must be < {MAX_SLIP:g}, got {hi:g}")
    if lo > hi:
        raise SpecError(seq.items[0].loc, "slip[0]", f"lo {lo:g} is above hi {hi:g}")
    return lo, hi


def _world(f: Fields, d: MissionRanges) -> MissionRanges:
    node = f.raw("world")
    if node is None:
        return d
    w = Fields(node, "world")
    deg = w.raw("target_yaw_deg")   # omitted: the default itself, not a trip through degrees
    yaw = (d.target_yaw if deg is None
           else math.radians(scalar_float(deg, "world.target_yaw_deg", 0.0, 10.0)))
    out = MissionRanges(w.num("target_along", d.target_along, 0.0, 0.05),
                        w.num("target_across", d.target_across, 0.0, 0.05), yaw,
                        w.num("neighbour_shift", d.neighbour_shift, 0.0, 0.02),
                        w.flag("move_shelf", d.move_shelf))
    w.finish()
    return out


def _appearance(f: Fields, d: CampaignFaultRanges) -> AppearanceGap | None:
    node = f.node.get("appearance")
    if node is None:
        f.used.add("appearance")
        return d.appearance
    if isinstance(node, YScalar) and isinstance(node.value, bool):
        f.used.add("appearance")
        return read_appearance(f) if node.value else None   # off: no AppearanceGap item
    if isinstance(node, YScalar):
        raise SpecError(node.loc, "appearance",
                        f"expected on or off (true or false) or a mapping, found {kind_of(node)}")
    return read_appearance(f)


def _build(node: YNode, d: CampaignFaultRanges) -> CampaignFaultRanges:
    f = Fields(node, "")
    kind = f.text("kind", KIND)
    if kind != KIND:
        hint = (" (a sim fault plan is for 'aprim run --faults'; a sim campaign's --faults "
                "draws its faults from ranges)" if kind == "sim-faults" else "")
        raise SpecError(f.loc_of("kind").loc, "kind", f"must be {KIND}, got {kind!r}{hint}")
    slip = _slip(f, d.slip)
    absent = f.num("absent", d.absent, 0.0, 1.0)
    moved = f.num("moved", d.moved, 0.0, 1.0)
    if absent + moved > 1.0:
        raise SpecError(f.loc_of("moved").loc, "moved",
                        f"absent + moved must be <= 1, got {absent:g} + {moved:g}")
    r = replace(d, slip=slip,
                obstacle=f.num("obstacle", d.obstacle, 0.0, 1.0),
                obstacle_jitter=f.num("obstacle_jitter", d.obstacle_jitter, 0.0, 2.0),
                absent=absent,
                absent_until=f.num("absent_until", d.absent_until, hi=MAX_HORIZON,
                                   positive=True),
                moved=moved,
                max_forced=f.integer("max_forced", d.max_forced, 0, 10),
                forced_giveup=f.num("forced_giveup", d.forced_giveup, 0.0, 1.0),
                horizon=f.num("horizon", d.horizon, hi=MAX_HORIZON, positive=True),
                world=_world(f, d.world),
                appearance=_appearance(f, d))
    f.finish()
    return r


def parse_campaign_ranges(text: str, file: str = "<ranges>",
                          defaults: CampaignFaultRanges = CampaignFaultRanges()
                          ) -> CampaignFaultRanges:
    """The ranges ``text`` says; omitted fields are ``defaults``'."""
    return _build(parse_yaml(text, file), defaults)


def load_campaign_ranges(path: str | Path,
                         defaults: CampaignFaultRanges = CampaignFaultRanges()
                         ) -> CampaignFaultRanges:
    """Read a campaign ranges file; every problem is a located :class:`SpecError`."""
    return _build(read_yaml_file(path), defaults)


def campaign_ranges_json(r: CampaignFaultRanges) -> dict[str, Any]:
    """The ranges as JSON, in the file's own words (``campaign.json``'s ``fault_ranges``)."""
    w = r.world
    return {"kind": KIND, "slip": list(r.slip), "obstacle": r.obstacle,
            "obstacle_jitter": r.obstacle_jitter, "absent": r.absent,
            "absent_until": r.absent_until, "moved": r.moved, "max_forced": r.max_forced,
            "forced_giveup": r.forced_giveup, "horizon": r.horizon,
            "appearance": None if r.appearance is None else asdict(r.appearance),
            "world": {"target_along": w.target_along, "target_across": w.target_across,
                      "target_yaw_deg": math.degrees(w.target_yaw),
                      "neighbour_shift": w.neighbour_shift, "move_shelf": w.move_shelf}}
