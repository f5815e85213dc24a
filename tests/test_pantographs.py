"""Trains with several raised pantographs: case files, the static start, both solvers, the
moving window and the outputs.

The short case (4 spans of 55 m, 300 km/h) with a second pantograph 40 m or 110 m behind.
The physics checks: the static start's balance of forces, causality (a pantograph cannot
feel the other's waves before they can have reached it: c - v ahead, c + v behind), the
co-simulation reference per pantograph with the one-pantograph tolerances, and the
moving window against the whole line.
"""
import json
import subprocess
import sys

import numpy as np
import pytest

from pantoexu import initialise, load_case, simulate, statistics
from pantoexu.case import CaseError, parse_case, read_case_data, vary, wave_speed_mps, with_pantograph_offsets
from pantoexu.catenary.assemble import assemble_wires
from pantoexu.passage import base_pose, quasi_static_contact, solver_inputs
from conftest import CASES, ROOT, assert_solvers_agree

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


@pytest.fixture(scope="module")
def short():
    return load_case(SHORT)


@pytest.fixture(scope="module")
def train_40(short):
    return initialise(with_pantograph_offsets(short, [0, 40]))


# ------------------------------------------------------------------ case files

def test_pantographs_table_reads_and_round_trips(short):
    data = read_case_data(SHORT)
    one = data.pop("pantograph")
    data["pantographs"] = [dict(one, offset_m=0.0), dict(one, offset_m=40.0, static_force_N=140.0)]
    case = parse_case(data, "train.toml")
    assert [p.offset_m for p in case.pantographs] == [0.0, 40.0]
    assert case.pantograph is case.pantographs[0] and case.pantographs[1].static_force_N == 140.0
    assert vary(case, {"pantographs.1.offset_m": 45}).pantographs[1].offset_m == 45.0
    from pantoexu.case import case_data
    assert parse_case(case_data(case), "train.toml") == case


@pytest.mark.parametrize("offsets, field, words", [
    ([0, -5], "pantographs.1.offset_m", "must be >= 0"),
    ([0, 40, 30], "pantographs.2.offset_m", "increase along the train"),
    ([0, 0.5], "pantographs.1.offset_m", "overlap"),
    ([10, 40], "pantographs.0.offset_m", "leading pantograph's offset is 0"),
    ([0, 230], "pantographs.1.offset_m", "the last one is then at -12 m"),
    ([0, 100], "pantographs.1.offset_m", "has not passed the window's end"),
])
def test_bad_offsets_name_the_field(short, offsets, field, words):
    with pytest.raises(CaseError) as e:
        with_pantograph_offsets(short, offsets)
    assert e.value.field == field and words in str(e.value)


def test_both_forms_in_one_file_is_an_error():
    data = read_case_data(SHORT)
    data["pantographs"] = [dict(data["pantograph"], offset_m=0.0)]
    with pytest.raises(CaseError, match="not both"):
        parse_case(data, "both.toml")


def test_command_line_offsets_fault_is_one_line_exit_2(tmp_path):
    p = subprocess.run([sys.executable, "-m", "pantoexu.cli", "run", str(SHORT), "--out", str(tmp_path / "o"),
                        "--pantograph-offsets", "0", "40", "30"], capture_output=True, text=True)
    assert p.returncode == 2 and len(p.stderr.strip().splitlines()) == 1
    assert "--pantograph-offsets 0 40 30" in p.stderr and "pantographs.2.offset_m" in p.stderr


# ------------------------------------------------------------------ the static start

