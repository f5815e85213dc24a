"""pantoexu approve: the criteria as data, the verdict, the study on the sweep machinery
and its dossier (checked in a headless browser where chromium is installed; CI installs
it and sets PANTOEXU_REQUIRE_BROWSER=1)."""
import json
import os
import shutil
import subprocess

import pytest

from conftest import ROOT

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


def test_the_criteria_table_reads_and_cites_every_row():
    from pantoexu.approval.criteria import criteria_for, criteria_table, systems

    rows = criteria_table()
    assert systems() == ("AC",) and len(rows) >= 8
    assert all(c.source and c.note for c in rows)
    upper = next(c for c in rows if c.name == "mean force, upper")
    assert upper.limit_at(300.0, 150.0, 0.16) == pytest.approx(157.3)
    sigma = next(c for c in rows if c.name == "standard deviation")
    assert sigma.limit_at(300.0, 150.0, 0.16) == pytest.approx(45.0)
    assert {c.name for c in criteria_for("AC", 180.0)} < {c.name for c in criteria_for("AC", 250.0)}


def summary(mean, std, fmax, loss=0.0, uplift=0.05, pantographs=1):
    p = {"contact_force_N": {"mean": mean, "std": std, "max": fmax, "stat_max": mean + 3 * std,
                             "stat_min": mean - 3 * std},
         "contact_loss_percent": loss, "steady_arm_uplift_m": [{"pole_s_m": 660.0, "uplift_m": uplift}]}
    return {"pantographs": [p] * pantographs}


def test_the_verdict_takes_the_worst_run_and_the_highest_passing_speed():
    from pantoexu.approval.verdict import StudyRun, verdict

    runs = [StudyRun(250.0, "1 pantograph", "a", "ok", summary(120.0, 25.0, 200.0)),
            StudyRun(250.0, "1 pantograph", "b", "ok", summary(121.0, 30.0, 210.0)),  # a tolerance sample
            StudyRun(300.0, "1 pantograph", "c", "ok", summary(150.0, 40.0, 260.0)),
            StudyRun(320.0, "1 pantograph", "d", "ok", summary(160.0, 52.0, 330.0))]
    v = verdict(runs, "AC", 0.16)
    assert v["max_speed_kmh"] == 300.0
    at250 = v["speeds"][0]
    sigma = next(c for c in at250["criteria"] if c["name"] == "standard deviation")
    assert sigma["value"] == 30.0 and sigma["spread"] == [25.0, 30.0] and sigma["runs"] == 2
    assert sigma["limit"] == pytest.approx(0.3 * 121.0) and sigma["margin"] == pytest.approx(0.3 * 121.0 - 30.0)
    assert "from 320 km/h (1 pantograph): standard deviation 52 against the limit 48" in v["answer"]
    assert v["max_speed_by_arrangement_kmh"] == {"1 pantograph": 300.0}
    failed = verdict(runs[:2] + [StudyRun(300.0, "1 pantograph", "e", "failed", None, "dewirement at t = 1 s")],
                     "AC", 0.16)
    assert failed["max_speed_kmh"] == 250.0 and "dewirement" in failed["answer"]


@pytest.mark.parametrize("args, says", [
    (["--speeds", "320:200:20"], "an increasing range"),
    (["--speeds", "fast"], "FROM:TO:STEP"),
    (["--speeds", "250", "--system", "DC"], "the criteria table has AC only"),
    (["--speeds", "500"], "'run.speed_kmh'"),
    (["--speeds", "250", "--pantographs", "2", "--spacing", "400"], "pantographs.1.offset_m"),
    (["--speeds", "250", "--seeds", "3"], "need a wind"),
    (["--speeds", "250", "--samples", "4"], "give the tolerances to sample"),
])
def test_bad_studies_are_one_line_exit_2(tmp_path, capsys, args, says):
    from pantoexu.cli import main

    assert main(["approve", str(SHORT), "--out", str(tmp_path / "out")] + args) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and says in err, err
    assert not (tmp_path / "out" / "runs").exists()


