"""The pantograph interface (pantoexu.pantographs) against closed forms, for chains of one,
two and three stages: what the solvers read from any pantograph model."""
import numpy as np
import pytest

from pantoexu.constants import G, NEWMARK_BETA, NEWMARK_GAMMA
from pantoexu.pantographs import LumpedChain, model_of


def chain(m, k, c, F0=150.0):
    m = np.asarray(m, float)
    return LumpedChain(m, np.asarray(k, float), np.asarray(c, float), F0, F0 + G * m.sum(), 1.2, 4.05)


def test_one_mass_frequency_response_and_step_compliance():
    """One stage: X/F = 1 / (k - w^2 m + i w c); the step compliance 1 / (k + g/(b h) c + m/(b h^2))."""
    p = chain([10.0], [5e3], [30.0])
    f = np.array([0.5, 3.0, 11.0])
    w = 2 * np.pi * f
    assert np.allclose(p.frequency_response(f), 1 / (5e3 - w**2 * 10.0 + 1j * w * 30.0), rtol=1e-12)
    h, b, g = 1e-3, NEWMARK_BETA, NEWMARK_GAMMA
    assert p.strip_step_compliance(h, b, g)[0, 0] == pytest.approx(1 / (5e3 + g / (b * h) * 30.0 + 10.0 / (b * h * h)),
                                                            rel=1e-12)


@pytest.mark.parametrize("k", [[160.0, 15500.0], [160.0, 15500.0, 7000.0]])
def test_static_head_compliance_is_the_springs_in_series(k):
    """At w = 0 the head's compliance is sum(1/k_i), and against a penalty spring K the
    base transmissibility is K k_s / (K + k_s), k_s the series stiffness."""
    n = len(k)
    p = chain([6.0] * n, k, [10.0] * n)
    series = 1 / sum(1 / x for x in k)
    assert p.frequency_response(np.array([1e-9]))[0].real == pytest.approx(1 / series, rel=1e-9)
    K = 2e5
    assert p.base_transmissibility(np.array([1e-9]), K)[0].real == pytest.approx(K * series / (K + series), rel=1e-9)
    assert p.head == n - 1 and p.n_dofs == n


def test_preloads_balance_the_static_force_on_level_track():
    """With the uplift F0 + g sum(m), the frame spring carries nothing at the static force
    on level track, and each stage above carries F0 plus the weight above it."""
    from pantoexu.case import load_case

    p = model_of(load_case("tests/data/short_straight.toml").pantograph)
    pre = p.stage_preloads(p.F0, G)
    assert pre[0] == pytest.approx(0.0, abs=1e-9)
    assert pre[2] == pytest.approx(p.F0 + G * p.m[2], rel=1e-12)
    assert pre[1] == pytest.approx(p.F0 + G * (p.m[1] + p.m[2]), rel=1e-12)
    assert p.static_stiffness_N_per_m == p.k[0] and p.strips == 1


@pytest.mark.parametrize("n", [2, 4])
def test_the_exudyn_model_takes_a_chain_of_n_stages(n, monkeypatch):
    """The monolithic model reads only the Pantograph interface: a chain of n stages (the
    case's three-stage pantograph with its head stage split in two springs in series, or
    its frame and middle mass merged) against a rigid wire, on the short straight case at
    0.1 m/s, starts with the three-stage model's static force and follows its force
    as the wire's shape moves it: the same mean over the second half (the static
    stiffness is the same; only the masses between differ, which the start's transient
    feels)."""
    import dataclasses

    from pantoexu import initialise, load_case, passage
    from pantoexu.monolithic import MonolithicModel, RunStart

    case = load_case("tests/data/short_straight.toml")
    state = initialise(dataclasses.replace(case, run=dataclasses.replace(case.run, speed_kmh=0.36)))
    three = model_of(case.pantograph)

    def run():
        model = MonolithicModel(state, dt_s=2e-3, start_m=100.0, end_m=100.4, start=RunStart.rigid_wire())
        return model, model.simulate()
    _, ref = run()
    if n == 4:
        m, k, c = [*three.m[:2], 0.5, three.m[2] - 0.5], [*three.k[:2], 2 * three.k[2], 2 * three.k[2]], \
            [*three.c[:2], 2 * three.c[2], 2 * three.c[2]]
    else:
        m, k, c = [three.m[0] + three.m[1], three.m[2]], [three.k[0], three.k[2]], [three.c[0], three.c[2]]
    chain_n = chain(m, k, c, F0=three.F0)
    monkeypatch.setattr(passage, "model_of", lambda spec, speed_kmh=0.0: chain_n)
    model, got = run()
    assert len(model.pantograph.bodies) == n and len(model.pantograph.chain_xyz) == n + 1
    assert abs(got.force[0] - ref.force[0]) < 1e-6  # the same static force: the same frame spring
    assert np.abs(ref.force - three.F0).max() > 0.1  # the wire's shape moves the force
    half = len(ref.force) // 2
    assert abs(got.force[half:].mean() - ref.force[half:].mean()) < 0.05 * np.abs(ref.force - three.F0).max()


