"""`pantoexu sweep`: case files times parameter variations, plans and tolerance samples,
run on Dask workers (a LocalCluster, or a scheduler and a worker started as separate
processes); resumed, interrupted, with a worker killed."""
import csv
import dataclasses
import json
import sys
import time
import tomllib
from pathlib import Path

import pytest

from conftest import CASES, case_files, horn_case
from pantoexu.case import CaseError, load_case, parse_case
from pantoexu.catenary.registration import support_of
from pantoexu.cli import main
from pantoexu.output import toml_text
from pantoexu.summary import Summary
from pantoexu.sweep import RunOptions, TolerancePlan, Variation, parse_value, plan_sweep, read_plan, run_sweep

DATA = Path(__file__).parent / "data"
SHORT = DATA / "short_straight.toml"


@pytest.mark.parametrize("path", case_files() + sorted(DATA.glob("*.toml")), ids=lambda p: p.stem)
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


@pytest.mark.slow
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
    for r in table:  # read by value: the varied field, and what each job ran with
        assert float(r["run.speed_kmh"]) == float(r["name"].split("kmh")[1])
        assert (r["solver"], r["dt_s"], r["dynamic_spans"]) == ("exudyn", "0.001", "whole line")
    md = (out / "report.md").read_text()
    assert "short_straight (short_straight_speed_kmh250) | 250 | exudyn" in md and "| run.speed_kmh |" in md
    assert (out / "statistics_vs_run.speed_kmh.png").stat().st_size > 5000 and "statistics_vs_run.speed_kmh.png" in md
    assert (out / "strip_plan.png").exists() and not (out / "sweep.png").exists()
    assert "2 of 4 run(s) finished" in capsys.readouterr().out


@pytest.mark.slow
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
        child.join(10.0)
    assert not multiprocessing.active_children()


def _short_jobs(speeds=(250, 300)):
    return plan_sweep([SHORT], [Variation("run.speed_kmh", speeds)])


WINDOW = RunOptions(dynamic_spans=(1, 1))


def test_a_job_run_by_other_code_is_another_job(monkeypatch):
    """The job's identity carries the package's code fingerprint: a sweep resumed after
    pantoexu's code changed runs its jobs again (a two-pantograph study once kept results
    of the code before trains entered the line one by one)."""
    from pantoexu import job

    first = job.job_identity(_short_jobs()[0], WINDOW)
    assert job.job_identity(_short_jobs()[0], WINDOW) == first and len(job.code_fingerprint()) == 64
    monkeypatch.setattr(job, "code_fingerprint", lambda: "another code")
    assert job.job_identity(_short_jobs()[0], WINDOW) != first


@pytest.mark.slow
def test_a_finished_job_is_not_run_again_and_a_changed_one_is(tmp_path):
    """The same sweep again runs nothing (rows "resumed"); a changed case (another
    uplift in the same folder name) and --force run again."""
    out = tmp_path / "sw"
    first = run_sweep(_short_jobs(), out, workers=2, options=WINDOW)
    assert [r["status"] for r in first["rows"]] == ["ok", "ok"] and first["resumed"] == 0
    stamp = (out / "short_straight_speed_kmh250" / "summary.json").stat().st_mtime_ns
    again = run_sweep(_short_jobs(), out, workers=2, options=WINDOW)
    assert again["resumed"] == 2 and all(r["resumed"] for r in again["rows"])
    assert (out / "short_straight_speed_kmh250" / "summary.json").stat().st_mtime_ns == stamp
    assert again["rows"][0]["summary"] == first["rows"][0]["summary"]
    changed = [dataclasses.replace(j, data=dict(j.data, pantograph=dict(j.data["pantograph"], static_force_N=150.0)))
               for j in _short_jobs()[:1]]
    res = run_sweep(changed, out, workers=1, options=WINDOW)
    assert res["resumed"] == 0
    forced = run_sweep(_short_jobs()[:1], out, workers=1, options=WINDOW, force=True)
    assert forced["resumed"] == 0 and forced["rows"][0]["status"] == "ok"


