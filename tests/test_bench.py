"""The speed benchmark command runs and reports its rows (timings are not asserted)."""
import json

import pytest

from pantoexu.bench import case_with_spans
from pantoexu.case import load_case
from pantoexu.cli import main
from pantoexu.layout import build_layout
from pantoexu.track import Track
from conftest import CASES


def test_case_with_spans_puts_the_curved_variant_on_the_curve():
    base = load_case(CASES / "curve_insertion" / "r4000.toml")
    case = case_with_spans(base, 5, curved=True)
    tr = Track.from_spec(case.track)
    lay = build_layout(case, tr)
    assert lay.n_spans == 5
    assert abs(tr.curvature(lay.pole_s_m[0]) - 1 / 4000) < 1e-9


def test_bench_json(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "--spans", "3", "--steps", "15", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["case"] for r in rows] == ["straight", "r4000"]
    assert set(rows[0]) == {"case", "spans", "dofs", "dt_s", "steps_per_s", "realtime_factor",
                            "limit_steps_per_s", "ratio", "floor_steps_per_s", "ratio_to_floor", "spread"}
    for r in rows:
        assert r["ratio"] > 0 and abs(r["realtime_factor"] - r["steps_per_s"] * r["dt_s"]) < 1e-12
    assert "ratio" in capsys.readouterr().out


