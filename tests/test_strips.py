"""A head with two collector strips (method.md 13): [pantograph.head], its frequency
response against the closed form, the zero-spacing equivalence with the one-strip head
in both solvers, and the two strips' contacts in both solvers and the window."""
import numpy as np
import pytest

from conftest import ROOT, edited_case

SHORT = ROOT / "tests" / "data" / "short_straight.toml"
# the benchmark's head stage (m3, k3, c3) split into two strips on the frame m2
STAGES_BELOW = ("\n[[pantograph.stages]]\nmass_kg = 6.0\nstiffness_N_per_m = 160.0\ndamping_Ns_per_m = 100.0\n"
                "\n[[pantograph.stages]]\nmass_kg = 9.0\nstiffness_N_per_m = 15500.0\ndamping_Ns_per_m = 0.1\n")
SHORT_FORM = (r"^m1_kg = 6.0\nm2_kg = 9.0\nm3_kg = 7.5\nk1_N_per_m = 160.0\nk2_N_per_m = 15500.0\n"
              r"k3_N_per_m = 7000.0\nc1_Ns_per_m = 100.0\nc2_Ns_per_m = 0.1\nc3_Ns_per_m = 45.0\n")


def head_block(spacing_m: float, strips: int = 2, mass=3.75, stiffness=3500.0, damping=22.5) -> str:
    return (f"\n[pantograph.head]\nstrips = {strips}\nstrip_spacing_m = {spacing_m}\nmass_kg = {mass}\n"
            f"stiffness_N_per_m = {stiffness}\ndamping_Ns_per_m = {damping}\n")


def two_strip_case(tmp_path, spacing_m: float, name="two_strips.toml", head=None):
    return edited_case(tmp_path, [(SHORT_FORM, ""), (r"^roof_height_m = 4.05\n",
                                                     "roof_height_m = 4.05\n" + (head or head_block(spacing_m))
                                                     + STAGES_BELOW)],
                       base=SHORT, name=name)


def closed_form_receptance(f_hz, stages, strip, strips=2):
    """X/F of the strips (F shared equally) by the chain's impedances: seen from stage i
    looking down, Z_i = -w^2 m_i + D_i Z_{i-1} / (D_i + Z_{i-1}) (Z_1 = D_1 - w^2 m_1,
    D = k + i w c); each strip (D_s - w^2 m_s) X_s - D_s X_h = F / S and the head
    Z_h X_h = S D_s (X_s - X_h)."""
    w = 2 * np.pi * np.asarray(f_hz, float)
    Z = None
    for m, k, c in stages:
        D = k + 1j * w * c
        Z = D - w**2 * m if Z is None else -w**2 * m + D * Z / (D + Z)
    m_s, k_s, c_s = strip
    D_s = k_s + 1j * w * c_s
    return 1.0 / (strips * ((D_s - w**2 * m_s) - strips * D_s**2 / (Z + strips * D_s)))


def test_the_head_reads_and_writes_back(tmp_path):
    from pantoexu import load_case
    from pantoexu.case import case_data, parse_case
    from pantoexu.pantographs import model_of

    case = load_case(two_strip_case(tmp_path, 0.4))
    head = case.pantograph.head
    assert (head.strips, head.strip_spacing_m, head.strip.mass_kg) == (2, 0.4, 3.75)
    assert parse_case(case_data(case), case.file) == case
    p = model_of(case.pantograph)
    assert p.n_dofs == 4 and p.head == 1 and p.contact_dofs.tolist() == [2, 3] and p.strips == 2
    assert p.strip_offsets_m.tolist() == [0.2, -0.2]


def test_frequency_response_against_the_closed_form(tmp_path):
    from pantoexu import load_case
    from pantoexu.pantographs import model_of

    p = model_of(load_case(two_strip_case(tmp_path, 0.4, head=head_block(0.4, mass=4.0, stiffness=5000.0,
                                                                          damping=30.0))).pantograph)
    f = np.geomspace(0.1, 20.0, 200)
    exact = closed_form_receptance(f, [(6.0, 160.0, 100.0), (9.0, 15500.0, 0.1)], (4.0, 5000.0, 30.0))
    assert np.allclose(p.frequency_response(f), exact, rtol=1e-10, atol=0)
    # the strips split the head stage equally: the one-strip pantograph's response
    one = model_of(load_case(SHORT).pantograph)
    half = model_of(load_case(two_strip_case(tmp_path, 0.0, name="zero.toml")).pantograph)
    assert np.allclose(half.frequency_response(f), one.frequency_response(f), rtol=1e-10, atol=0)
    # the strips' step compliances: coupled through the head, smaller than their own
    S = half.strip_step_compliance(1e-3, 0.25, 0.5)
    assert S[0, 1] == pytest.approx(S[1, 0], rel=1e-12) and S[0, 0] == pytest.approx(S[1, 1], rel=1e-12)
    assert 0 < S[0, 1] < 1e-4 * S[0, 0]  # 4.3e-6: within one step the head's inertia holds it


