"""Faults of the command line, the output folder and the run: exit codes and one-line
messages; interrupts that end a run cleanly; run folders that never mix two runs.

Case-file faults (fields, values, plausibility) are in test_case.py."""
from __future__ import annotations

import dataclasses
import os
import signal
import subprocess
import sys

import pytest

from conftest import ROOT, STRAIGHT, horn_case
from pantoexu.cli import main

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


def _binary(tmp_path):
    p = tmp_path / "binary.toml"
    p.write_bytes(bytes(range(256)) * 4)
    return p


def _latin1(tmp_path):
    p = tmp_path / "latin1.toml"
    p.write_bytes(SHORT.read_bytes().replace(b"test case", "caf\u00e9 case".encode("latin-1")))
    return p


def _a_file(tmp_path):
    p = tmp_path / "a_file"
    p.write_text("not a folder")
    return p


# argv (with {case}, {tmp}, {file} filled in) and what the one line must name
OPTION_FAULTS = {
    "check a binary file": (["check", "{binary}"], "UTF-8"),
    "run a binary file": (["run", "{binary}", "--out", "{tmp}/o"], "UTF-8"),
    "sweep a binary file": (["sweep", "{binary}", "--out", "{tmp}/o"], "UTF-8"),
    "check a Latin-1 file": (["check", "{latin1}"], "byte 0xe9"),
    "check a folder": (["check", "{tmp}"], "is a folder"),
    "run a folder": (["run", "{tmp}", "--out", "{tmp}/o"], "is a folder"),
    "sweep a folder": (["sweep", "{tmp}", "--out", "{tmp}/o"], "is a folder"),
    "statics a folder": (["statics", "{tmp}", "--out", "{tmp}/o"], "is a folder"),
    "run --out an existing file": (["run", "{case}", "--out", "{file}"], "--out"),
    "statics --out an existing file": (["statics", "{case}", "--out", "{file}"], "--out"),
    "sweep --out an existing file": (["sweep", "{case}", "--out", "{file}"], "--out"),
    "report --out an existing file": (["report", "{tmp}", "--out", "{file}"], "--out"),
    "run --out under a file": (["run", "{case}", "--out", "{file}/run"], "is a file, so no folder"),
    "run --out where nothing can be written": (["run", "{case}", "--out", "/proc/pantoexu-out"], "cannot be written"),
    "render --out under a file": (["render", "{case}", "--out", "{file}/img.png"], "is a file, not a folder"),
    "bench --json under a file": (["bench", "--spans", "5", "--json", "{file}/b.json"], "--json"),
    "run --dt 0.05": (["run", "{case}", "--out", "{tmp}/o", "--dt", "0.05"], "run.dt_s"),
    "sweep --dt 0.05": (["sweep", "{case}", "--out", "{tmp}/o", "--dt", "0.05"], "run.dt_s"),
    "tune --dt 0.05": (["tune", "{case}", "--mean-force", "157.3", "--dt", "0.05"], "run.dt_s"),
    "run --dt 1e-7": (["run", "{case}", "--out", "{tmp}/o", "--dt", "1e-7"], "allowed: 1e-05-0.01"),
    "sweep --dt 1e-7": (["sweep", "{case}", "--out", "{tmp}/o", "--dt", "1e-7"], "allowed: 1e-05-0.01"),
    "tune --dt 1e-7": (["tune", "{case}", "--mean-force", "157.3", "--dt", "1e-7"], "allowed: 1e-05-0.01"),
    "run --uplift 1e7": (["run", "{case}", "--out", "{tmp}/o", "--uplift", "1e7"], "pantograph.static_force_N"),
    "run --dt not a number": (["run", "{case}", "--out", "{tmp}/o", "--dt", "fast"], "--dt"),
    "run without --out": (["run", "{case}"], "--out"),
    "sweep --jobs 0": (["sweep", "{case}", "--out", "{tmp}/o", "--jobs", "0"], "--jobs"),
    "sweep --vary an unknown field's path": (["sweep", "{case}", "--out", "{tmp}/o", "--vary", "run.speed_kmh.x", "1"],
                                             "run.speed_kmh.x"),
    "sweep --vary a bad value": (["sweep", "{case}", "--out", "{tmp}/o", "--vary", "run.speed_kmh", "-5"],
                                 "run.speed_kmh"),
    "bench --spans 2": (["bench", "--spans", "2"], "--spans 2"),
    "run --dynamic-spans with the reference": (["run", "{case}", "--out", "{tmp}/o", "--solver", "cosim",
                                                "--dynamic-spans", "2", "3"], "--dynamic-spans"),
    "unknown command": (["simulate", "{case}"], "invalid choice"),
}


@pytest.mark.parametrize("fault", sorted(OPTION_FAULTS))
def test_an_input_fault_is_one_line_exit_2_before_anything_runs(fault, tmp_path, capsys):
    argv, says = OPTION_FAULTS[fault]
    names = {"case": str(SHORT), "tmp": str(tmp_path), "binary": str(_binary(tmp_path)),
             "latin1": str(_latin1(tmp_path)), "file": str(_a_file(tmp_path))}
    argv = [a.format(**names) for a in argv]
    try:
        rc = main(argv)
    except SystemExit as e:  # argparse's own errors
        rc = e.code
    captured = capsys.readouterr()
    err = captured.err.strip()
    assert rc == 2, err
    assert "\n" not in err and err.startswith("error:"), err
    assert says in err, err
    assert "Traceback" not in err
    assert not list(tmp_path.glob("**/summary.json")) and not list(tmp_path.glob("**/statics.json"))


