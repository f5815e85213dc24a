"""The monolithic Exudyn model on short cases that run in CI time."""
import dataclasses
from dataclasses import replace
import math

import numpy as np
import pytest

from pantoexu import initialise, load_case, statistics
from pantoexu.monolithic import MonolithicModel, RunStart
from pantoexu.options import JacobianPolicy, ModelOptions
from pantoexu.pantographs import model_of
from pantoexu.passage import plan_passage, quasi_static_contact
from conftest import ROOT

# the joints' rows and the Jacobian re-aligned at every step
EVERY_STEP = ModelOptions(jacobian=JacobianPolicy(turn_rad=0.0, min_steps=1, end_turn_rad=0.0))

SHORT = ROOT / "tests" / "data" / "short_straight.toml"
CURVE = ROOT / "tests" / "data" / "short_curve.toml"


def _state(path, speed_kmh=None, **pant):
    case = load_case(path)
    if speed_kmh is not None:
        case = dataclasses.replace(case, run=dataclasses.replace(case.run, speed_kmh=speed_kmh))
    if pant:
        case = dataclasses.replace(case, pantographs=(dataclasses.replace(case.pantograph, **pant),))
    return initialise(case)


@pytest.fixture(scope="module")
def short_state():
    return _state(SHORT)


@pytest.fixture(scope="module")
def short_run(short_state):
    return MonolithicModel(short_state).simulate()


def test_base_follows_the_track_and_the_masses_stay_on_its_normal():
    """On the canted curve the base point follows the track and each mass stays on the
    line base + z zeta(t) (the prismatic joint), while the frame yaws by 0.01 rad. The
    base's velocity is prescribed, its position integrated (dynamics.base_motion):
    it is off the track's by 3.8e-9 m after these 15 m (5.4e-8 m after the case's
    whole 210 m)."""
    import exudyn as exu

    st = _state(CURVE)
    m = MonolithicModel(st, start_m=60.0, end_m=75.0)
    run = m.simulate()
    r, A = m.pantograph.base_pose()
    r_exp, A_exp = st.track.pose(run.s[-1], [0.0, 0.0, st.case.pantograph.roof_height_m])
    assert np.linalg.norm(r - r_exp) < 1e-8
    assert np.abs(A - A_exp).max() < 1e-9
    for b in m.pantograph.bodies:
        p = np.array(m.mbs.GetNodeOutput(m.mbs.GetObject(b)["nodeNumber"], exu.OutputVariableType.Position))
        assert np.abs(A[:, :2].T @ (p - r)).max() < 1e-9
    # the frame is really canted: zeta leans 150 mm / 1.5 m towards the centre
    assert math.isclose(A[:, 1] @ np.cross([0, 0, 1.0], A[:, 0]) / np.linalg.norm(np.cross([0, 0, 1.0], A[:, 0])),
                        math.cos(math.asin(0.1)), rel_tol=1e-9)


def _curve_state(*segments):
    """The short curve case's catenary on other track segments (pantoexu.case.Segment)."""
    case = load_case(CURVE)
    return initialise(dataclasses.replace(case, track=dataclasses.replace(case.track, segments=segments)))