SHORT_FORM_BLOCK = (r"^m1_kg = 6.0\nm2_kg = 9.0\nm3_kg = 7.5\nk1_N_per_m = 160.0\nk2_N_per_m = 15500.0\n"
                    r"k3_N_per_m = 7000.0\nc1_Ns_per_m = 100.0\nc2_Ns_per_m = 0.1\nc3_Ns_per_m = 45.0\n")


def stages_block(stages) -> str:
    """The [pantograph] fields as [[pantograph.stages]] (mass, stiffness, damping each), after
    the table's own fields (a TOML array of tables closes the table)."""
    return "".join(f"\n[[pantograph.stages]]\nmass_kg = {m}\nstiffness_N_per_m = {k}\ndamping_Ns_per_m = {c}\n"
                   for m, k, c in stages)


def long_form_case(tmp_path, stages, name="long.toml"):
    from conftest import ROOT, edited_case

    return edited_case(tmp_path, [(SHORT_FORM_BLOCK, ""), (r"^roof_height_m = 4.05\n",
                                                           "roof_height_m = 4.05\n" + stages_block(stages))],
                       base=ROOT / "tests" / "data" / "short_straight.toml", name=name)


THREE = [(6.0, 160.0, 100.0), (9.0, 15500.0, 0.1), (7.5, 7000.0, 45.0)]


def test_the_long_form_reads_as_the_short_form_and_runs_the_same(tmp_path):
    """[[pantograph.stages]] with the three stages of the short form: the same case, the
    same run bit for bit; written back, a three-stage pantograph keeps the short form."""
    from pantoexu import initialise, load_case, simulate
    from pantoexu.case import case_data

    short = load_case("tests/data/short_straight.toml")
    long = load_case(long_form_case(tmp_path, THREE))
    assert long.pantograph == short.pantograph and len(long.pantograph.stages) == 3
    assert "m1_kg" in case_data(long)["pantograph"] and "stages" not in case_data(long)["pantograph"]
    a, b = (simulate(initialise(c), start_m=57.0, end_m=62.0) for c in (short, long))
    assert np.array_equal(a.force, b.force)


@pytest.mark.slow
@pytest.mark.parametrize("stages", [[(15.0, 160.0, 100.0), (7.5, 7000.0, 45.0)],
                                    [(6.0, 160.0, 100.0), (9.0, 15500.0, 0.1), (3.5, 14000.0, 90.0),
                                     (4.0, 14000.0, 90.0)]], ids=["two", "four"])
def test_chains_of_two_and_four_stages_agree_in_both_solvers(tmp_path, stages):
    """Each solver has its own n-stage pantograph (the Exudyn part's chain, the reference's
    BDF equations): on the short straight case they agree within the tolerances of the
    three-stage model; a four-stage case's summary reads back its stages."""
    from pantoexu import initialise, load_case, simulate
    from pantoexu.case import case_data, parse_case
    from conftest import assert_solvers_agree

    case = load_case(long_form_case(tmp_path, stages))
    assert len(case.pantograph.stages) == len(stages)
    assert parse_case(case_data(case), case.file) == case  # written as [[stages]] and read back
    state = initialise(case)
    assert_solvers_agree(simulate(state, "exudyn"), simulate(state, "cosim"))