def test_a_run_that_leaves_the_wire_is_one_line_exit_3_saying_when_and_where(tmp_path, capsys):
    path = horn_case(tmp_path)
    assert main(["check", str(path)]) == 0
    capsys.readouterr()
    assert main(["run", str(path), "--out", str(tmp_path / "run")]) == 3
    err = capsys.readouterr().err.strip().splitlines()[-1]
    assert err.startswith("error: simulation failed: dewirement at t = "), err
    assert " s = " in err and "beyond the strip end" in err
    assert not (tmp_path / "run" / "summary.json").exists()


def test_a_failed_run_leaves_no_file_of_the_runs_the_folder_held_before(tmp_path):
    """The folder held a complete run; a new run that dewires fails as a SimulationError
    in one line, and none of the old run's files are left beside the new run's (the
    user's own files stay)."""
    from pantoexu import load_case
    from pantoexu.errors import SimulationError
    from pantoexu.runner import run_case

    out = tmp_path / "run"
    out.mkdir()
    for name in ("summary.json", "contact_force.csv", "contact_force.png", "windows.json", "snapshots.npz"):
        (out / name).write_text("an earlier run's")
    (out / "my_notes.txt").write_text("the user's own")
    with pytest.raises(SimulationError) as e:
        run_case(load_case(horn_case(tmp_path)), out)
    assert "\n" not in str(e.value) and str(e.value).startswith("dewirement at t = ")
    assert sorted(p.name for p in out.iterdir()) == ["case.toml", "my_notes.txt", "statics.json"]
    assert (out / "case.toml").read_text() != "an earlier run's"


def test_a_case_built_in_code_is_checked_as_a_case_file_would_be():
    """initialise re-checks a Case changed in code: a negative or zero speed, or a tension
    no wire has, is the case file's one-line error, not a failure deep in the model; a
    dewirement at t = 0 (a static force past the checks, set on the state) is a
    SimulationError that says when and where."""
    from pantoexu import CaseError, initialise, load_case, simulate
    from pantoexu.errors import SimulationError

    case = load_case(SHORT)
    for run, field in ((dataclasses.replace(case.run, speed_kmh=-300.0), "run.speed_kmh"),
                       (dataclasses.replace(case.run, speed_kmh=0.0), "run.speed_kmh")):
        with pytest.raises(CaseError, match=f"field '{field}'"):
            initialise(dataclasses.replace(case, run=run))
    wire = dataclasses.replace(case.catenary.contact_wire, tension_N=100.0)
    with pytest.raises(CaseError, match="'catenary.contact_wire.tension_N' = 100: must be >= 2000"):
        initialise(dataclasses.replace(case, catenary=dataclasses.replace(case.catenary, contact_wire=wire)))
    state = initialise(case)
    pushed = dataclasses.replace(case, pantographs=(dataclasses.replace(case.pantograph, static_force_N=1e7),))
    with pytest.raises(SimulationError, match=r"^dewirement at t = 0.0000 s, s = [0-9.]+ m: ") as e:
        simulate(dataclasses.replace(state, case=pushed))
    assert "\n" not in str(e.value)


def _run_and_signal(argv, sig, tmp_path):
    """Start `pantoexu argv` and send it `sig` once the solver reports progress; its exit
    code and standard error."""
    env = dict(os.environ, PYTHONUNBUFFERED="1")
    proc = subprocess.Popen([sys.executable, "-m", "pantoexu.cli", *argv], stderr=subprocess.PIPE, text=True,
                            cwd=tmp_path, env=env,
                            preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    lines = []
    for line in proc.stderr:
        lines.append(line)
        if line.lstrip().startswith("t = "):  # the solver's progress: it is running
            proc.send_signal(sig)
            break
    lines += proc.stderr.readlines()
    return proc.wait(60), "".join(lines)


@pytest.mark.slow
@pytest.mark.parametrize("sig, code", [(signal.SIGINT, 130), (signal.SIGTERM, 143)])
def test_an_interrupted_run_says_when_exits_128_plus_the_signal_and_leaves_no_summary(sig, code, tmp_path):
    out = tmp_path / "run"
    rc, err = _run_and_signal(["run", str(STRAIGHT), "--out", str(out), "--dynamic-spans", "2", "3"], sig, tmp_path)
    last = err.strip().splitlines()[-1]
    assert rc == code, err
    assert last.startswith("interrupted at t = ") and "s = " in last, err
    assert "simulation failed" not in err and "Traceback" not in err
    assert not (out / "summary.json").exists() and not (out / "contact_force.csv").exists()


def test_the_command_module_runs_as_a_script():
    """python -m pantoexu.cli (what the interrupt test starts) is the pantoexu command."""
    rc = subprocess.run([sys.executable, "-m", "pantoexu.cli", "check", str(SHORT)], capture_output=True, text=True)
    assert rc.returncode == 0 and "valid case 'short_straight'" in rc.stdout