def test_held_joint_rows_give_the_joint_along_the_turning_zeta():
    """On a transition zeta turns by 3.8e-5 rad per step. The joints' rows are held
    between Jacobian refreshes (every ~1e-3 rad, at most every JACOBIAN_MIN_STEPS), with
    offsets and turn loads that keep the joint along zeta(t): the contact force matches a
    run whose rows (and Jacobian) are re-aligned every step to 3e-4 N (measured: 1.1e-4 N
    with a refresh every 100 steps, 3.4e-5 N every 25), and the held run keeps one solve
    per step. Without the turn loads the difference is 0.28 N, without the smoothed joint
    accelerations (the multipliers then alternate) 0.0039 N, without the offsets 320 N
    (the stage springs' rest offsets turn with zeta(t), the masses' lines would not). The
    kept Jacobian stays right between refreshes: 2.003 residuals per step (2.033 with
    stage springs along the points' line, Exudyn's SpringDamper, whose Jacobian turns with
    zeta)."""
    from pantoexu.case import Segment

    st = _curve_state(Segment("clothoid", 220.0, 1500.0, 150.0))  # into R = 1500 m, 150 mm cant
    held = MonolithicModel(st, start_m=80.0, end_m=110.0)
    run = held.simulate()
    every = MonolithicModel(st, start_m=80.0, end_m=110.0, options=EVERY_STEP)
    ref = every.simulate()
    steps = len(run.t) - 1
    assert every.jacobian_refreshes == steps and held.jacobian_refreshes < steps / 20
    assert np.abs(run.force - ref.force).max() < 3e-4
    assert held.residual_calls / steps < 2.02


def test_the_user_functions_views_are_exudyns_state_after_a_run():
    """The user functions read Exudyn's state through views bound once per run
    (dynamics.views.StateViews): Exudyn 1.13.6 updates its state in place, so after
    the run the views still are its coordinates, velocities, accelerations and multipliers."""
    st = initialise(load_case(CURVE))
    model = MonolithicModel(st, start_m=60.0, end_m=62.0)
    model.simulate()
    sd = model.mbs.systemData
    v = model.views
    for view, now in ((v.q, sd.GetODE2Coordinates(copy=False)), (v.v, sd.GetODE2Coordinates_t(copy=False)),
                      (v.a, sd.GetODE2Coordinates_tt(copy=False)), (v.lam, sd.GetAECoordinates(copy=False))):
        assert np.shares_memory(view, now) and np.array_equal(view, now)


def test_a_refresh_due_shortly_before_the_models_end_is_skipped():
    """On the circular curve (R = 1500 m, 150 mm cant) zeta turns 1e-3 rad in ~180 steps.
    A model over 300 steps would refresh its rows once; it skips that refresh (a window's
    model ends so, and the next starts aligned) because the rows stay within
    JacobianPolicy.end_turn_rad of zeta to its end. The contact force stays within 5e-5 N of a
    run whose rows are re-aligned every step (measured: 7.1e-6 N skipped, 5.2e-6 N with
    the refresh), at the same residuals per step."""
    st = initialise(load_case(CURVE))
    skipped = MonolithicModel(st, start_m=60.0, end_m=85.0)
    run = skipped.simulate()
    policy = JacobianPolicy()
    no_skip = ModelOptions(jacobian=replace(policy, end_turn_rad=policy.turn_rad))
    refreshed = MonolithicModel(st, start_m=60.0, end_m=85.0, options=no_skip)
    refreshed.simulate()
    ref = MonolithicModel(st, start_m=60.0, end_m=85.0, options=EVERY_STEP).simulate()
    assert skipped.jacobian_refreshes == 0 and refreshed.jacobian_refreshes == 1
    assert np.abs(run.force - ref.force).max() < 5e-5
    assert skipped.residual_calls <= refreshed.residual_calls