def test_the_plan_prints_the_jobs_and_their_time_and_runs_nothing(tmp_path, capsys):
    from pantoexu.cli import main

    assert main(["approve", str(SHORT), "--speeds", "250:300:50", "--pantographs", "1", "2", "--spacing", "40",
                 "--out", str(tmp_path / "out"), "--whole-line", "--plan"]) == 0
    out = capsys.readouterr().out
    assert out.count("km/h") >= 4 and "4 run(s)" in out and "nothing run" in out
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def study(tmp_path_factory):
    from pantoexu.cli import main

    out = tmp_path_factory.mktemp("approve") / "study"
    assert main(["approve", str(SHORT), "--speeds", "250:300:50", "--pantographs", "1", "2", "--spacing", "40",
                 "--out", str(out), "--whole-line"]) == 0
    return out


@pytest.mark.slow
def test_a_study_writes_its_verdict_and_dossier_and_resumes(study, capsys):
    from pantoexu.cli import main

    v = json.loads((study / "verdict.json").read_text())
    assert v["complete"] and v["jobs"] == 4 and len(v["speeds"]) == 4
    assert {e["arrangement"] for e in v["speeds"]} == {"1 pantograph", "2 pantographs 40 m apart"}
    two = next(e for e in v["speeds"] if e["arrangement"].startswith("2"))
    assert {c["pantograph"] for c in two["criteria"]} == {"leading", "trailing"}
    # the short case presses 169 N: above the TSI curve at 250 km/h (130.6 N)
    assert v["max_speed_kmh"] is None and "mean force, upper" in v["answer"]
    assert v["answer"].startswith("fails at the lowest speed studied, 250 km/h (1 pantograph: none; 2 pantographs")
    page = (study / "report.html").read_text()
    assert page.count("data:image/png;base64,") >= 4 and "http://" not in page and "https://" not in page
    assert "What was not verified" in page and "pantoexu approve" in page
    assert main(["approve", str(SHORT), "--speeds", "250:300:50", "--pantographs", "1", "2", "--spacing", "40",
                 "--out", str(study), "--whole-line"]) == 0
    results = json.loads((study / "runs" / "sweep_results.json").read_text())
    assert results["resumed"] == 4  # nothing run again


def chromium() -> str | None:
    return shutil.which("chromium") or shutil.which("chromium-browser") or shutil.which("google-chrome")


@pytest.mark.slow
def test_the_dossier_loads_in_a_headless_browser(study, tmp_path):
    """No script error, every image decodes (the page's own check, read from the DOM
    after load), and a screenshot is kept beside the dossier."""
    browser = chromium()
    if browser is None:
        if os.environ.get("PANTOEXU_REQUIRE_BROWSER"):
            pytest.fail("PANTOEXU_REQUIRE_BROWSER is set but no chromium is installed")
        pytest.skip("no chromium here (CI installs it)")
    flags = ["--headless", "--no-sandbox", "--disable-gpu", "--virtual-time-budget=5000"]
    page = (study / "report.html").as_uri()
    dom = subprocess.run([browser, *flags, "--dump-dom", page], capture_output=True, text=True, timeout=120).stdout
    assert 'data-page-errors="none"' in dom, dom[:2000]
    shot = study / "report_screenshot.png"
    subprocess.run([browser, *flags, "--window-size=1200,1600", f"--screenshot={shot}", page], capture_output=True,
                   timeout=120)
    assert shot.stat().st_size > 20_000


@pytest.mark.slow
def test_tolerance_samples_are_judged_at_their_worst_with_their_spread(tmp_path):
    from pantoexu.cli import main

    out = tmp_path / "tol"
    assert main(["approve", str(SHORT), "--speeds", "300", "--out", str(out), "--whole-line",
                 "--tolerance", "dropper_length", "normal", "0", "5", "--samples", "2"]) == 0
    v = json.loads((out / "verdict.json").read_text())
    sigma = next(c for c in v["speeds"][0]["criteria"] if c["name"] == "standard deviation")
    assert sigma["runs"] == 3 and sigma["spread"][0] < sigma["spread"][1]  # the nominal line and two samples
    assert sigma["spread"][0] <= sigma["value"] <= sigma["spread"][1]  # the worst run's, by its margin
    assert sigma["margin"] == pytest.approx(sigma["limit"] - sigma["value"])
    assert "Spread over the tolerance samples" in (out / "report.html").read_text()
