"""``aprim campaign --backend sim --faults FILE``: the fault ranges of a sim campaign from a file.

The loader's located errors (one line, exit 2, nothing written), the fidelity ranges drawing
no forced or world-breaking fault where the built-in ones do, the built-in ranges drawing what
they drew before the file existed, and the replay command carrying ``--faults`` so that it
draws the campaign's own faults. No MuJoCo here: a campaign run is a stub that draws its
world and faults (:func:`sim.campaign_faults.draw_run`, pure data) and reports them;
``tests/sim/test_sim_campaign_ranges.py`` replays a real run byte for byte.
"""

from __future__ import annotations

import hashlib
import json
import shlex
from collections.abc import Iterator
from dataclasses import asdict, replace
from pathlib import Path

import pytest

from aprim.cli import main
from backends.mujoco_campaign import SimCampaignRun
from campaigns.world_campaign import WorldRun
from sim.campaign_faults import CampaignFaultRanges, draw_run, fault_item_json
from sim.campaign_ranges_file import campaign_ranges_json, load_campaign_ranges
from sim.faults import ObstacleAppears, TargetFault
from sim.injection import ForcedFailure
from sim.world import World
from sim.world_loader import load_world

ROOT = Path(__file__).resolve().parents[2]
FIDELITY = ROOT / "examples" / "campaigns" / "fidelity.yaml"
FAULTS = ROOT / "examples" / "campaigns" / "faults.yaml"
DESK = ROOT / "examples" / "drive_to_desk" / "drive_to_desk.yaml"   # binding horizon 20 s


@pytest.fixture(scope="module")
def office() -> World:
    return load_world()


@pytest.fixture
def in_tmp(tmp_path: Path, monkeypatch: pytest.MonkeyPatch) -> Iterator[Path]:
    monkeypatch.chdir(tmp_path)
    yield tmp_path


def _code(argv: list[str]) -> int:
    try:
        return main(argv)
    except SystemExit as exc:
        return int(exc.code or 0)


# ------------------------------------------------------------------------ located errors
BAD = [  # (file text, the one line's start): one planted bad value per kind of field
    ("absent: 1.5\n", "r.yaml:1:9: absent: must be <= 1, got 1.5"),
    ("obstacle: -0.1\n", "r.yaml:1:11: obstacle: must be >= 0"),
    ("forced_giveup: yes\n", "r.yaml:1:16: forced_giveup: expected a number, found a boolean"),
    ("absent: 0.6\nmoved: 0.6\n", "r.yaml:2:8: moved: absent + moved must be <= 1"),
    ("slip: [0.1, 0.95]\n", "r.yaml:1:13: slip[1]: must be < 0.95, got 0.95"),
    ("slip: [0.2, 0.1]\n", "r.yaml:1:8: slip[0]: lo 0.2 is above hi 0.1"),
    ("slip: [-0.1, 0.1]\n", "r.yaml:1:8: slip[0]: must be >= 0"),
    ("slip: [0.1]\n", "r.yaml:1:7: slip: expected [lo, hi], got 1 numbers"),
    ("slip: 0.05\n", "r.yaml:1:7: slip: expected a list, found a number"),
    ("max_forced: 11\n", "r.yaml:1:13: max_forced: expected an integer within 0..10, got 11"),
    ("max_forced: 1.5\n", "r.yaml:1:13: max_forced: expected an integer, found a number"),
    ("horizon: 0\n", "r.yaml:1:10: horizon: must be > 0, got 0"),
    ("absent_until: -5\n", "r.yaml:1:15: absent_until: must be > 0"),
    ("appearance: maybe\n", "r.yaml:1:13: appearance: expected on or off"),
    ("appearance: {camera: {read: 99}}\n", "r.yaml:1:29: appearance.camera.read: must be <= 50"),
    ("world: {move_shelf: 3}\n", "r.yaml:1:21: world.move_shelf: expected true or false"),
    ("world: {target_yaw_deg: 20}\n", "r.yaml:1:25: world.target_yaw_deg: must be <= 10"),
    ("world: {target_yaw: 1}\n", "r.yaml:1:9: world.target_yaw: unknown field (did you mean "
     "'target_yaw_deg'?"),
    ("absnet: 0.1\n", "r.yaml:1:1: absnet: unknown field (did you mean 'absent'?"),
    ("kind: sim-faults\n", "r.yaml:1:7: kind: must be sim-campaign, got 'sim-faults'"),
    ("- absent: 0\n", "r.yaml:1:1: expected a mapping, found a list"),
]