def test_static_start_balances_the_support_reactions(train_40):
    """Every pantograph presses with F0 - k1 (z3 - z3_work), its head's height above the
    working height, and the supports (steady arms, messenger springs, anchors) lose exactly
    the pantographs' vertical push."""
    from pantoexu.passage import working_height_m

    st = train_40
    pants, pas = solver_inputs(st)
    start = quasi_static_contact(st, pants, pas, pas.start_m)
    assert start.taut.all()  # the balance below is that of the all-taut linear system
    for p, F, z3 in zip(pants, start.forces_N, start.z3s_m):
        assert F == pytest.approx(p.F0 - p.static_stiffness_N_per_m * (z3 - working_height_m(st, p, pas)), rel=1e-9)
    du = start.u - st.u
    K_supports = st.K - assemble_wires(st.case, st.mesh).K - st.droppers.stiffness(st.l0_m, np.ones(len(st.l0_m), bool))
    z = np.arange(st.mesh.n_dofs) % 6 == 2
    on_springs = -(K_supports @ du)[z & ~st.fixed].sum()  # springs and arms pull the wire back
    at_anchors = (st.K @ du)[z & st.fixed].sum()
    push = sum(float(F) * base_pose(st, p, pas.start_m - p.offset_m)[1][2, 2] for p, F in zip(pants, start.forces_N))
    assert on_springs + at_anchors == pytest.approx(-push, rel=1e-6)


# ------------------------------------------------------------------ causality

def test_each_pantograph_feels_the_other_only_once_its_waves_arrive(short):
    """A pantograph 110 m behind the leading one, more than a span: it enters the line at
    2 m when it gets there (pantoexu.entering), 1.32 s into the run. Until then the leading
    pantograph's force is a lone pantograph's from the same start, to round-off; after,
    within a few N (the trailing one's forward waves would need 110 m / (c - v) = 2.5 s,
    past the run's end; its static deflection is added whole only within a span of it, so
    the leading one gets no jolt; what remains are the model's fast couplings). The
    trailing one enters a wire the leading one has set moving: it differs from a lone
    pantograph from its start by tens of N at once."""
    offset = 110.0
    st = initialise(with_pantograph_offsets(vary(short, {"run.window_m": [30.0, 100.0]}), [0, offset]))
    train = simulate(st, dynamic_spans=None)
    lone = simulate(initialise(short), dynamic_spans=None)
    c, v = wave_speed_mps(short), train.speed_kmh / 3.6
    trailing = train.followers[0].force
    n = int(np.flatnonzero(np.isfinite(trailing))[0])  # its first step on the line
    assert train.followers[0].s[n] == pytest.approx(short.catenary.start_s_m + 2.0, abs=v * train.dt_s)
    assert train.t[-1] - train.t[n] < offset / (c - v)
    d_lead = np.abs(train.force - lone.force)
    d_trail = np.abs(trailing[n:] - lone.force[:len(trailing) - n])
    assert d_lead[:n].max() < 1e-6 and d_lead[n:n + 20].max() < 0.01
    assert d_trail[:20].max() > 20.0 and d_lead.max() < min(10.0, 0.05 * d_trail.max())


@pytest.fixture(scope="module")
def entering(short):
    """Three pantographs at 0, 15 and 70 m on the 4-span line (spans 55 m): the first two
    start together, the leading one at 17 m; the third enters the line at 2 m."""
    return initialise(with_pantograph_offsets(vary(short, {"run.window_m": [60.0, 120.0]}), [0, 15, 70]))


def test_a_long_train_enters_the_line_one_by_one(entering):
    """The pantograph more than a span behind enters at the case's start when it gets
    there; its record is NaN before; a window covering the whole line gives the whole
    line's run (the phases' handovers are exact); its statistics are those of its record
    on the line."""
    passage = solver_inputs(entering)[1]
    v = entering.case.run.speed_kmh / 3.6
    assert passage.start_m == pytest.approx(17.0) and passage.entry_steps[:2] == (0, 0)
    assert passage.entry_steps[2] == int(np.ceil((2.0 - (17.0 - 70.0)) / (v * passage.dt_s) - 1e-9))
    whole = simulate(entering, dynamic_spans=None, snapshot_every_s=0.2)
    snaps = whole.snapshots  # the phases' snapshots at the passage's times
    assert np.all(np.diff(snaps.t) > 0) and snaps.t[-1] > passage.entry_steps[2] * passage.dt_s
    assert np.allclose(snaps.s_m, passage.s_at(snaps.t))
    third = whole.followers[1]
    on = np.isfinite(third.force)
    # its record starts with the first step it takes on the line (as the reference's)
    assert not on[:passage.entry_steps[2] + 1].any() and on[passage.entry_steps[2] + 1:].all()
    assert 2.0 < third.s[on][0] <= 2.0 + 2 * v * passage.dt_s
    assert whole.info["entering"]["models"] == 2
    win = simulate(entering, dynamic_spans=(10, 10))
    for a, b in zip(whole.pantographs, win.pantographs):
        assert np.nanmax(np.abs(a.force - b.force)) < 1e-6
    stats = statistics(whole).pantographs[2]
    assert np.isfinite(stats.contact_force_N.std) and stats.window_covered