def test_joint_multipliers_do_not_alternate_along_a_curve():
    """Trapezoidal rule, index-3 joints: the multipliers carry an undamped step-to-step
    alternation. Into and along a circular curve it was pumped up (to 585 N on the head
    within 100 m here) and made the kept Jacobian's single solve leave a residual:
    2.48 residuals per step and 61 refused predictions. With the joints' accelerations
    smoothed it dies out after the spike at the transition's end (roll-rate kink):
    under 5 N, one solve per step (2.0025 residuals per step; 2.059 with Exudyn's
    SpringDamper for the stages, its Jacobian stale as zeta turns), no refused prediction."""
    from pantoexu.case import Segment

    st = _curve_state(Segment("clothoid", 60.0, 1500.0, 150.0), Segment("circular", 160.0, 1500.0, 150.0))
    m = MonolithicModel(st, start_m=50.0, end_m=150.0)
    lam = []
    hold = m.pantograph.hold_joints

    def record(views, zeta):
        hold(views, zeta)
        ae = m.mbs.systemData.GetAECoordinates()
        lam.append(ae[m.pantograph.line_ae_xy].ravel())

    m.pantograph.hold_joints = record
    run = m.simulate()
    steps = len(run.t) - 1
    lam = np.array(lam)
    alternation = np.abs(lam[2:] - 2 * lam[1:-1] + lam[:-2]).max(axis=1) / 4
    circle = int(20.0 / (st.case.run.speed_kmh / 3.6 * run.dt_s))  # 10 m past the curve's start
    assert alternation[:circle].max() > 100.0  # the kink really excites it
    assert alternation[circle:].max() < 5.0
    assert m.residual_calls / steps < 2.02 and m.predictions_refused == 0


def test_held_rows_are_released_where_the_track_stops_turning():
    """A transition back to straight track: where zeta stops turning the rows are
    aligned with it again (no offsets or turn loads left set), and the masses stay on
    the base's normal line to round-off on the straight."""
    import exudyn as exu
    from pantoexu.case import Segment

    st = _curve_state(Segment("clothoid", 110.0, 1500.0, 150.0), Segment("clothoid", 55.0, math.inf, 0.0),
                      Segment("straight", 55.0))
    m = MonolithicModel(st, start_m=150.0, end_m=180.0)
    m.simulate()
    r, A = m.pantograph.base_pose()
    assert not m.pantograph.holding and np.abs(m.pantograph.rows @ A[:, 2]).max() < 1e-15
    for b in m.pantograph.bodies:
        p = np.array(m.mbs.GetNodeOutput(m.mbs.GetObject(b)["nodeNumber"], exu.OutputVariableType.Position))
        assert np.abs(A[:, :2].T @ (p - r)).max() < 1e-12