@pytest.mark.parametrize("text,line", BAD, ids=[b[1].split(": ")[1] + f"-{i}"
                                                for i, b in enumerate(BAD)])
def test_a_bad_ranges_file_is_one_located_line_exit_2_and_nothing_written(
        text: str, line: str, in_tmp: Path, capsys: pytest.CaptureFixture[str]) -> None:
    (in_tmp / "r.yaml").write_text(text)
    code = _code(["campaign", str(DESK), "--backend", "sim", "--faults", "r.yaml", "--runs", "2",
                  "--out", "o", "--rates-out", "rates.yaml"])
    err = capsys.readouterr().err
    assert code == 2, err
    assert err.count("\n") == 1 and "Traceback" not in err
    assert err.startswith(line), err
    assert sorted(p.name for p in in_tmp.iterdir()) == ["r.yaml"]   # nothing written


def test_a_missing_ranges_file_is_located_too(in_tmp: Path,
                                              capsys: pytest.CaptureFixture[str]) -> None:
    assert _code(["campaign", str(DESK), "--backend", "sim", "--faults", "nope.yaml"]) == 2
    assert capsys.readouterr().err.startswith("nope.yaml: cannot read")


def test_the_good_files_read() -> None:
    """The controls of the bad cases: the shipped files and every field written well."""
    assert load_campaign_ranges(FAULTS) == CampaignFaultRanges()   # the built-in ranges
    fid = load_campaign_ranges(FIDELITY)
    assert fid == replace(CampaignFaultRanges(), absent=0.0, moved=0.0, max_forced=0,
                          obstacle=0.0)
    assert fid.appearance is not None and fid.slip == (0.0, 0.06)   # both at their defaults


def test_every_field_is_read(tmp_path: Path) -> None:
    f = tmp_path / "r.yaml"
    f.write_text("kind: sim-campaign\nslip: [0.01, 0.02]\nobstacle: 1\nobstacle_jitter: 0\n"
                 "absent: 0.5\nabsent_until: 10\nmoved: 0.5\nmax_forced: 10\n"
                 "forced_giveup: 1\nhorizon: 30\nappearance: off\n"
                 "world: {target_along: 0, target_across: 0.01, target_yaw_deg: 2,\n"
                 "        neighbour_shift: 0, move_shelf: false}\n")
    r = load_campaign_ranges(f)
    assert (r.slip, r.obstacle, r.obstacle_jitter, r.absent, r.absent_until, r.moved,
            r.max_forced, r.forced_giveup, r.horizon, r.appearance) == (
        (0.01, 0.02), 1.0, 0.0, 0.5, 10.0, 0.5, 10, 1.0, 30.0, None)
    assert (r.world.target_along, r.world.target_across, r.world.neighbour_shift,
            r.world.move_shelf) == (0.0, 0.01, 0.0, False)
    assert r.world.target_yaw == pytest.approx(0.0349066, abs=1e-6)
    f.write_text("appearance: {camera: false}\n")   # the sim fault plan's own appearance reader
    gap = load_campaign_ranges(f).appearance
    assert gap is not None and gap.camera.read == 0.0 and gap.template.gamma > 0.0
    f.write_text("appearance: on\n")
    assert load_campaign_ranges(f).appearance == CampaignFaultRanges().appearance