def test_zero_spacing_gives_the_one_strip_results_in_both_solvers(tmp_path):
    """Each strip half the head stage, no spacing: the two-strip head is the one-strip
    pantograph whose contact is the two strips' penalty springs in parallel (2 K: the
    contact stiffness is each strip's). Both strips touch the same point; each carries
    half the force."""
    from pantoexu import initialise, load_case, simulate

    one = initialise(load_case(edited_case(tmp_path, [(r"^stiffness_N_per_m = 2.0e5", "stiffness_N_per_m = 4.0e5")],
                                           base=SHORT, name="one.toml")))
    two = initialise(load_case(two_strip_case(tmp_path, 0.0)))
    for solver in ("exudyn", "cosim"):
        a = simulate(one, solver, start_m=57.0, end_m=67.0)
        b = simulate(two, solver, start_m=57.0, end_m=67.0)
        assert a.strip_force is None and b.strip_force.shape == (len(b.t), 2)
        assert np.allclose(b.strip_force.sum(axis=1), b.force, rtol=1e-12, atol=1e-9)
        assert np.abs(b.strip_force[:, 0] - b.strip_force[:, 1]).max() < 1e-6 * b.force.max()
        if solver == "exudyn":  # the same equations, the same steps: measured 7e-10 N apart
            assert np.abs(a.force - b.force).max() < 1e-6 * a.force.max()
        else:  # the reference's BDF chooses its steps by an error norm over all its states, so one
            # more state changes them: at its rtol 1e-8 it moves by 2.5 N against itself at 1e-10
            assert np.abs(a.force - b.force).max() < 0.01 * a.force.max()
            assert abs(b.force.mean() / a.force.mean() - 1) < 1e-3 and abs(b.force.std() / a.force.std() - 1) < 5e-3


@pytest.fixture(scope="module")
def spaced(tmp_path_factory):
    from pantoexu import initialise, load_case, simulate

    state = initialise(load_case(two_strip_case(tmp_path_factory.mktemp("strips"), 0.4)))
    return state, simulate(state, "exudyn"), simulate(state, "cosim")


@pytest.mark.slow
def test_two_strips_agree_in_both_solvers(spaced):
    """0.4 m apart on the short straight case: the head's total and each strip's force
    agree between the solvers as one strip's do."""
    from conftest import assert_solvers_agree
    from pantoexu.results import window_mask

    state, mono, ref = spaced
    assert_solvers_agree(mono, ref)
    w = window_mask(mono)
    for j in range(2):
        a, b = mono.strip_force[w, j], ref.strip_force[w, j]
        assert abs(a.mean() / b.mean() - 1) < 0.005 and abs(a.std() / b.std() - 1) < 0.03
        assert np.corrcoef(a, b)[0, 1] > 0.99
    # the trailing strip meets the wire the leading one has already lifted: they differ
    assert np.abs(mono.strip_force[w, 0] - mono.strip_force[w, 1]).max() > 5.0


@pytest.mark.slow
def test_two_strips_in_the_window_and_the_files(spaced, tmp_path):
    """The moving window hands a two-strip head over from window to window: windows over
    the whole line reproduce the whole-line run (as one strip's do, to 1e-7 N);
    contact_force.csv has each strip's force, summary.json the head's total."""
    import json

    from pantoexu import simulate
    from pantoexu.results import write_run

    state, mono, _ = spaced
    window = simulate(state, "exudyn", dynamic_spans=(10, 10))
    assert window.info["dynamic_spans"]["windows"] > 1
    assert window.strip_force.shape == mono.strip_force.shape
    assert np.abs(window.strip_force - mono.strip_force).max() < 1e-7
    summary = write_run(mono, tmp_path)
    header = (tmp_path / "contact_force.csv").read_text().splitlines()[0].split(",")
    assert "strip0_force_raw_N" in header and "strip1_force_raw_N" in header
    data = np.genfromtxt(tmp_path / "contact_force.csv", delimiter=",", names=True)
    assert np.allclose(data["strip0_force_raw_N"] + data["strip1_force_raw_N"], data["force_raw_N"], atol=1e-5)
    assert json.loads((tmp_path / "summary.json").read_text())["contact_force_N"]["mean"] == \
        pytest.approx(summary.contact_force_N.mean)


@pytest.mark.parametrize("head, field, says", [
    (head_block(0.4, strips=3), "pantograph.head.strips", "must be <= 2"),
    (head_block(1.5), "pantograph.head.strip_spacing_m", "must be <= 1"),
    (head_block(0.4, strips=1), "pantograph.head.strip_spacing_m", "0 for a head with one strip"),
    (head_block(0.4, mass=0.0), "pantograph.head.mass_kg", "must be >= 0.1"),
    (head_block(0.4, stiffness=-5.0), "pantograph.head.stiffness_N_per_m", "must be >= 10"),
    ("\n[pantograph.head]\nstrips = 2\nmass_kg = 3.0\nstiffness_N_per_m = 3500.0\ndamping_Ns_per_m = 20.0\n",
     "pantograph.head.strip_spacing_m", "missing"),
])
def test_bad_heads_are_one_line_exit_2(tmp_path, capsys, head, field, says):
    from pantoexu.cli import main

    assert main(["check", str(two_strip_case(tmp_path, 0.4, head=head))]) == 2
    err = capsys.readouterr().err.strip()
    assert "\n" not in err and f"'{field}'" in err and says in err, err


def test_a_train_may_mix_two_strip_and_one_strip_heads():
    """A two-strip leading pantograph and a one-strip one 40 m behind: each its own
    strips in the record, in both solvers."""
    from dataclasses import replace

    from pantoexu import initialise, load_case, simulate
    from pantoexu.case import check_case, with_pantograph_offsets, with_strip_pair

    train = with_pantograph_offsets(load_case(SHORT), [0.0, 40.0])
    mixed = check_case(replace(train, pantographs=(with_strip_pair(train, 0.4).pantographs[0], train.pantographs[1])))
    state = initialise(mixed)
    for solver in ("exudyn", "cosim"):
        run = simulate(state, solver, start_m=60.0, end_m=61.0)
        lead, trail = run.pantographs
        assert lead.strip_force.shape == (len(run.t), 2) and trail.strip_force is None
        assert np.allclose(lead.strip_force.sum(axis=1), lead.force, rtol=1e-12, atol=1e-9)
        assert 100.0 < float(trail.force.mean()) < 250.0
