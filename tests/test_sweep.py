"""`pantoexu sweep`: case files times parameter variations, run in parallel processes."""
import csv
import json
import tomllib
from pathlib import Path

import pytest

from conftest import CASES, horn_case
from pantoexu.case import CaseError, load_case, parse_case
from pantoexu.cli import main
from pantoexu.output import toml_text
from pantoexu.summary import Summary
from pantoexu.sweep import Variation, parse_value, plan_sweep

DATA = Path(__file__).parent / "data"
SHORT = DATA / "short_straight.toml"


@pytest.mark.parametrize("path", sorted(CASES.glob("*/*.toml")) + sorted(DATA.glob("*.toml")), ids=lambda p: p.stem)
def test_toml_text_writes_every_case_back_as_it_was_read(path):
    data = tomllib.loads(path.read_text())
    text = toml_text(data)
    assert tomllib.loads(text) == data
    assert parse_case(tomllib.loads(text), str(path)) == load_case(path)


def test_values_are_read_as_toml():
    assert parse_value("250") == 250 and isinstance(parse_value("250"), int)
    assert parse_value("2.2e4") == 22000.0
    assert parse_value("[1, 2]") == [1, 2]
    assert parse_value("inside") == "inside"


def test_the_plan_is_every_case_with_every_combination():
    jobs = plan_sweep([SHORT, DATA / "short_curve.toml"],
                      [Variation("run.speed_kmh", (250, 300.5)), Variation("catenary.contact_wire.tension_N", (20000,))])
    assert [j.name for j in jobs] == ["short_straight_speed_kmh250_tension_N20000",
                                      "short_straight_speed_kmh300.5_tension_N20000",
                                      "short_curve_speed_kmh250_tension_N20000",
                                      "short_curve_speed_kmh300.5_tension_N20000"]
    case = parse_case(jobs[1].data, jobs[1].case_file)
    assert case == jobs[1].case
    assert case.run.speed_kmh == 300.5 and case.catenary.contact_wire.tension_N == 20000.0
    assert load_case(SHORT).run.speed_kmh == 300.0  # the case file itself is not changed
    odd = plan_sweep([SHORT], [Variation("description", ("a/b c",))])
    assert odd[0].name == "short_straight_description-a_b_c"  # a file name, not a path
    nested = plan_sweep([SHORT], [Variation("track.segments.0.length_m", (230.0,))])
    assert parse_case(nested[0].data).track.segments[0].length_m == 230.0


@pytest.mark.parametrize("field,values,text", [
    ("run.speed_kmh", (250, 900), "field 'run.speed_kmh' = 900: must be <= 600"),
    ("run.speed_kmh", (250, "fast"), "field 'run.speed_kmh' = 'fast': expected a number"),
    ("run.sped_kmh", (200,), "field 'run.sped_kmh' = 200: unknown field"),
    ("track.segments.3.length_m", (200,), "track.segments has 1 table; an index 0..0"),
    ("track.segments.length_m", (200,), "'track.segments' is an array of tables: give an index"),
    ("track.segments.first.length_m", (200,), "an index 0..0"),
    ("track.segments.0", (200,), "'track.segments.0' is a table of an array: give one of its fields"),
    ("run", (5,), "field 'run' = 5: expected a table"),
    ("run.speed_kmh.x", (200,), "'run.speed_kmh' is a value, not a table"),
    ("run..speed_kmh", (200,), "a field's dotted path"),
])
def test_a_bad_variation_names_the_field_before_anything_runs(field, values, text):
    with pytest.raises(CaseError, match="short_straight.toml") as e:
        plan_sweep([SHORT], [Variation(field, values)])
    assert text in str(e.value)


def test_cli_refuses_bad_sweeps_with_status_2(tmp_path, capsys):
    out = tmp_path / "sw"
    assert main(["sweep", str(SHORT), "--out", str(out), "--vary", "run.speed_kmh", "900"]) == 2
    assert "run.speed_kmh' = 900" in capsys.readouterr().err
    assert main(["sweep", str(SHORT), "--out", str(out), "--vary", "run.speed_kmh"]) == 2
    assert "at least one value" in capsys.readouterr().err
    assert main(["sweep", str(SHORT), "--out", str(out), "--solver", "cosim", "--dynamic-spans", "2", "3"]) == 2
    assert main(["sweep", str(SHORT), "--out", str(out), "--dt", "0.001", "--vary", "run.dt_s", "0.002"]) == 2
    assert "--dt and --vary run.dt_s" in capsys.readouterr().err
    assert not out.exists()