def test_an_omitted_horizon_is_the_bindings_and_a_written_one_wins(tmp_path: Path) -> None:
    binding_default = replace(CampaignFaultRanges(), horizon=20.0)
    assert load_campaign_ranges(FIDELITY, binding_default).horizon == 20.0
    f = tmp_path / "r.yaml"
    f.write_text("horizon: 45\n")
    assert load_campaign_ranges(f, binding_default).horizon == 45.0


# ------------------------------------------------------------------------------- draws
def _kinds(world: World, ranges: CampaignFaultRanges, seeds: range) -> set[type]:
    return {type(x) for s in seeds for x in draw_run(world, s, ranges)[1]}


def test_the_fidelity_ranges_draw_no_forced_or_world_breaking_fault(office: World) -> None:
    bad = {ForcedFailure, TargetFault, ObstacleAppears}
    assert not _kinds(office, load_campaign_ranges(FIDELITY), range(300)) & bad
    # the control: the built-in ranges draw every one of them over the same seeds
    assert _kinds(office, CampaignFaultRanges(), range(300)) >= bad


#: sha256 of seeds 0..39's draws on the office world with the built-in ranges, computed on
#: main before --faults existed (commit 11a1e21); a change here changes every sim campaign
TODAY = "8f01c184c890497c291338bdd551f0312c49d6040a6f13e0ee0e10eea8e0e705"


def _digest(world: World, ranges: CampaignFaultRanges) -> str:
    h = hashlib.sha256()
    for seed in range(40):
        v, items = draw_run(world, seed, ranges)
        h.update(json.dumps([v.name, v.target, [asdict(o) for o in v.offsets],
                             [fault_item_json(x) for x in items]], sort_keys=True).encode())
    return h.hexdigest()


def test_the_built_in_ranges_draw_what_they_drew_before(office: World, tmp_path: Path) -> None:
    assert _digest(office, CampaignFaultRanges()) == TODAY
    assert _digest(office, load_campaign_ranges(FAULTS)) == TODAY     # faults.yaml: the same
    (tmp_path / "empty.yaml").write_text("{}\n")
    assert _digest(office, load_campaign_ranges(tmp_path / "empty.yaml")) == TODAY
    # the control: one rate a hundredth off is another campaign
    assert _digest(office, replace(CampaignFaultRanges(), obstacle=0.26)) != TODAY


# ------------------------------------------------- the CLI: summary and replay commands
def _stub(seen: list[tuple[int, CampaignFaultRanges, tuple[int, ...] | None]]):  # type: ignore[no-untyped-def]
    """A campaign run without MuJoCo: run 0 is a planted violation (so it is shrunk and its
    replay command printed), every other run a GIVEUP; faults drawn as a real run draws them."""
    def run(self: SimCampaignRun, index: int, seed: int,
            keep: tuple[int, ...] | None = None) -> WorldRun:
        world, items = draw_run(self.world, seed, self.ranges)
        seen.append((index, self.ranges, keep))
        status = "violation" if index == 0 else "giveup"
        return WorldRun(index, seed, status, "planted", True, False, 1, 1.0, 0.0,
                        tuple(fault_item_json(x) for x in items), keep,
                        ((1, "MOVE_TO", "fail", 1.0),), (), world.name)
    return run