def test_bench_runs_at_another_time_step(tmp_path):
    out = tmp_path / "bench.json"
    assert main(["bench", "--spans", "3", "--steps", "15", "--dt", "0.00125", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["dt_s"] for r in rows] == [0.00125, 0.00125]
    for r in rows:
        assert abs(r["realtime_factor"] - r["steps_per_s"] * 0.00125) < 1e-12


def test_bench_rejects_a_bad_time_step(capsys):
    with pytest.raises(SystemExit) as e:
        main(["bench", "--spans", "3", "--dt", "0"])
    assert e.value.code == 2
    assert "--dt must be > 0, got '0'" in capsys.readouterr().err


def test_bench_rejects_too_few_spans(capsys):
    assert main(["bench", "--spans", "2"]) == 2
    assert "--spans 2: a bench catenary has at least 3 spans" in capsys.readouterr().err


def test_bench_window_rows(tmp_path):
    """--dynamic-spans adds a row per case for the moving window, with its own limit and
    the ratio against the whole line's limit."""
    out = tmp_path / "bench.json"
    assert main(["bench", "--spans", "6", "--steps", "15", "--dynamic-spans", "1", "1", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["case"] for r in rows] == ["straight", "straight window 1,1", "r4000", "r4000 window 1,1"]
    whole, window = rows[0], rows[1]
    assert window["dofs"] < whole["dofs"]
    assert abs(window["ratio_to_whole_line_limit"] - whole["limit_steps_per_s"] / window["steps_per_s"]) < 1e-9


def test_bench_repeat_takes_medians(monkeypatch, capsys):
    """--repeat N reports the medians of N alternated measurements (here stand-ins), and
    as the ratio the median of the pairs' ratios (9, 1.2 and 4 here), not the ratio of
    the medians (3)."""
    from pantoexu import bench

    calls = []
    mono = iter([100.0, 500.0, 300.0] * 2)
    limit = iter([900.0, 600.0, 1200.0] * 2)
    monkeypatch.setattr(bench, "monolithic_steps_per_s", lambda state, steps: (calls.append("m") or next(mono), 42))
    monkeypatch.setattr(bench, "limit_steps_per_s", lambda state, steps: calls.append("l") or next(limit))
    monkeypatch.setattr(bench, "floor_steps_per_s", lambda state, steps: (calls.append("f") or 2000.0, 16))
    rows = bench.bench(spans=(3,), steps=10, repeat=3)
    assert calls == ["m", "l", "f"] * 6  # alternated, three of each per row
    for r in rows:
        assert (r["steps_per_s"], r["limit_steps_per_s"], r["ratio"], r["dofs"]) == (300.0, 900.0, 4.0, 42)
        assert r["ratio_to_floor"] == 2000.0 / 300.0 and r["spread"] == 4.0  # 500 / 100 - 1
    assert "spread by 400 %" in capsys.readouterr().out  # the stand-ins' spread is flagged
    with pytest.raises(SystemExit) as e:
        main(["bench", "--spans", "3", "--repeat", "0"])
    assert e.value.code == 2
    assert "--repeat must be >= 1, got '0'" in capsys.readouterr().err


def test_the_bench_cases_shipped_with_the_package_are_the_bundled_cases():
    from pantoexu.benchmarks import BENCH_CASES

    for name in ("straight", "r4000"):
        assert (BENCH_CASES / f"{name}.toml").read_bytes() == (CASES / "curve_insertion" / f"{name}.toml").read_bytes()


@pytest.mark.slow
def test_bench_runs_from_a_plain_install_outside_the_checkout(tmp_path):
    """`pip install .` puts the bench's cases in the package: from a folder that is not the
    checkout, with the package installed into a folder of its own, the bench runs."""
    import subprocess
    import sys

    from conftest import ROOT

    target = tmp_path / "site"
    subprocess.run([sys.executable, "-m", "pip", "install", "--quiet", "--no-deps",
                    "--target", str(target), str(ROOT)], check=True, capture_output=True)
    work = tmp_path / "elsewhere"
    work.mkdir()
    env = {"PATH": "/usr/bin:/bin", "PYTHONPATH": str(target), "HOME": str(tmp_path)}
    done = subprocess.run([sys.executable, "-c", "import pantoexu, sys; print(pantoexu.__file__); "
                           "from pantoexu.cli import main; sys.exit(main(['bench', '--spans', '3', '--steps', '5']))"],
                          cwd=work, env=env, capture_output=True, text=True)
    assert done.returncode == 0, done.stderr[-2000:]
    assert done.stdout.splitlines()[0].startswith(str(target))
    assert "r4000" in done.stdout


@pytest.mark.slow
def test_bench_train_rows(tmp_path):
    """With --pantographs the window rows get a train's row each, measured against the
    one-pantograph window; without the window it is a usage error."""
    out = tmp_path / "bench.json"
    assert main(["bench", "--spans", "5", "--steps", "15", "--dynamic-spans", "0", "0", "--pantographs", "2",
                 "--spacing", "20", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())["rows"]
    trains = [r for r in rows if r.get("pantographs") == 2]
    assert len(trains) == 2 and all(r["ratio_to_one_pantograph"] > 0 and "x2 at 20 m" in r["case"] for r in trains)
    assert main(["bench", "--spans", "3", "--pantographs", "2"]) == 2


def test_bench_strip_rows(tmp_path):
    """With --strips 2 each whole-line row gets the two-strip head's, with its cost per
    step against the one-strip head's."""
    out = tmp_path / "bench.json"
    assert main(["bench", "--spans", "3", "--steps", "15", "--strips", "2", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["case"] for r in rows] == ["straight", "straight 2 strips", "r4000", "r4000 2 strips"]
    assert all(r["ratio_to_one_strip"] > 0 and r["dofs"] == rows[0]["dofs"] + 3 for r in rows[1:2])


def test_bench_stitched_rows(tmp_path):
    """With --stitch the straight case is measured stitched too, against its own limit and
    floor (more DOFs: the stitch wires' nodes)."""
    out = tmp_path / "bench.json"
    assert main(["bench", "--spans", "4", "--steps", "15", "--stitch", "--json", str(out)]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert [r["case"] for r in rows] == ["straight", "r4000", "straight stitched"]
    assert rows[2]["dofs"] > rows[0]["dofs"] and rows[2]["ratio"] > 0 and rows[2]["ratio_to_floor"] > 0


def test_the_floor_loop_integrates_as_the_limit_loop():
    """The floor (band Cholesky along the line, the step compiled) and the limit (splu)
    integrate the same catenary: the same displacement after 200 steps to 1e-9 relative
    (measured 6e-11 straight, 1.8e-10 on the curve at 22 spans); the band is narrow."""
    import numpy as np

    from pantoexu import initialise, load_case
    from pantoexu.bench import CASES
    from pantoexu.reference_loops import floor_steps_per_s, limit_steps_per_s

    for name, curved in (("straight", False), ("r4000", True)):
        state = initialise(case_with_spans(load_case(CASES / f"{name}.toml"), 5, curved))
        a, b = {}, {}
        limit_steps_per_s(state, 200, a)
        _, kd = floor_steps_per_s(state, 200, b)
        assert kd <= 20
        assert np.abs(a["u"] - b["u"]).max() <= 1e-9 * np.abs(a["u"]).max()
