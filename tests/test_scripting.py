"""Scripting as an Exudyn user does: items of one's own through on_build, on one time line
through the moving window, the output settings in the hook, and what a load of one's own
costs."""
import exudyn as exu
import numpy as np
import pytest
from exudyn.utilities import LoadForceVector, SensorBody

import pantoexu
from pantoexu.errors import UserItemError
from pantoexu.monolithic import MonolithicModel
from pantoexu.results import filtered_force

SHORT = "tests/data/short_straight.toml"


@pytest.fixture(scope="module")
def state():
    return pantoexu.initialise(pantoexu.load_case(SHORT))


def step_load_and_head_sensor(model):
    """A 40 N upward step load on the head at the passage's t = 1 s, and a sensor on the
    head every step."""
    def step(mbs, t, load):
        return [0.0, 0.0, 40.0] if t >= 1.0 else [0.0, 0.0, 0.0]
    model.mbs.AddLoad(LoadForceVector(markerNumber=model.pantograph.head_marker, loadVector=[0, 0, 0],
                                      loadVectorUserFunction=step))
    model.mbs.AddSensor(SensorBody(bodyNumber=model.pantograph.bodies[-1], storeInternal=True, name="head",
                                   outputVariableType=exu.OutputVariableType.Position))
    model.settings.solution.sensors.writePeriod = model.passage.dt_s


def test_user_functions_and_sensors_see_the_passage_time_in_every_window(state):
    """The step load fires at t = 1 s in the whole line and in the moving window (1, 1)
    alike: the mean filtered force over 1.1-1.5 s agrees within 0.2 % and is 40 N x the
    head's share above the run without it; the head's sensor is one series over the
    passage, its time the run's, its height within 0.5 mm of the whole line's."""
    runs = {spans: pantoexu.simulate(state, dynamic_spans=spans, on_build=step_load_and_head_sensor)
            for spans in (None, (1, 1))}
    plain = pantoexu.simulate(state, dynamic_spans=(1, 1))
    mask = (plain.t >= 1.1) & (plain.t <= 1.5)
    whole, window = (filtered_force(runs[k])[mask].mean() for k in (None, (1, 1)))
    assert abs(window / whole - 1) < 2e-3
    assert window - filtered_force(plain)[mask].mean() > 30.0  # the load fired (40 N, the head's share)
    a, b = runs[None].sensors["head"], runs[(1, 1)].sensors["head"]
    assert a.shape == b.shape == (len(plain.t), 4)
    assert np.allclose(b[:, 0], runs[(1, 1)].t, atol=1e-9) and np.all(np.diff(b[:, 0]) > 0)
    assert np.abs(a[:, 3] - b[:, 3]).max() < 5e-4
    assert plain.sensors == {}


def test_the_hook_sets_output_settings_and_not_the_numerics(state):
    """The hook may set the sensors' write period (and other output); a change to the
    solver's settings is refused in one line naming it."""
    def output(model):
        model.settings.solution.sensors.writePeriod = 2 * model.passage.dt_s
        model.mbs.AddSensor(SensorBody(bodyNumber=model.pantograph.bodies[-1], storeInternal=True, name="head",
                                       outputVariableType=exu.OutputVariableType.Position))
    run = MonolithicModel(state, start_m=57.0, end_m=60.0, on_build=output).simulate()
    assert np.allclose(np.diff(run.sensors["head"][:, 0]), 2 * run.dt_s)

    def numerics(model):
        model.settings.timeIntegration.newton.relativeTolerance = 1e-2
    with pytest.raises(UserItemError, match=r"^on_build changed model.settings.timeIntegration.newton."
                                            r"relativeTolerance, which sets the numerics") as e:
        MonolithicModel(state, start_m=57.0, end_m=60.0, on_build=numerics)
    assert "\n" not in str(e.value) and "solution, show" in str(e.value)


def test_a_load_of_ones_own_on_the_head_costs_no_extra_residual(state):
    """A constant 10 N on the head, plain or by a user function: the head's predicted step
    takes it in, so a step takes the same two residuals as without it (it took five)."""
    def plain(model):
        model.mbs.AddLoad(LoadForceVector(markerNumber=model.pantograph.head_marker, loadVector=[0, 0, 10.0]))

    def user(model):
        model.mbs.AddLoad(LoadForceVector(markerNumber=model.pantograph.head_marker, loadVector=[0, 0, 0],
                                          loadVectorUserFunction=lambda mbs, t, load: [0.0, 0.0, 10.0]))
    for hook in (None, plain, user):
        m = MonolithicModel(state, start_m=60.0, end_m=110.0, on_build=hook)
        m.simulate()
        assert m.residual_calls / m.passage.n_steps < 2.1 and m.predictions_refused == 0