def test_a_sweep_runs_each_job_as_pantoexu_run_would(tmp_path, capsys):
    """Two speeds of two cases in two processes, the second case's runs leaving the wire:
    the first case's agree bit for bit with runs of the varied case in this process; the
    failures are recorded, the sweep goes on and its status is 3."""
    from pantoexu import initialise, simulate, statistics

    out = tmp_path / "sw"
    out.mkdir()
    (out / "sweep_results.csv").write_text("stale")
    horn = horn_case(tmp_path)
    rc = main(["sweep", str(SHORT), str(horn), "--out", str(out), "--jobs", "2", "--vary", "run.speed_kmh", "250", "280"])
    assert rc == 3
    res = json.loads((out / "sweep_results.json").read_text())
    assert res["complete"] and res["jobs"] == res["finished"] == 4 and res["workers"] == 2
    rows = {r["name"]: r for r in res["rows"]}
    for v in (250, 280):
        assert rows[f"horn_speed_kmh{v}"]["status"] == "failed"
        assert "dewirement at t = " in rows[f"horn_speed_kmh{v}"]["message"]
    row = rows["short_straight_speed_kmh280"]
    assert row["status"] == "ok"
    run_dir = Path(row["dir"])
    case = load_case(run_dir / "case.toml")  # the varied case, as run
    assert case.run.speed_kmh == 280.0
    mine = statistics(simulate(initialise(case)))
    theirs = Summary.from_json(json.loads((run_dir / "summary.json").read_text()))
    assert mine.contact_force_N == theirs.contact_force_N
    assert mine.steady_arm_uplift_m == theirs.steady_arm_uplift_m
    assert res["simulated_time_s"] == pytest.approx(sum(r["summary"]["simulated_time_s"]
                                                       for r in res["rows"] if r["status"] == "ok"))
    with open(out / "sweep_results.csv", newline="") as fh:
        table = list(csv.DictReader(fh))
    assert sorted(r["status"] for r in table) == ["failed", "failed", "ok", "ok"]
    for r in table:
        if r["status"] == "ok":
            assert float(r["mean_N"]) == rows[r["name"]]["summary"]["contact_force_N"]["mean"]
        else:
            assert r["message"] == rows[r["name"]]["message"] and r["mean_N"] == ""
    md = (out / "report.md").read_text()
    assert "short_straight (short_straight_speed_kmh250)" in md
    assert "2 of 4 run(s) finished" in capsys.readouterr().out


def test_an_interrupted_sweep_stops_its_jobs_and_says_it_is_incomplete(tmp_path, monkeypatch):
    """Ctrl-C in the parent (raised here when the first job is reported): the other job
    is stopped at once, its directory has no summary.json, and sweep_results.json lists
    the planned jobs with "complete": false."""
    import multiprocessing

    from pantoexu import sweep

    def interrupt(row):
        raise KeyboardInterrupt
    monkeypatch.setattr(sweep, "_line", interrupt)
    jobs = plan_sweep([SHORT], [Variation("run.speed_kmh", (300, 100))])  # the 100 km/h job runs 3x longer
    out = tmp_path / "sw"
    with pytest.raises(KeyboardInterrupt):
        sweep.run_sweep(jobs, out, workers=2, progress=True)
    res = json.loads((out / "sweep_results.json").read_text())
    assert not res["complete"] and res["finished"] == 1 and res["planned"] == [j.name for j in jobs]
    assert [(r["name"], r["status"]) for r in res["rows"]] == [("short_straight_speed_kmh300", "ok"),
                                                               ("short_straight_speed_kmh100", "interrupted")]
    assert (out / "short_straight_speed_kmh300" / "summary.json").exists()
    assert not (out / "short_straight_speed_kmh100" / "summary.json").exists()
    assert not (out / "sweep_results.csv").exists()
    for child in multiprocessing.active_children():
        child.join(5.0)
    assert not multiprocessing.active_children()


def test_a_job_process_that_dies_without_its_row_is_recorded_as_lost(tmp_path):
    """A job's process that exits without sending its row (here os._exit(7)) gives an
    error row naming the exit code, and the process is reaped."""
    import os

    from pantoexu import sweep

    job = plan_sweep([SHORT], [])[0]
    receive, send = sweep._SPAWN.Pipe(duplex=False)
    proc = sweep._SPAWN.Process(target=os._exit, args=(7,))
    proc.start()
    send.close()
    row = sweep._receive(receive, proc, job, tmp_path)
    assert row["status"] == "error" and row["message"] == "worker process lost (exit code 7)"
    assert row["name"] == job.name and proc.exitcode == 7


def test_stopping_jobs_terminates_and_reaps_them():
    """_stop ends running job processes (SIGTERM) and reaps them, so none is left."""
    import multiprocessing
    import signal
    import time

    from pantoexu import sweep

    procs = [sweep._SPAWN.Process(target=time.sleep, args=(60,)) for _ in range(2)]
    for p in procs:
        p.start()
    t0 = time.monotonic()
    sweep._stop(procs)
    assert time.monotonic() - t0 < 5.0
    assert [p.exitcode for p in procs] == [-signal.SIGTERM] * 2
    assert not [p for p in multiprocessing.active_children() if p in procs]
