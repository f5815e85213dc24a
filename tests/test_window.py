"""The moving catenary window (pantoexu/window.py)."""
import gc
import weakref

import numpy as np
import pytest

from pantoexu import initialise, load_case, simulate, statistics
from pantoexu.bench import CASES, case_with_spans
from pantoexu.cli import main
from pantoexu.monolithic import DropperSlotsFull, MonolithicModel, RunStart
from pantoexu.catenary.frames import model_catenary, nodal_frames, restricted_catenary
from pantoexu.options import DropperOptions, ModelOptions, WindowOptions
from pantoexu.window import _span_bounds, _window, span_window, window_state
from conftest import ROOT

SHORT = ROOT / "tests" / "data" / "short_straight.toml"


@pytest.fixture(scope="module")
def short():
    return initialise(load_case(SHORT))


@pytest.fixture(scope="module")
def eleven():
    return initialise(case_with_spans(load_case(CASES / "straight.toml"), 11, False))


def test_held_dofs_keep_the_static_state_in_equilibrium(eleven):
    """Holding the DOFs outside the window at their static displacement: the window's
    static displacement still solves its own system (droppers taut), and the sponge
    damping sits only in the window's end spans."""
    st = eleven
    poles = st.layout.pole_s_m
    w = span_window(st, 5, 2, 3)
    free, held = w.free, w.fixed & ~st.fixed
    assert held.any() and len(free) < len(st.free)
    r = w.K[free][:, free] @ st.u[free] - w.f0[free]
    assert np.abs(r).max() < 1e-8 * np.abs(w.f0[free]).max()
    extra = np.asarray((w.C - st.C).diagonal())
    s = st.mesh.node_s_m[np.arange(st.mesh.n_dofs) // 6]
    lo, hi = poles[2], poles[10]  # window: spans 2..9, sponges in spans 2 and 9
    assert np.all(w.fixed[(s < lo) | (s > hi)]) and not np.any(w.fixed[free])
    assert np.all(extra >= 0.0)
    ends = ~w.fixed & ((s == lo) | (s == hi))  # depth 1: the full sponge rate
    assert ends.any() and np.allclose(extra[ends], WindowOptions().sponge_1ps * st.M.diagonal()[ends])
    assert not np.any((extra > 0) & (s >= poles[3]) & (s <= poles[9]))


def test_a_windows_catenary_taken_from_the_lines_is_its_own(eleven):
    """Each window takes its part of the line's catenary in nodal frames (restricted, the
    sponge rotated block by block) instead of rotating its own: the same matrices to
    round-off, at the line's ends (no sponge) and inside it; a state that frees DOFs the
    line fixes is refused."""
    st = eleven
    line = model_catenary(st, nodal_frames(st.mesh))
    for k in (0, 5, 10):
        w, sponge = _window(st, *_span_bounds(st, k, 2, 3, 1), WindowOptions().sponge_1ps)
        own, taken = model_catenary(w, nodal_frames(w.mesh)), restricted_catenary(line, w, sponge)
        assert np.array_equal(own.free, taken.free)
        for a, b in ((own.M, taken.M), (own.K, taken.K), (own.C, taken.C)):
            assert abs(a - b).max() <= 1e-13 * abs(a).max()
        assert np.abs(own.f0 - taken.f0).max() <= 1e-13 * np.abs(own.f0).max()
        assert np.array_equal(own.u, taken.u)
    w, sponge = _window(st, *_span_bounds(st, 5, 2, 3, 1), WindowOptions().sponge_1ps)
    with pytest.raises(ValueError, match="superset"):
        restricted_catenary(model_catenary(w, nodal_frames(w.mesh)), st, np.zeros(st.mesh.n_dofs))


def test_a_window_over_the_whole_line_reproduces_the_whole_line_run(short):
    """Rebuilt at every pole and going on from the handed-over state, a window that
    covers everything gives the whole-line run: the handover carries the full state.
    With the accelerations and multipliers handed over the two agree to
    2.1e-9 N and 2.6e-14 m; with Exudyn's initial accelerations computed again in each
    window instead they differed by 2.4e-5 N and 1.8e-10 m."""
    poles = short.layout.pole_s_m
    a, b = poles[0] + 2.0, poles[2] + 20.0
    full = MonolithicModel(short, start_m=a, end_m=b).simulate()
    win = simulate(short, start_m=a, end_m=b, dynamic_spans=(10, 10))
    assert win.info["dynamic_spans"]["windows"] == 3
    assert len(win.t) == len(full.t) and np.allclose(win.s, full.s, atol=1e-9)
    assert np.abs(win.force - full.force).max() < 1e-7  # N
    assert np.abs(win.arm_dz - full.arm_dz).max() < 1e-12  # m


@pytest.mark.slow
def test_a_window_of_two_behind_three_ahead_keeps_the_statistics(eleven):
    """Eleven spans, the pantograph over spans 1..6: the (2, 3) window (8 of 11 spans
    dynamic) keeps the statistics of spans 4..6 within 1 %, and it has fewer DOFs."""
    poles = eleven.layout.pole_s_m
    a, b = poles[0] + 2.0, poles[7]
    full = MonolithicModel(eleven, start_m=a, end_m=b).simulate()
    win = simulate(eleven, start_m=a, end_m=b, dynamic_spans=(2, 3))
    assert win.dofs < 0.8 * full.dofs
    window = (poles[4], poles[6])
    sf, sw = statistics(full, window), statistics(win, window)
    for key in ("mean", "std", "max", "min"):
        f, w = getattr(sf.contact_force_N, key), getattr(sw.contact_force_N, key)
        assert abs(w - f) <= 0.01 * abs(f), (key, f, w)
    uf, uw = sf.max_uplift_m, sw.max_uplift_m
    assert abs(uw - uf) <= 0.01 * uf


def test_window_state_outside_everything_is_the_state(short):
    w = window_state(short, -np.inf, np.inf)
    assert np.array_equal(w.fixed, short.fixed)
    assert np.array_equal(w.f0, short.f0)
    assert abs(w.C - short.C).max() == 0.0


@pytest.mark.parametrize("args, text", [
    (["--solver", "cosim", "--dynamic-spans", "2", "3"], "for --solver exudyn only"),
    (["--dynamic-spans", "2", "3", "--snapshots", "0.1"], "snapshots need the whole catenary"),
])
def test_cli_refuses_what_the_window_cannot_do(args, text, tmp_path, capsys):
    assert main(["run", str(SHORT), "--out", str(tmp_path)] + args) == 2
    err = capsys.readouterr().err
    assert text in err and "Traceback" not in err


def test_simulate_refuses_the_window_for_the_reference(short):
    with pytest.raises(ValueError, match="exudyn' only"):
        simulate(short, "cosim", dynamic_spans=(2, 3))


@pytest.mark.parametrize("kwargs, text", [
    (dict(dynamic_spans=(1.5, 3)), "dynamic_spans behind = 1.5; allowed: a whole number of spans >= 0"),
    (dict(dynamic_spans=(2, -1)), "dynamic_spans ahead = -1; allowed"),
    (dict(dynamic_spans="whole"), "dynamic_spans 'whole'; allowed: (behind, ahead), None or 'case'"),
    (dict(dynamic_spans=(2, 3), snapshot_every_s=0.1), "snapshot_every_s = 0.1 with dynamic_spans (2, 3)"),
])
def test_simulate_names_bad_window_input(short, kwargs, text):
    with pytest.raises(ValueError) as e:
        simulate(short, **kwargs)
    assert text in str(e.value) and "\n" not in str(e.value)


def test_cli_refuses_fractional_dynamic_spans(tmp_path, capsys):
    with pytest.raises(SystemExit) as e:
        main(["run", str(SHORT), "--out", str(tmp_path), "--dynamic-spans", "1.5", "3"])
    assert e.value.code == 2
    assert "--dynamic-spans must be a whole number, got '1.5'" in capsys.readouterr().err


def test_a_section_wholly_outside_the_window_carries_no_load():
    """Overlap case: with the window ending before section 1 begins, that section's
    contact wire has no dynamic DOFs; the model builds without loads for it and the
    run on section 0 goes through with all the force on section 0's wire."""
    from pantoexu.passage import quasi_static_contact, solver_inputs

    st = initialise(load_case(ROOT / "tests" / "data" / "short_overlap.toml"))
    first_s1 = min(st.mesh.node_s_m[c.nodes].min() for c in st.mesh.cw_chains()[1:])
    w = window_state(st, -np.inf, first_s1 - 5.0)
    pant, pas = solver_inputs(st, start_m=2.0, end_m=30.0)
    model = MonolithicModel(w, start_m=2.0, end_m=30.0, start=RunStart.from_contact(quasi_static_contact(st, pant, pas, 2.0)))
    assert model.contact.wire_loads[1] == [] and len(model.contact.wire_loads[0]) == 12
    run = model.simulate()
    assert np.all(run.wire_force[:, 1] == 0.0) and run.wire_force[:, 0].min() > 0.0


def test_a_window_out_of_dropper_slots_is_run_again_with_more(short):
    """A window's model has WindowOptions.dropper_slots load slots for slack droppers (each costs
    Exudyn two loads in every residual); one that needs more is run again from the same
    handover with twice as many, and the passage is the same as with enough from the start."""
    ref = simulate(short, dynamic_spans=(1, 1))
    assert ref.info["max_slack_droppers"] >= 3  # so that one slot is not enough
    made = []
    run = simulate(short, dynamic_spans=(1, 1), window_options=WindowOptions(dropper_slots=1),
                   on_build=lambda model: made.append(model.options.droppers.slots))
    assert made[0] == 1 and max(made) >= 4 and len(made) > run.info["dynamic_spans"]["windows"]
    assert np.array_equal(run.force, ref.force) and np.array_equal(run.arm_dz, ref.arm_dz)


def test_a_windows_model_is_freed_when_the_next_one_takes_over(short):
    """A window's model lets go of its Exudyn user functions after its run, so that it is
    freed as soon as the next window's model replaces it (not kept until Python's cyclic
    collector runs: the memory the old systems held slowed every next factorisation)."""
    made = []
    gc.disable()
    try:
        run = simulate(short, dynamic_spans=(1, 1), on_build=lambda model: made.append(weakref.ref(model)))
        alive = sum(ref() is not None for ref in made)
    finally:
        gc.enable()
    assert run.info["dynamic_spans"]["windows"] == len(made) > 2
    assert alive == 0


def test_a_model_out_of_dropper_slots_stops_with_a_message(short):
    with pytest.raises(DropperSlotsFull, match=r"more than 1 droppers slack at once near t = \d"):
        MonolithicModel(short, options=ModelOptions(droppers=DropperOptions(slots=1))).simulate()
    with pytest.raises(ValueError, match=r"DropperOptions.slots = 0; allowed: a whole number >= 1"):
        DropperOptions(slots=0)