@pytest.mark.parametrize("edit, field, says", [
    ("", "pantograph.stages", "1-5 stages"),
    (stages_block(THREE * 2), "pantograph.stages", "6 stages"),
    (stages_block([(0.0, 160.0, 100.0)]), "pantograph.stages.0.mass_kg", "must be >= 0.1"),
    (stages_block([(6.0, -1.0, 100.0)]), "pantograph.stages.0.stiffness_N_per_m", "must be >= 0"),
    (stages_block([(6.0, 160.0, 100.0), (7.5, 500.0, 45.0)]), "pantograph.static_force_N",
     "compresses stages.1.stiffness_N_per_m = 500"),
])
def test_bad_stages_are_one_line_exit_2(tmp_path, capsys, edit, field, says):
    from conftest import ROOT, edited_case
    from pantoexu.cli import main

    if edit:
        path = edited_case(tmp_path, [(SHORT_FORM_BLOCK, ""), (r"^roof_height_m = 4.05\n", "roof_height_m = 4.05\n" + edit)],
                           base=ROOT / "tests" / "data" / "short_straight.toml")
    else:  # an empty list of stages
        path = edited_case(tmp_path, [(SHORT_FORM_BLOCK, "stages = []\n")], base=ROOT / "tests" / "data" / "short_straight.toml")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"'{field}'" in err and says in err, err


def test_both_forms_at_once_are_refused(tmp_path, capsys):
    from conftest import ROOT, edited_case
    from pantoexu.cli import main

    path = edited_case(tmp_path, [(r"^roof_height_m = 4.05\n", "roof_height_m = 4.05\n" + stages_block(THREE))],
                       base=ROOT / "tests" / "data" / "short_straight.toml")
    assert main(["check", str(path)]) == 2
    err = capsys.readouterr().err.strip()
    assert "'pantograph.m1_kg'" in err and "not both" in err and "\n" not in err


def test_a_trains_pantographs_may_be_different_models(tmp_path):
    """[[pantographs]]: a two-stage leading pantograph and the three-stage one 40 m behind;
    each runs as its own model."""
    import re

    from pantoexu import initialise, load_case
    from pantoexu.monolithic import MonolithicModel
    from conftest import ROOT

    text = (ROOT / "tests" / "data" / "short_straight.toml").read_text()
    block = text[text.index("[pantograph]\n"):text.index("[contact]")]
    two = block.replace("[pantograph]\n", "[[pantographs]]\noffset_m = 0.0\n")
    two = re.sub(SHORT_FORM_BLOCK, "", two, flags=re.M) + stages_block(
        [(15.0, 160.0, 100.0), (7.5, 7000.0, 45.0)]).replace("[[pantograph.stages]]", "[[pantographs.stages]]")
    three = block.replace("[pantograph]\n", "[[pantographs]]\noffset_m = 40.0\n")
    (tmp_path / "train.toml").write_text(text.replace(block, two + "\n" + three))
    case = load_case(tmp_path / "train.toml")
    assert [len(p.stages) for p in case.pantographs] == [2, 3]
    model = MonolithicModel(initialise(case), start_m=60.0, end_m=62.0)
    assert [len(p.bodies) for p in model.pantographs] == [2, 3]
    run = model.simulate()
    assert all(100.0 < float(p.force.mean()) < 250.0 for p in run.pantographs)


