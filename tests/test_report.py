"""`pantoexu report` gathers run directories (synthetic runs: no simulation needed)."""
import json

import numpy as np

from pantoexu.cli import main
from pantoexu.results import write_run
from test_results import _run


def test_report_table_and_figures(tmp_path, capsys):
    dirs = []
    for k, amp in enumerate((10.0, 40.0)):
        d = tmp_path / f"run{k}"
        t = np.arange(4000) * 1e-3
        write_run(_run(150 + amp * np.sin(2 * np.pi * 2.5 * t)), d, windows=[("second", (120.0, 180.0))])
        (d / "statics.json").write_text(json.dumps({"poles": [
            {"s_m": 55.0, "stagger_m": 0.2, "f_lat_N": 320.0, "f_z_N": 66.0, "angle_deg": 11.6, "config": "push-off"}]}))
        dirs.append(str(d))
    out = tmp_path / "report"
    assert main(["report", *dirs, "--out", str(out)]) == 0
    md = (out / "report.md").read_text()
    for d in ("run0", "run1"):  # two runs of one case: told apart by their directories
        assert md.count(f"| synthetic ({d}) | exudyn | 100–200 |") == 1
        assert md.count(f"| synthetic ({d}) | exudyn | 120–180 (second) |") == 1
    for f in ("contact_force.png", "strip_plan.png", "supports.png"):
        assert (out / f).stat().st_size > 5000 and f in md


def test_report_rejects_an_unfinished_run(tmp_path, capsys):
    (tmp_path / "half").mkdir()
    assert main(["report", str(tmp_path / "half"), "--out", str(tmp_path / "r")]) == 2
    assert "no summary.json" in capsys.readouterr().err


def test_report_draws_each_wire_of_an_overlap(tmp_path):
    import dataclasses

    t = np.arange(4000) * 1e-3
    run = _run(150 + 10 * np.sin(2 * np.pi * 2.5 * t))
    share = np.clip((run.s - 130.0) / 40.0, 0.0, 1.0)  # hand-over from wire 0 to wire 1 over 130-170 m
    run = dataclasses.replace(run, wire_force=np.column_stack([run.force * (1 - share), run.force * share]))
    write_run(run, tmp_path / "run")
    header = (tmp_path / "run" / "contact_force.csv").read_text().splitlines()[0]
    assert header.endswith("wire0_force_raw_N,wire1_force_raw_N")
    assert main(["report", str(tmp_path / "run"), "--out", str(tmp_path / "report")]) == 0
    assert (tmp_path / "report" / "wire_forces.png").stat().st_size > 5000
    assert "wire_forces.png" in (tmp_path / "report" / "report.md").read_text()


def test_a_trains_figures_name_every_pantograph_and_mark_who_breaks_a_limit(tmp_path):
    """Two pantographs, the trailing one breaking sigma <= 0.3 F_m: the titles give both
    and mark the trailing one; the report's legend names both."""
    import dataclasses

    from pantoexu.plots import pantograph_statistics_text
    from pantoexu.results import statistics

    t = np.arange(4000) * 1e-3
    lead = _run(150 + 10 * np.sin(2 * np.pi * 2.5 * t))
    trail = dataclasses.replace(_run(150 + 80 * np.sin(2 * np.pi * 2.5 * t)), offset_m=40.0)
    trail = dataclasses.replace(trail, s=trail.s - 40.0)
    run = dataclasses.replace(lead, followers=(trail,))
    text = pantograph_statistics_text(statistics(run, (100.0, 160.0)))
    assert text.startswith("#0 sigma 7.1 N") and "#1 sigma 57.1 N" in text  # about 10 / sqrt 2 and 80 / sqrt 2
    assert text.count("BREAKS") == 1 and text.index("BREAKS") > text.index("#1")
    write_run(run, tmp_path / "train")
    assert main(["report", str(tmp_path / "train"), "--out", str(tmp_path / "r")]) == 0
    md = (tmp_path / "r" / "report.md").read_text()
    assert "pantograph 0 (leading)" in md and "pantograph 1 (+40 m)" in md and "**σ > 0.3 F_m**" in md
