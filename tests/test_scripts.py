"""The scripts that reproduce figures in notes/ and cases/ run, in their quick modes, so
that they cannot rot: each on a short case, its result checked for what it measures."""
import importlib.util
import sys

import numpy as np
import pytest

from conftest import ROOT

pytestmark = pytest.mark.slow  # whole passages and scripts: the full suite, not the quick tier


def _main(path):
    spec = importlib.util.spec_from_file_location(path.stem, path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[path.stem] = module
    spec.loader.exec_module(module)
    return module.main


def test_time_step_convergence_quick():
    worst = _main(ROOT / "notes" / "scripts" / "time_step_convergence.py")(["0.0014", "--quick"])
    assert 0.0 < worst["short_straight"][0] < 5.0  # a real difference, of the size the criterion judges


def test_window_validation_quick():
    worst = _main(ROOT / "notes" / "scripts" / "window_validation.py")(["--quick"])
    assert 0.0 < max(worst.values()) < 5.0


def test_convergence_quick():
    out = _main(ROOT / "notes" / "scripts" / "convergence.py")(["--quick"])
    assert set(out) == {"half step", "12 elements"}
    assert all(abs(v) < 10.0 for change in out.values() for v in change.values())


def test_the_scripting_example_runs():
    """cases/scripting/sensors.py: sensors on the head and on the wire at mid-span, a
    parameter changed in code; the wire rises under the passing pantograph, the head
    moves, and the time series' columns are the CSV's."""
    out = _main(ROOT / "cases" / "scripting" / "sensors.py")(["--quick"])
    assert out["head_z_range_m"] > 1e-3 and out["wire_uplift_max_m"] > 1e-3
    assert out["columns"][:5] == ["t_s", "s_m", "force_raw_N", "force_filtered_N", "strip_lateral_m"]
    assert 100.0 < out["mean_force_N"] < 250.0


@pytest.mark.parametrize("study", ["curve_insertion", "two_sections"])
def test_the_case_studies_run_quick(study, tmp_path):
    """The worked studies of README, quick: they run through; the two-section one writes
    its overlap figure and images."""
    argv = ["--quick"] + (["--out", str(tmp_path)] if study == "two_sections" else [])
    _main(ROOT / "cases" / study / "study.py")(argv)
    if study == "two_sections":
        assert (tmp_path / "overlap_forces.png").exists() and len(list(tmp_path.glob("*.png"))) >= 2


def test_the_spacing_study_runs_quick(tmp_path):
    """The two-pantograph spacing study, quick (the 4-span line, two spacings and a
    pantograph alone, as a sweep on two processes): the trailing pantograph runs into the
    leading one's waves, which the leading one does not feel back within this run."""
    entries = _main(ROOT / "cases" / "two_pantographs" / "study.py")(["--quick", "--out", str(tmp_path)])
    alone = next(e for e in entries if e["offset_m"] is None)["pantographs"][0]
    trains = [e for e in entries if e["offset_m"] is not None]
    assert sorted(e["offset_m"] for e in trains) == [40.0, 50.0]
    for e in trains:
        lead, trail = e["pantographs"]
        assert trail["std_N"] > 1.2 * alone["std_N"] and trail["std_N"] > lead["std_N"]
    assert (tmp_path / "spacing_study.json").exists()


def test_train_window_validation_quick():
    """A train's window agrees with its whole line per pantograph (the 4-span line, window
    (1, 1)); the script also measures how much the trailing pantograph (40 m behind here,
    so its waves reach the leading one within the run) disturbs the leading one."""
    worst = _main(ROOT / "notes" / "scripts" / "train_window_validation.py")(["--quick"])
    assert worst["window 0"] < 1.0 and worst["window 1"] < 1.0 and worst["disturbed"] > 0.0


def test_the_hard_spot_sensitivity_study_runs_quick(tmp_path):
    """The sensitivity study's plan (each input at its range's ends, a joint sample) runs
    as one sweep; the swings it reports are the spread of the runs it made."""
    res = _main(ROOT / "cases" / "hard_spot" / "study.py")(["--quick", "--out", str(tmp_path)])
    stats = res["stats"]
    assert {"baseline", "arm_length_low", "arm_length_high", "arm_mass_low", "arm_mass_high", "joint00",
            "joint01"} <= set(stats)
    lo, hi, base = stats["arm_length_low"], stats["arm_length_high"], stats["baseline"]
    swing = res["swings"]["steady-arm length [m]"]["std_N"]
    assert swing == max(lo["std_N"], hi["std_N"], base["std_N"]) - min(lo["std_N"], hi["std_N"], base["std_N"]) > 0


def test_the_tolerance_study_runs_quick(tmp_path):
    res = _main(ROOT / "cases" / "tolerances" / "study.py")(["--quick", "--out", str(tmp_path)])
    assert len(res["samples"]["std"]) == 2 and (tmp_path / "tolerance.md").exists()
    assert res["samples"]["std"] != [res["nominal"]["std"]] * 2  # the errors change the run


def test_sweep_throughput_quick():
    out = _main(ROOT / "notes" / "scripts" / "sweep_throughput.py")(["--quick", "--jobs", "2"])
    assert len(out["rows"]) == 2 and all(r["overhead_per_job_s"] < 5.0 for r in out["rows"])


def test_the_environment_study_runs_quick(tmp_path):
    """The wind study, quick (the 4-span line, statics at 0 / 25 / 50 m/s, two runs as a
    sweep): the blow-out grows with the wind and the turbulent run sways the contact point
    wider than the calm one."""
    out = _main(ROOT / "cases" / "environment" / "study.py")(["--quick", "--out", str(tmp_path)])
    st = out["statics"]["straight"]
    assert st["blowout_m"][0] == 0.0 and 0 < st["blowout_m"][1] < st["blowout_m"][2]
    rows = {(r["speed_m_per_s"], r["turbulent"]): r for r in out["dynamics"]["rows"]}
    assert set(rows) == {(0.0, False), (25.0, True), (25.0, False)}
    assert rows[25.0, True]["sweep_m"][1] > rows[0.0, False]["sweep_m"][1]
    assert rows[25.0, True]["std_N"] != rows[25.0, False]["std_N"]
    assert (tmp_path / "wind.png").exists() and (tmp_path / "environment.json").exists()


def test_wind_cost_quick():
    out = _main(ROOT / "notes" / "scripts" / "wind_cost.py")(["--quick"])
    assert set(out["ratios"]) == {"turbulent/calm", "turbulent/steady", "steady/calm"}
    assert all(r > 0 for r in out["ratios"].values())


def test_the_approval_study_runs(tmp_path):
    found = _main(ROOT / "cases" / "approval" / "study.py")(["--quick", "--out", str(tmp_path)])
    assert found["short"]["jobs"] == 1 and (tmp_path / "short" / "report.html").exists()


def test_the_start_independence_script_runs():
    """Two starts whose reflections from the first anchor pass before the short case's
    window: the same mean within 0.5 % (measured 0.05 %); sigma within 2 % (measured
    1.2 %: on 4 spans the far anchor's reflections of the start reach the window's end,
    which the 22-span table in notes/dynamics.md keeps out)."""
    found = _main(ROOT / "notes" / "scripts" / "start_independence.py")(["--quick"])
    (m2, s2), (m10, s10) = (found[("whole line", s, (55.0, 165.0))] for s in (2.0, 10.0))
    assert abs(m10 / m2 - 1) < 0.005 and abs(s10 / s2 - 1) < 0.02, (m2, s2, m10, s10)


def test_the_step_profile_script_runs():
    found = _main(ROOT / "notes" / "scripts" / "step_profile.py")(["--quick"])
    assert found["model_ms"] > 0 and all(len(v) == 2 and min(v) > 0 for v in found["bare"].values())


def test_the_stitched_study_runs(tmp_path):
    """The quick study: the stitch wire raises the support's elasticity and lowers the
    non-uniformity of the test line; both lines run."""
    found = _main(ROOT / "cases" / "stitched" / "study.py")(["--quick", "--out", str(tmp_path)])
    el = found["elasticity"]
    assert el["stitched"]["support"] > 1.3 * el["simple"]["support"]
    assert el["stitched"]["non_uniformity"] < 0.5 * el["simple"]["non_uniformity"]
    assert {r["line"] for r in found["runs"]} == {"stitched", "simple"}
    assert all(np.isfinite(r["uplift_mm"]) for r in found["runs"])


def test_the_line_parts_cost_script_runs():
    found = _main(ROOT / "notes" / "scripts" / "line_parts_cost.py")(["--quick"])
    assert found["ratio"] > 0 and all(len(v) == 1 for v in found["rates"].values())