@pytest.mark.slow
def test_a_killed_worker_loses_only_its_job_which_runs_again(tmp_path):
    """SIGKILL to the worker while its job runs: the nanny starts a new worker, the job
    runs again there and its row says it was retried."""
    import os
    import signal
    import threading

    from pantoexu.cluster import connect

    client, cluster = connect(workers=1)
    try:
        pids = list(client.run(os.getpid).values())

        def kill_when_running():
            for _ in range(200):
                if any(client.processing().values()):
                    time.sleep(1.0)  # inside the run
                    os.kill(pids[0], signal.SIGKILL)
                    return
                time.sleep(0.05)
        killer = threading.Thread(target=kill_when_running)
        killer.start()
        res = run_sweep(_short_jobs((300,)), tmp_path / "sw", options=WINDOW, client=client)
        killer.join()
    finally:
        client.close()
        cluster.close()
    row = res["rows"][0]
    assert row["status"] == "ok" and row["retried"]
    assert (tmp_path / "sw" / row["name"] / "summary.json").exists()


@pytest.mark.slow
def test_a_sweep_on_a_scheduler_and_worker_started_apart(tmp_path, capsys):
    """`dask scheduler` and `dask worker ADDRESS --nthreads 1` as separate processes on
    localhost, the sweep through --scheduler: the files come back to the client."""
    import socket
    import subprocess

    with socket.socket() as sk:
        sk.bind(("127.0.0.1", 0))
        port = sk.getsockname()[1]
    address = f"tcp://127.0.0.1:{port}"
    dask = str(Path(sys.executable).parent / "dask")
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", str(port), "--no-dashboard"],
                              stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)]
    try:
        time.sleep(2.0)
        procs.append(subprocess.Popen([dask, "worker", address, "--nthreads", "1", "--no-dashboard"],
                                      stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
        out = tmp_path / "sw"
        rc = main(["sweep", str(SHORT), "--vary", "run.speed_kmh", "250", "300", "--dynamic-spans", "1", "1",
                   "--scheduler", address, "--out", str(out)])
    finally:
        for p in procs[::-1]:
            p.terminate()
            p.wait(10)
    assert rc == 0
    res = json.loads((out / "sweep_results.json").read_text())
    assert res["complete"] and [r["status"] for r in res["rows"]] == ["ok", "ok"] and res["workers"] == 1
    assert (out / "short_straight_speed_kmh300" / "contact_force.csv").exists()
    assert f"on the cluster at {address}" in capsys.readouterr().err


@pytest.mark.slow
def test_an_unreachable_scheduler_is_one_line_exit_2(tmp_path, capsys):
    assert main(["sweep", str(SHORT), "--scheduler", "tcp://127.0.0.1:9", "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 2 and "--scheduler tcp://127.0.0.1:9: no Dask scheduler answered" in err[-1]


# ------------------------------------------------------------------ plans and tolerances

def test_a_plan_file_lists_its_variants(tmp_path):
    plan = tmp_path / "plan.toml"
    plan.write_text('[[variant]]\nname = "slow"\n"run.speed_kmh" = 200\n\n'
                    '[[variant]]\n"catenary.droppers.EA_N" = 1.5e5\n"run.speed_kmh" = 250\n')
    jobs = plan_sweep([SHORT], [Variation("contact.stiffness_N_per_m", (1e5, 2e5))], variants=read_plan(plan))
    assert [j.name for j in jobs] == ["short_straight_slow_speed_kmh200_stiffness_N_per_m100000",
                                      "short_straight_slow_speed_kmh200_stiffness_N_per_m200000",
                                      "short_straight_EA_N150000_speed_kmh250_stiffness_N_per_m100000",
                                      "short_straight_EA_N150000_speed_kmh250_stiffness_N_per_m200000"]
    assert jobs[2].case.catenary.droppers.EA_N == 1.5e5 and jobs[3].case.contact.stiffness_N_per_m == 2e5


@pytest.mark.parametrize("text, words", [
    ('[[variant]]\n"run.sped_kmh" = 200\n', "variant 0: unknown field"),
    ('[[variant]]\n"run.speed_kmh" = 2000\n', "variant 0: must be <= 600"),
    ('[[variant]]\nname = "x"\n', "variant.0"),
    ('speed = 3\n', "field 'variant' = '<missing>'"),
])
def test_a_bad_plan_is_one_line_exit_2(tmp_path, capsys, text, words):
    plan = tmp_path / "plan.toml"
    plan.write_text(text)
    assert main(["sweep", str(SHORT), "--plan", str(plan), "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]


@pytest.mark.parametrize("argv, words", [
    (["--tolerance", "dropper", "normal", "0", "5", "--samples", "2"], "unknown tolerance 'dropper'"),
    (["--tolerance", "stagger", "gauss", "0", "5", "--samples", "2"], "unknown distribution 'gauss'"),
    (["--tolerance", "stagger", "normal", "0", "-5", "--samples", "2"], "standard deviation must be > 0"),
    (["--tolerance", "stagger", "uniform", "5", "-5", "--samples", "2"], "low < high"),
    (["--tolerance", "stagger", "normal", "0", "x", "--samples", "2"], "give two numbers"),
    (["--tolerance", "stagger", "normal", "0", "5"], "--samples N"),
])
def test_a_bad_tolerance_is_one_line_exit_2(tmp_path, capsys, argv, words):
    assert main(["sweep", str(SHORT), "--out", str(tmp_path / "o")] + argv) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and words in err[0]


@pytest.mark.slow
def test_tolerance_samples_are_reproducible_and_recorded(tmp_path):
    """The same seed gives the same errors; each sample's case.toml holds them; the
    nominal line comes first; the tolerance report has the percentiles."""
    from pantoexu.tolerance import parse_tolerance

    tol = TolerancePlan((parse_tolerance("dropper_length", "normal", ["0", "5"]),
                         parse_tolerance("stagger", "uniform", ["-10", "10"])), samples=2, seed=7)
    jobs = plan_sweep([SHORT], [], tolerance=tol)
    again = plan_sweep([SHORT], [], tolerance=tol)
    assert [j.sample for j in jobs] == ["nominal", 0, 1]
    assert [j.name for j in jobs] == ["short_straight_nominal", "short_straight_sample000", "short_straight_sample001"]
    assert jobs[1].data == again[1].data and jobs[1].data != jobs[2].data
    errors = jobs[1].case.catenary.installation
    assert len(errors.dropper_length_errors_mm) == 36 and len(errors.stagger_errors_mm) == 3
    assert all(-10 <= e <= 10 for e in errors.stagger_errors_mm)
    res = run_sweep(jobs, tmp_path / "sw", workers=2, options=WINDOW)
    assert [r["status"] for r in res["rows"]] == ["ok"] * 3
    ran = load_case(tmp_path / "sw" / "short_straight_sample001" / "case.toml")
    assert ran.catenary.installation == jobs[2].case.catenary.installation
    md = (tmp_path / "sw" / "tolerance.md").read_text()
    assert "2 samples and the nominal line" in md and "| σ [N] |" in md
    with open(tmp_path / "sw" / "sweep_results.csv", newline="") as fh:
        assert [r["sample"] for r in csv.DictReader(fh)] == ["nominal", "0", "1"]


def test_the_bundled_plan_reads():
    """cases/hard_spot/support_plan.toml and support_band.toml (the support studies of
    notes/validation.md) plan: a rigid hinge, the default tube, springs; the tube's band."""
    jobs = plan_sweep([CASES / "curve_insertion" / "r4000.toml"], [],
                      variants=read_plan(CASES / "hard_spot" / "support_plan.toml"))
    arms = [support_of(j.case.catenary.steady_arm) for j in jobs]
    assert len(jobs) == 4 and arms[0] is None
    assert arms[1].stiffness_N_per_m[2] == pytest.approx(1.83e4, rel=1e-3)
    assert arms[2].stiffness_N_per_m == (18300.0, 3.34e7, 1e4)
    band = plan_sweep([CASES / "curve_insertion" / "r4000.toml"], [],
                      variants=read_plan(CASES / "hard_spot" / "support_band.toml"))
    vertical = [support_of(j.case.catenary.steady_arm).stiffness_N_per_m[2] for j in band]
    assert len(band) == 7 and vertical[0] < vertical[1] < vertical[2]