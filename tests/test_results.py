"""Window statistics, the zero-phase filter and the run directory (method.md 10)."""
import json

import numpy as np
import pytest

from pantoexu.cli import main
from pantoexu.passage import Run
from pantoexu.results import filtered_force, statistics, window_mask, write_run
from pantoexu.summary import Summary
from conftest import ROOT


def _run(force, dt=1e-3, v=83.333):
    t = np.arange(len(force)) * dt
    return Run("synthetic", "exudyn", v * 3.6, dt, 10, 150.0, (100.0, 200.0), 20.0, np.array([150.0]),
               t, t * v, np.asarray(force, float), np.sin(t), np.zeros((len(t), 1)),
               np.asarray(force, float)[:, None])


def test_statistics_of_a_known_signal():
    t = np.arange(4000) * 1e-3
    f = 150 + 30 * np.sin(2 * np.pi * 2.5 * t)  # 3 periods in the 1.2 s window; passes the filter
    s = statistics(_run(f))
    cf = s.contact_force_N
    assert cf.mean == pytest.approx(150.0, abs=0.5)
    assert cf.std == pytest.approx(30 / np.sqrt(2), rel=0.01)
    assert cf.max == pytest.approx(180.0, abs=0.2) and cf.amplitude == pytest.approx(60.0, abs=0.4)
    assert s.contact_loss_percent == 0.0
    assert s.limits.fmax_ok and s.limits.std_ok


def test_filter_is_zero_phase_and_removes_high_frequencies():
    t = np.arange(4000) * 1e-3
    low, high = np.sin(2 * np.pi * 3 * t), np.sin(2 * np.pi * 120 * t)
    ff = filtered_force(_run(low + high))
    mid = slice(500, 3500)
    assert np.abs(ff[mid] - low[mid]).max() < 0.01


def test_contact_loss_counts_raw_zeros():
    f = np.full(4000, 100.0)
    s_all = statistics(_run(f))
    f[1500:1600] = 0.0  # 100 of the 1200 samples in the window
    run = _run(f)
    s = statistics(run)
    assert s_all.contact_loss_percent == 0.0
    assert s.contact_loss_percent == pytest.approx(100 * 100 / window_mask(run).sum(), rel=1e-9)


def test_write_run_keys(tmp_path):
    t = np.arange(4000) * 1e-3
    summary = write_run(_run(150 + 10 * np.sin(t)), tmp_path)
    data = json.loads((tmp_path / "summary.json").read_text())
    assert data == json.loads(json.dumps(summary.to_json()))
    assert Summary.from_json(data) == summary
    assert set(data) == {"case", "solver", "speed_kmh", "dt_s", "dofs", "uplift_force_N", "window_m",
                         "contact_force_N", "contact_loss_percent", "steady_arm_uplift_m", "strip_sweep_m",
                         "limits", "simulated_time_s", "wall_time_s", "pantographs", "window_covered"}
    assert set(data["contact_force_N"]) == {"mean", "std", "max", "min", "amplitude", "stat_max", "stat_min"}
    assert set(data["limits"]) == {"fmax_N", "fmax_ok", "std_max_N", "std_ok"}
    header = (tmp_path / "contact_force.csv").read_text().splitlines()[0]
    assert header.startswith("t_s,s_m,force_raw_N,force_filtered_N,strip_lateral_m,arm_150m_dz_m")


def test_a_run_that_diverges_stops_with_a_message_that_says_when_and_where():
    """An uplift far beyond any real pantograph throws the wire up: the run stops with a
    SimulationError that says it ran away, when and where. (No case file can ask for it
    (test_case.py); here the state's case is changed past the checks, after the statics,
    which do not depend on the pantograph. A run fault through the command line: exit 3,
    test_faults.py.)"""
    import dataclasses

    from pantoexu import initialise, load_case, simulate
    from pantoexu.errors import SimulationError

    state = initialise(load_case(ROOT / "tests" / "data" / "short_straight.toml"))
    case = dataclasses.replace(state.case, pantographs=(dataclasses.replace(state.case.pantograph, static_force_N=5e4),))
    with pytest.raises(SimulationError, match=r"runaway displacement at t = [0-9.]+ s \(s = [0-9.]+ m\)"):
        simulate(dataclasses.replace(state, case=case))


def test_run_command_bad_option(capsys):
    with pytest.raises(SystemExit) as e:
        main(["run", "x.toml", "--out", "o", "--dt", "-1"])
    assert e.value.code == 2
    assert "--dt must be > 0" in capsys.readouterr().err


def test_a_run_over_part_of_its_window_is_marked_and_warned():
    """Window 100-200 m at 83.3 m/s: 4000 steps of 1 ms reach 333 m (covered); 2000 steps
    end at 167 m, so the statistics are of 100-167 m only: window_covered false, a warning
    naming the run's extent, and the key in summary.json."""
    import warnings

    from pantoexu.results import PartialWindowWarning

    f = 150 + 10 * np.sin(np.arange(4000) * 1e-2)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        assert statistics(_run(f)).window_covered is True
    with pytest.warns(PartialWindowWarning, match=r"covers only part of the window 100..200 m \(0.0..166.6 m\)"):
        part = statistics(_run(f[:2000]))
    assert part.window_covered is False and part.pantographs[0].window_covered is False
    assert part.to_json()["window_covered"] is False and Summary.from_json(part.to_json()) == part