def test_the_summary_has_the_file_and_every_replay_carries_it(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    seen: list[tuple[int, CampaignFaultRanges, tuple[int, ...] | None]] = []
    monkeypatch.setattr(SimCampaignRun, "__call__", _stub(seen))
    (in_tmp / "my ranges.yaml").write_text("max_forced: 5\nforced_giveup: 0\n")
    code = _code(["campaign", str(DESK), "--backend", "sim", "--faults", "my ranges.yaml",
                  "--runs", "3", "--seed", "4", "--out", "c", "-q"])
    text = capsys.readouterr().out
    assert code == 1, text
    want = replace(CampaignFaultRanges(), max_forced=5, forced_giveup=0.0, horizon=20.0)
    assert {r for _, r, _ in seen} == {want}   # the binding's horizon, the file's rates
    assert "fault ranges from my ranges.yaml: slip 0..0.06, " in text
    assert ", forced 0..5 (Give up 0), " in text
    summary = json.loads((in_tmp / "c" / "campaign.json").read_text())
    assert summary["fault_ranges_file"] == "my ranges.yaml"
    assert summary["fault_ranges"] == campaign_ranges_json(want)
    command = summary["shrunk"][0]["command"]
    assert f"replay: {command}" in text
    argv = shlex.split(command)
    assert argv[argv.index("--faults") + 1] == "my ranges.yaml"
    # the printed command run as it stands draws run 0's faults again (same ranges, same seed)
    campaign_faults = summary["run_list"][0]["faults"]
    seen.clear()
    assert _code(argv[1:] + ["--json"]) == 1
    replayed = json.loads(capsys.readouterr().out)
    assert [r for _, r, _ in seen] == [want]
    keep = summary["shrunk"][0]["keep"]
    assert replayed["faults_kept"] == [campaign_faults[k] for k in keep]
    assert replayed["fault_ranges_file"] == "my ranges.yaml"
    # the control: the same command without --faults draws from the built-in ranges
    seen.clear()
    i = argv.index("--faults")
    assert _code(argv[1:i] + argv[i + 2:] + ["--json"]) == 1
    capsys.readouterr()
    assert [r for _, r, _ in seen] == [replace(CampaignFaultRanges(), horizon=20.0)]


def test_without_faults_the_summary_says_built_in_and_the_command_has_no_faults(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    seen: list[tuple[int, CampaignFaultRanges, tuple[int, ...] | None]] = []
    monkeypatch.setattr(SimCampaignRun, "__call__", _stub(seen))
    assert _code(["campaign", str(DESK), "--backend", "sim", "--runs", "1", "--json", "-q"]) == 1
    summary = json.loads(capsys.readouterr().out)
    assert summary["fault_ranges_file"] is None
    assert summary["fault_ranges"] == campaign_ranges_json(
        replace(CampaignFaultRanges(), horizon=20.0))
    assert "--faults" not in summary["shrunk"][0]["command"]


def test_no_forced_outcomes_reads_forced_none(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """``max_forced: 0`` (the fidelity ranges): the line says so, not "forced 0..0 (Give up
    0.1)", a share of Give ups among forced outcomes that cannot happen."""
    seen: list[tuple[int, CampaignFaultRanges, tuple[int, ...] | None]] = []
    monkeypatch.setattr(SimCampaignRun, "__call__", _stub(seen))
    (in_tmp / "none.yaml").write_text("max_forced: 0\n")
    _code(["campaign", str(DESK), "--backend", "sim", "--faults", "none.yaml",
           "--runs", "2", "--seed", "4", "--out", "c", "-q"])
    text = capsys.readouterr().out
    assert ", forced none, " in text, text
    assert "Give up 0.1" not in text, text


def test_the_replay_command_quotes_a_mission_path_with_a_space(
        in_tmp: Path, monkeypatch: pytest.MonkeyPatch,
        capsys: pytest.CaptureFixture[str]) -> None:
    """A mission in a folder with a space: the printed replay command, split as a shell
    splits it, gives back the mission's path (it was pasted unquoted before)."""
    seen: list[tuple[int, CampaignFaultRanges, tuple[int, ...] | None]] = []
    monkeypatch.setattr(SimCampaignRun, "__call__", _stub(seen))
    folder = in_tmp / "my missions"
    folder.mkdir()
    for f in DESK.parent.iterdir():
        (folder / f.name).write_bytes(f.read_bytes())
    mission = folder / DESK.name
    _code(["campaign", str(mission), "--backend", "sim", "--runs", "3", "--seed", "4",
           "--out", "c", "-q"])
    capsys.readouterr()
    summary = json.loads((in_tmp / "c" / "campaign.json").read_text())
    argv = shlex.split(summary["shrunk"][0]["command"])
    assert Path(argv[2]) == mission, argv