def test_pantograph_on_rigid_wire_settles_to_the_static_force():
    """Start with the upper stages preloaded for 0.7 F0 (their springs' free lengths
    shifted): against the rigid wire the pantograph settles where
    F = Fs - k1 * dz1, dz1 = (F - 0.7 F0)(1/k2 + 1/k3) is the rise of m1 as the stage
    springs take their static loads, Fs the static force at the start (F0 less the frame
    spring's share of the wire's sag below the working height); so
    F = (Fs + 0.7 F0 k1 c) / (1 + k1 c)."""
    st = _state(SHORT, speed_kmh=0.36)  # 0.1 m/s: the wire shape hardly changes
    m = MonolithicModel(st, dt_s=2e-3, start_m=100.0, end_m=100.6,
                        start=RunStart.rigid_wire(preload_force_N=0.7 * st.case.pantograph.static_force_N))
    run = m.simulate()
    F0, Fs = st.case.pantograph.static_force_N, m.start.contact.force_N
    assert abs(run.force[0] - Fs) < 1e-6  # placed on the wire with the penetration Fs / K
    assert 0.0 < Fs - F0 < 0.1 * F0  # the wire sags there: the frame spring adds k1 x the sag
    assert np.ptp(run.force[: len(run.force) // 3]) > 0.1 * F0  # really disturbed
    tail = run.force[-len(run.force) // 6:]
    p = st.case.pantograph
    c = 1 / p.k2_N_per_m + 1 / p.k3_N_per_m
    expected = (Fs + 0.7 * F0 * p.k1_N_per_m * c) / (1 + p.k1_N_per_m * c)
    assert abs(tail.mean() - expected) < 0.005 * F0
    assert abs(expected - Fs) > 0.005 * F0  # the test can tell the two apart


def test_pantograph_frequency_response_matches_transfer_function():
    """Harmonic force on the head, base at rest: amplitude and phase of the head motion
    against X3/F3 of the three-mass model."""
    st = _state(SHORT, speed_kmh=0.0036)
    pant = model_of(st.case.pantograph)
    freqs = np.array([1.5, 6.0, 14.0])
    amp = 20.0

    def load(t):
        return amp * np.sin(2 * np.pi * freqs * t).sum()

    dt = 1e-3
    m = MonolithicModel(st, dt_s=dt, start_m=100.0, end_m=100.0 + 5.0 * 0.001, start=RunStart.under_head_load(load))
    zs = []
    base_step = m.settings.timeIntegration.numberOfSteps

    m_record = m._record

    def record(t):
        m_record(t)
        zs.append(float(m.pantograph.head_displacement() @ m.pantograph.motion.frame_at(t)[:, 2]))
    m._record = record
    run = m.simulate()
    assert len(zs) == base_step + 1
    t = run.t
    z = np.array(zs)
    keep = t > 3.0
    basis = [np.ones(keep.sum())]
    for f in freqs:
        basis += [np.sin(2 * np.pi * f * t[keep]), np.cos(2 * np.pi * f * t[keep])]
    coef, *_ = np.linalg.lstsq(np.array(basis).T, z[keep], rcond=None)
    H = pant.frequency_response(freqs)
    for i, f in enumerate(freqs):
        measured = (coef[1 + 2 * i] + 1j * coef[2 + 2 * i]) / amp  # response to amp * sin
        assert abs(abs(measured) / abs(H[i]) - 1) < 0.01, f
        assert abs(np.angle(measured / H[i])) < math.radians(1.5), f


def test_low_speed_mean_force_equals_quasi_static_value():
    """At 3.6 km/h the contact force follows F0 - k1 * (static rise of the head)."""
    st = _state(SHORT, speed_kmh=3.6)
    m = MonolithicModel(st, dt_s=2e-3, start_m=80.0, end_m=82.0)
    run = m.simulate()
    pant = model_of(st.case.pantograph)
    pas = plan_passage(st, 2e-3, 80.0, 82.0)
    s = np.linspace(80.0, 82.0, 5)
    qs = np.array([quasi_static_contact(st, pant, pas, x).force_N for x in s])
    assert qs.max() - qs.min() < 0.05 * qs.mean()
    assert abs(run.force.mean() - qs.mean()) < 0.01 * qs.mean()
    assert abs(qs.mean() - pant.F0) > 1.0  # the elastic wire makes a measurable difference


def test_droppers_slacken_when_the_uplift_is_raised():
    def max_slack(F0):
        st = _state(SHORT, static_force_N=F0)
        return MonolithicModel(st, start_m=70.0, end_m=120.0).simulate().info["max_slack_droppers"]
    low, high = max_slack(60.0), max_slack(400.0)
    assert high >= low + 3, (low, high)


def test_statistics_of_the_short_run(short_run):
    s = statistics(short_run)
    cf = s.contact_force_N
    assert 120 < cf.mean < 200 and 5 < cf.std < 80
    assert cf.stat_max == pytest.approx(cf.mean + 3 * cf.std)
    assert s.strip_sweep_m.max > 0.15 and s.strip_sweep_m.min < -0.15
    assert len(s.steady_arm_uplift_m) == 3 and all(0 < a.uplift_m < 0.2 for a in s.steady_arm_uplift_m)


def test_same_case_gives_the_same_numbers_twice(short_state, short_run):
    again = MonolithicModel(short_state).simulate()
    assert np.array_equal(again.force, short_run.force)
    assert np.array_equal(again.arm_dz, short_run.arm_dz)


@pytest.mark.validation
def test_pantograph_stays_on_a_long_curve():
    """Regression for the rotation-node finding (notes/dynamics.md): 15 s on R = 1500 m
    against the rigid wire; rotation-vector nodes ran away at 14.3 s. About 2 minutes."""
    st = _state(CURVE, speed_kmh=52.0)
    run = MonolithicModel(st, start=RunStart.rigid_wire()).simulate()
    assert run.t[-1] > 14.9
    assert np.all(run.force > 0.5 * st.case.pantograph.static_force_N)


def test_contact_loads_exist_only_along_the_passage(short_state):
    """Load markers are made for the contact-wire coordinates along the passage (with
    options.ModelOptions.marker_margin_m beyond its ends), not for the whole wire; a
    contact on an element without them stops the run with a message instead of dropping
    its loads."""
    from pantoexu.contact import ContactPoint
    from pantoexu.passage import SimulationError

    m = MonolithicModel(short_state, start_m=95.0, end_m=100.0)
    wire = m.passage.wires[0]
    marks = m.contact.wire_markers[0]
    has = (marks >= 0).any(axis=1)
    x = wire.x0[:, 0]
    assert has[(x > 90.0) & (x < 105.0)].all()
    beyond = m.options.marker_margin_m + m.options.marker_reach_m + 1.0
    assert not has[(x < 95.0 - beyond) | (x > 100.0 + beyond)].any()
    far = int(np.flatnonzero(x < 60.0)[-1])
    cp = ContactPoint(far, 0.5, 0.0, -1e-3, 50.0, np.zeros(3), np.ones(12), True)
    with pytest.raises(SimulationError, match="outside the stretch"):
        m.contact.apply([cp], np.array([0.0, 0.0, 1.0]), m.pantograph.strip_forces)


def test_users_sensors_through_the_hook_read_the_models_coordinates(short_state):
    """A sensor on the head and one on the contact wire's coordinate that locate() finds,
    added by on_build before the model is assembled, record what the model's own state
    holds; a sensor Exudyn refuses is the user's item error, not a failed run."""
    import exudyn as exu
    from exudyn.utilities import SensorBody, SensorNode

    from pantoexu.errors import UserItemError

    made = {}

    def hook(model):
        made["wire"] = model.catenary.locate(58.0, "contact", 2)
        made["head"] = model.mbs.AddSensor(SensorBody(bodyNumber=model.pantograph.bodies[2], storeInternal=True,
                                                      outputVariableType=exu.OutputVariableType.Position))
        made["node"] = model.mbs.AddSensor(SensorNode(nodeNumber=made["wire"].node, storeInternal=True,
                                                      outputVariableType=exu.OutputVariableType.Coordinates))
    m = MonolithicModel(short_state, start_m=57.0, end_m=59.0, on_build=hook)
    m.simulate()
    wire = made["wire"]
    q = m.mbs.systemData.GetODE2Coordinates()
    index = m.catenary.gidx[wire.dof]  # known once assembled (located before: wire.index is -1)
    assert abs(wire.s_m - 58.0) < 0.5 and wire.index == -1 and index >= 0
    assert m.catenary.locate(58.0, "contact", 2).index == index
    assert m.catenary.locate(58.0, "contact", "z").dof == wire.dof  # the global vertical: the node's z
    node = m.mbs.GetSensorStoredData(made["node"])
    assert node[-1, 1 + wire.coordinate] == q[index]
    head = m.mbs.GetSensorStoredData(made["head"])
    assert np.allclose(head[-1, 1:], m.pantograph.head(q))
    assert abs(wire.axis[2]) > 0.99  # the vertical DOF of a wire node: its axis is (nearly) vertical

    def bad(model):
        c = model.catenary.locate(58.0, "contact", 2)
        model.mbs.AddSensor(SensorNode(nodeNumber=c.node, outputVariableType=exu.OutputVariableType.Position))
    with pytest.raises(UserItemError, match="OutputVariableType 'Position' is not available"):
        MonolithicModel(short_state, start_m=57.0, end_m=59.0, on_build=bad)
    with pytest.raises(ValueError, match="is held"):
        MonolithicModel(short_state, start_m=57.0, end_m=59.0,
                        on_build=lambda model: model.catenary.locate(0.0, "contact", 0))