@pytest.mark.slow
def test_the_aerodynamic_uplift_acts_on_the_head_and_follows_the_speed(tmp_path):
    """a + b v^2 on the head: against a rigid wire at 0.1 m/s, 20 N of aerodynamic uplift
    presses as 20 N more static force does (the same equilibrium, the frame spring's share
    included); on the elastic wire at 300 km/h, b = 1e-4 N/(km/h)^2 (9 N) raises the
    window's mean as 9 N more static force does (within 0.05 N), in both solvers: by a
    little less than 9 N, as the head pressing harder rises and the frame spring gives back
    k1 x that rise."""
    import dataclasses

    from pantoexu import initialise, load_case, simulate, statistics
    from pantoexu.case import vary
    from pantoexu.monolithic import MonolithicModel, RunStart

    base = load_case("tests/data/short_straight.toml")
    slow = dataclasses.replace(base, run=dataclasses.replace(base.run, speed_kmh=0.36))
    aero = vary(slow, {"pantograph.aerodynamic_a_N": 20.0})
    heavier = vary(slow, {"pantograph.static_force_N": slow.pantograph.static_force_N + 20.0})
    a, b = (MonolithicModel(initialise(c), dt_s=2e-3, start_m=100.0, end_m=100.4, start=RunStart.rigid_wire())
            .simulate().force for c in (aero, heavier))
    assert np.allclose(a, b, rtol=1e-6)
    windy = vary(base, {"pantograph.aerodynamic_b_N_per_kmh2": 1e-4})
    pressed = vary(base, {"pantograph.static_force_N": base.pantograph.static_force_N + 9.0})
    for solver in ("exudyn", "cosim"):
        plain, aero9, static9 = (statistics(simulate(initialise(c), solver, dynamic_spans=None)).contact_force_N.mean
                                 for c in (base, windy, pressed))
        assert abs(aero9 - static9) < 0.05 and 8.0 < aero9 - plain < 9.0, (solver, plain, aero9, static9)


def test_a_case_names_a_pantograph_from_the_catalogue(tmp_path, capsys):
    """[pantograph] from = a pantograph's own file (cases/pantographs/), the case's fields
    over the file's: the benchmark's file gives the benchmark case's pantograph; a run's
    case.toml is self-contained; a missing file is a one-line exit 2."""
    from pantoexu.case import load_case
    from pantoexu.cli import main
    from pantoexu.runner import run_case
    from conftest import ROOT

    text = (ROOT / "tests" / "data" / "short_straight.toml").read_text()
    block = text[text.index("[pantograph]\n"):text.index("[contact]")]
    catalogue = (ROOT / "cases" / "pantographs" / "benchmark.toml").as_posix()
    named = text.replace(block, f'[pantograph]\nfrom = "{catalogue}"\nstatic_force_N = 169.0\nroof_height_m = 4.05\n\n')
    (tmp_path / "named.toml").write_text(named)
    case = load_case(tmp_path / "named.toml")
    assert case.pantograph == load_case(ROOT / "tests" / "data" / "short_straight.toml").pantograph
    run_case(case, tmp_path / "run", dynamic_spans=(1, 1))
    kept = (tmp_path / "run" / "case.toml").read_text()
    assert "from" not in kept and load_case(tmp_path / "run" / "case.toml").pantograph == case.pantograph
    (tmp_path / "bad.toml").write_text(named.replace(catalogue, "no/such/pantograph.toml"))
    assert main(["check", str(tmp_path / "bad.toml")]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and "'pantograph.from'" in err and "no such file" in err


def test_the_aerodynamic_uplift_per_direction_of_travel():
    """With the knuckle trailing, the trailing pair where given (else the same); the case
    writes back what it was given; a bad direction is named."""
    from pantoexu.case import CaseError, case_data, load_case, parse_case, vary
    from pantoexu.pantographs import model_of
    from conftest import ROOT

    base = vary(load_case(ROOT / "tests" / "data" / "short_straight.toml"),
                {"pantograph.aerodynamic_a_N": 5.0, "pantograph.aerodynamic_b_N_per_kmh2": 1e-4,
                 "pantograph.aerodynamic_trailing_b_N_per_kmh2": 3e-4})
    assert base.pantograph.aerodynamic_N(300.0) == pytest.approx(5.0 + 9.0)
    trailing = vary(base, {"pantograph.knuckle": "trailing"})
    assert trailing.pantograph.aerodynamic_N(300.0) == pytest.approx(5.0 + 27.0)  # a from the leading pair
    assert model_of(trailing.pantograph, 300.0).aero_N == pytest.approx(32.0)
    assert parse_case(case_data(trailing), trailing.file) == trailing
    with pytest.raises(CaseError, match="'pantograph.knuckle' = 'backwards': allowed: leading, trailing"):
        vary(base, {"pantograph.knuckle": "backwards"})