def test_one_model_refuses_a_train_that_enters_later(entering):
    from pantoexu.monolithic import MonolithicModel

    with pytest.raises(ValueError, match=r"pantographs \[2\] enter the line after the start"):
        MonolithicModel(entering)


def test_an_entering_train_writes_its_outputs(tmp_path):
    """`pantoexu run` on a train whose last pantograph enters later: summary.json with each
    pantograph's statistics, contact_force.csv with NaN before it is on the line."""
    from conftest import edited_case
    from pantoexu.cli import main

    path = edited_case(tmp_path, [(r"^window_m = .*$", "window_m = [60.0, 120.0]")], base=SHORT)
    out = tmp_path / "out"
    assert main(["run", str(path), "--out", str(out), "--pantograph-offsets", "0", "70", "--dynamic-spans", "1", "1"]) == 0
    d = json.loads((out / "summary.json").read_text())
    assert len(d["pantographs"]) == 2 and all(np.isfinite(p["contact_force_N"]["std"]) for p in d["pantographs"])
    lines = (out / "contact_force.csv").read_text().splitlines()
    assert "nan" in lines[2].lower() and "nan" not in lines[-1].lower()


@pytest.mark.slow
def test_the_reference_agrees_on_an_entering_train(entering):
    mono, ref = simulate(entering, dynamic_spans=None), simulate(entering, "cosim")
    for a, b in zip(mono.pantographs, ref.pantographs):
        on = np.isfinite(a.force)
        assert np.array_equal(on, np.isfinite(b.force))
        assert_solvers_agree(a, b)


# ------------------------------------------------------------------ both solvers, window

@pytest.fixture(scope="module")
def pair(train_40):
    return simulate(train_40, "exudyn", dynamic_spans=None), simulate(train_40, "cosim")


@pytest.mark.slow
def test_reference_agrees_per_pantograph(pair):
    mono, ref = pair
    assert len(mono.pantographs) == len(ref.pantographs) == 2
    for a, b in zip(mono.pantographs, ref.pantographs):
        assert a.offset_m == b.offset_m and np.allclose(a.s, b.s, rtol=0, atol=1e-9)
        assert_solvers_agree(a, b)


@pytest.mark.slow
def test_window_agrees_with_the_whole_line_per_pantograph(train_40, pair):
    whole, _ = pair
    win = simulate(train_40, dynamic_spans=(1, 1))
    assert win.info["dynamic_spans"]["windows"] > 1
    for a, b in zip(win.pantographs, whole.pantographs):
        sa, sb = statistics(a).contact_force_N, statistics(b).contact_force_N
        assert sa.mean == pytest.approx(sb.mean, rel=0.01) and sa.std == pytest.approx(sb.std, rel=0.03)


# ------------------------------------------------------------------ outputs

@pytest.mark.slow
def test_outputs_have_every_pantograph(tmp_path):
    from pantoexu.runner import run_case
    from pantoexu.report import write_report

    case = with_pantograph_offsets(load_case(SHORT), [0, 40])
    run, summary = run_case(case, tmp_path / "run", dynamic_spans=(1, 1))
    d = json.loads((tmp_path / "run" / "summary.json").read_text())
    assert [p["offset_m"] for p in d["pantographs"]] == [0.0, 40.0]
    assert d["contact_force_N"] == d["pantographs"][0]["contact_force_N"]  # the top level: the leading one
    trailing = statistics(run.followers[0])
    assert d["pantographs"][1]["contact_force_N"]["std"] == pytest.approx(trailing.contact_force_N.std)
    # the top-level uplift is the largest over the passage, each pantograph's its own as it passes
    for i, arm in enumerate(d["steady_arm_uplift_m"]):
        assert arm["uplift_m"] >= max(p["steady_arm_uplift_m"][i]["uplift_m"] for p in d["pantographs"]) - 1e-12
    head = (tmp_path / "run" / "contact_force.csv").read_text().splitlines()[0].split(",")
    assert {"s_m", "force_raw_N", "pantograph1_s_m", "pantograph1_force_filtered_N"} <= set(head)
    md = write_report([tmp_path / "run"], tmp_path / "report").read_text()
    assert "pantograph 0 (leading)" in md and "pantograph 1 (+40 m)" in md


@pytest.mark.slow
def test_tune_leading_alone_keeps_the_others(train_40):
    from pantoexu.simulate import tune_uplift

    F0, stats = tune_uplift(train_40, 150.0, tol_N=1.0, max_runs=4)
    assert abs(stats.pantographs[0].contact_force_N.mean - 150.0) <= 1.0
    assert stats.pantographs[0].uplift_force_N == pytest.approx(F0) != train_40.case.pantograph.static_force_N
    assert stats.pantographs[1].uplift_force_N == train_40.case.pantographs[1].static_force_N


def test_a_start_whose_transient_reaches_the_window_is_warned():
    """The straight case's window starts at 660 m and (c + v) / (c - v) = 4.76: a start
    after 139 m sends back waves that, reflected at the anchor, overtake the pantograph
    inside the window (sigma 4.6 % lower from 202 m, notes/dynamics.md). A train longer
    than a span starts its leading pantograph at 2 m (the other enters the line later):
    no warning; within a span, the leading one starts its offset further along."""
    from pantoexu import load_case
    from pantoexu.case import vary

    base = load_case(CASES / "curve_insertion" / "straight.toml")
    assert not [w for w in vary(base, {"run.start_m": 138.0}).warnings if "transient" in w]
    late = [w for w in vary(base, {"run.start_m": 202.0}).warnings if "transient" in w]
    assert len(late) == 1 and "near 962 m" in late[0] and "before 139 m" in late[0] and "\n" not in late[0]
    train = load_case(CASES / "two_pantographs" / "straight_200m.toml")
    assert not [w for w in train.warnings if "transient" in w]
    late = [w for w in with_pantograph_offsets(vary(base, {"run.start_m": 100.0}), [0, 50]).warnings if "transient" in w]
    assert len(late) == 1 and "the leading pantograph starts at 150 m" in late[0]


@pytest.mark.slow
def test_the_mean_force_does_not_depend_on_where_a_run_starts():
    """The frame spring takes its reference at the working height (passage.working_height_m),
    not at the start: the straight benchmark case from 2 m, from a mid-span (82.5 m, where
    the wire hangs 55 mm lower) and from 202 m gives the window's mean within 0.2 % (the
    start's own reference made it 157.6 / 149.8 / 151.0 N); and a train's two pantographs
    200 m apart the same mean within 1 % (151.1 against 157.8 N with that reference, the
    leading one starting at 202 m). Its leading pantograph, which starts at 2 m now (the
    other enters the line there later), has the σ of one alone from 2 m within 2 %
    (+0.8 %, the trailing one's waves; from 202 m it was 4.6 % low)."""
    from pantoexu import initialise, load_case, simulate, statistics
    from pantoexu.case import vary

    base = load_case(CASES / "curve_insertion" / "straight.toml")
    means = [statistics(simulate(initialise(vary(base, {"run.start_m": s})), dt_s=0.0014,
                                 dynamic_spans=(2, 3))).contact_force_N.mean for s in (2.0, 82.5, 202.0)]
    assert max(means) / min(means) - 1 < 2e-3, means
    train = statistics(simulate(initialise(load_case(CASES / "two_pantographs" / "straight_200m.toml")), dt_s=0.0014,
                                dynamic_spans=(2, 3)))
    lead, trail = (p.contact_force_N.mean for p in train.pantographs)
    assert abs(lead / trail - 1) < 0.01, (lead, trail)
    alone = statistics(simulate(initialise(base), dt_s=0.0014, dynamic_spans=(2, 3))).contact_force_N.std
    assert abs(train.pantographs[0].contact_force_N.std / alone - 1) < 0.02
