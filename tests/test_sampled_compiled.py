"""The compiled sampled loop: simulate_sampled(_batch)(engine='compiled') against numpy.

A compiled run takes the steps of the numpy engine's solve_ivp per sample
interval (the kernel's RK45 is scipy's step for step), so the two agree to
rounding, far inside 1e-7; a compiled batch integrates each run on its own,
so its run i equals simulate_sampled of run i's values (the numpy batch, one
flat solve with the tolerances divided by sqrt(N), agrees to its tolerance).
No wall-clock assertions: benchmarks/bench_loops.py times the engines.
"""

import sys

import control as ct
import numpy as np
import pytest

import auv_control.simulation._hybrid_kernel as hybrid_kernel
import auv_control.simulation.hybrid as hybrid_module
from auv_control import (
    Block,
    RemusParameters,
    SimulationError,
    ismc_controller,
    remus6dof_depth_controller,
    remus6dof_plant,
    remus6dof_speed_controller,
    remus6dof_trim,
    remus_steering_plant,
    rudder_actuator,
    simulate_sampled,
    simulate_sampled_batch,
    smc_controller,
    steering_plant,
    thrust_actuator,
)
from auv_control.blocks.protocol import ModelRangeError

pytestmark = pytest.mark.skipif(not hybrid_kernel.compiled_available(),
                                reason="the compiled engine needs numba")

TOL = 1e-7


def _same(a, b):
    """Two simulate_sampled responses: equal labels, values within TOL."""
    assert (a.state_labels, a.output_labels, a.input_labels) == (
        b.state_labels, b.output_labels, b.input_labels)
    assert (a.samples.state_labels, a.samples.output_labels, a.samples.input_labels) == (
        b.samples.state_labels, b.samples.output_labels, b.samples.input_labels)
    np.testing.assert_array_equal(a.time, b.time)
    for x, y in [(a.states, b.states), (a.outputs, b.outputs), (a.inputs, b.inputs),
                 (a.samples.outputs, b.samples.outputs), (a.samples.states, b.samples.states),
                 (a.samples.inputs, b.samples.inputs)]:
        assert x.shape == y.shape
        np.testing.assert_allclose(x, y, rtol=0, atol=TOL)
    assert a.params == b.params
    assert (a.period, a.delay, a.delay_time) == (b.period, b.delay, b.delay_time)


def _both(*args, **kwargs):
    return (simulate_sampled(*args, engine="numpy", **kwargs),
            simulate_sampled(*args, engine="compiled", **kwargs))


# -- (a) the paper's steering plant under the SMC ------------------------------------------
@pytest.mark.parametrize("delay", [0, 1])
def test_the_papers_sampled_smc_compiled_equals_numpy(delay):
    _same(*_both(steering_plant(), smc_controller(), 8.0, period=0.05, delay=delay,
                 x0=[0, 0, 1.0], psi_d=0.2, d=30.0))


def test_a_disturbance_on_the_times_and_a_callable_reference_compile():
    # d varies on T (a table in the kernel); psi_d a callable (read at the samples only);
    # a fraction of a period of delay.
    times = np.linspace(0.0, 6.0, 601)
    _same(*_both(steering_plant(), smc_controller(), times, period=0.05, delay_time=0.07,
                 x0=[0, 0, 1.0], psi_d=lambda t: 0.1 * np.sin(t), d=40.0 * np.sin(2 * times)))


def test_a_compiled_batch_of_different_gains_equals_numpy_run_by_run():
    eps, d = np.array([0.5, 1.0, 2.0]), np.array([0.0, 30.0, -30.0])
    kw = dict(period=0.05, x0=[0, 0, 1.0], delay=1)
    res = simulate_sampled_batch(steering_plant(), smc_controller(), 6.0, engine="compiled",
                                 params={"eps": eps}, d=d, **kw)
    ref = simulate_sampled_batch(steering_plant(), smc_controller(), 6.0, engine="numpy",
                                 params={"eps": eps}, d=d, **kw)
    assert res.engine == "compiled" and ref.engine == "numpy"
    assert (res.state_labels, res.output_labels, res.command_labels) == (
        ref.state_labels, ref.output_labels, ref.command_labels)
    np.testing.assert_array_equal(res.sample_time, ref.sample_time)
    for i in range(eps.size):
        one = simulate_sampled(steering_plant(), smc_controller(), 6.0, engine="numpy",
                               params={"eps": eps[i]}, d=d[i], **kw)
        np.testing.assert_allclose(res.states[i], one.states[:3], rtol=0, atol=TOL)
        np.testing.assert_allclose(res.commands[i], one.samples.outputs, rtol=0, atol=TOL)
        for k, label in enumerate(one.output_labels):
            np.testing.assert_allclose(res.outputs[label][i], one.outputs[k], rtol=0, atol=TOL)
    # The numpy batch (one flat solve, tolerances / sqrt(N)): within its tolerance.
    np.testing.assert_allclose(res.states, ref.states, rtol=0, atol=1e-5)


# -- (b) the REMUS 100 steering plane behind its fin, under the ISMC -------------------------
def _remus():
    model = RemusParameters.prestero()
    return (remus_steering_plant(model, 1.5),
            ismc_controller(model, a1=0.3, a2=0.02, beta=0.1, eps=0.05, u0=1.5, wrap=True),
            rudder_actuator())


def test_the_finned_remus_ismc_compiled_equals_numpy_one_run_and_a_batch():
    plant, ismc, fin = _remus()
    kw = dict(period=0.1, actuator=fin, x0=[0, 0, 0.5])
    _same(*_both(plant, ismc, 10.0, psi_d=0.3, **kw))
    beta = np.array([0.05, 0.1, 0.2])
    res = simulate_sampled_batch(plant, ismc, 10.0, engine="compiled", params={"beta": beta},
                                 **kw)
    for i in range(beta.size):
        one = simulate_sampled(plant, ismc, 10.0, engine="numpy", params={"beta": beta[i]},
                               **kw)
        np.testing.assert_allclose(res.states[i], one.states[:len(res.state_labels)], rtol=0,
                                   atol=TOL)
        np.testing.assert_allclose(res.commands[i], one.samples.outputs, rtol=0, atol=TOL)


# -- (c) the 6-DOF REMUS, three autopilots, three actuators ---------------------------------
PLANT6 = remus6dof_plant()
LIMIT6 = PLANT6.params["delta_max"]
U6 = float(remus6dof_trim(PLANT6).states[0])


def _six_dof():
    actuators = [rudder_actuator(name="rudder", input="delta_c", output="delta_r",
                                 max_angle=LIMIT6),
                 rudder_actuator(name="stern", input="delta_s_c", output="delta_s",
                                 max_angle=LIMIT6),
                 thrust_actuator()]
    controllers = [ismc_controller(RemusParameters.prestero(), u0=U6, a1=0.3, a2=0.02,
                                   beta=0.1, eps=0.05, max_angle=LIMIT6),
                   remus6dof_depth_controller(), remus6dof_speed_controller()]
    return controllers, actuators


@pytest.mark.parametrize("delay", [0, 1])
def test_the_six_dof_under_three_autopilots_compiled_equals_numpy(delay):
    controllers, actuators = _six_dof()
    inputs = {"psi_d": 0.3, "z_d": 2.0, "u_d": U6}
    T = np.arange(0.0, 8.0 + 1e-9, 0.05)
    _same(*_both(PLANT6, controllers, T, period=0.05, delay=delay, actuator=actuators,
                 inputs=inputs))
    if delay:
        return
    z_d = np.array([0.0, 1.0, 3.0])
    res = simulate_sampled_batch(PLANT6, controllers, T, period=0.05, actuator=actuators,
                                 inputs={**inputs, "z_d": z_d}, engine="compiled")
    for i in range(z_d.size):
        one = simulate_sampled(PLANT6, controllers, T, period=0.05, actuator=actuators,
                               inputs={**inputs, "z_d": z_d[i]}, engine="numpy")
        np.testing.assert_allclose(res.states[i], one.states[:len(res.state_labels)], rtol=0,
                                   atol=TOL)
        np.testing.assert_allclose(res.commands[i], one.samples.outputs, rtol=0, atol=TOL)


def _beyond_one(t, x, u, p):
    if np.any(np.abs(np.asarray(x[0])) > 1.0):
        raise ModelRangeError("|y| beyond 1, out of the model's range")


LAG_PLANT = Block("lag", ["f"], ["y"], states=["y"], update=lambda t, x, u, p: [u[0] - x[0]],
                  check=_beyond_one)
PUSH = Block("push", ["y", "y_d"], ["f"], output=lambda t, x, u, p: [p["k"] * (u[1] - u[0])],
             params={"k": 2.0})


def test_the_plants_range_check_is_called_by_both_engines():
    # Pushed towards y_d = 2, the lag passes 1: its check refuses the state (numpy: in the
    # right-hand side; compiled: on the output times after the run).
    for engine in ("numpy", "compiled"):
        with pytest.raises(SimulationError, match="out of the model's range"):
            simulate_sampled(LAG_PLANT, PUSH, 5.0, period=0.05, inputs={"y_d": 2.0},
                             engine=engine)
    _same(*_both(LAG_PLANT, PUSH, 5.0, period=0.05, inputs={"y_d": 0.5}))


# -- the engine argument --------------------------------------------------------------------
def test_the_engine_argument_is_checked_and_named():
    args = (steering_plant(), smc_controller(), 1.0)
    with pytest.raises(ValueError, match="engine must be one of 'auto', 'compiled', 'numpy'"):
        simulate_sampled(*args, period=0.05, engine="fast")
    with pytest.raises(ValueError, match="engine must be one of"):
        simulate_sampled_batch(*args, period=0.05, engine="numba")
    with pytest.raises(ValueError, match=r"method='LSODA' \(it integrates with RK45\)"):
        simulate_sampled(*args, period=0.05, engine="compiled", method="LSODA")
    with pytest.raises(ValueError, match="solver option 'first_step'"):
        simulate_sampled_batch(*args, period=0.05, engine="compiled", first_step=1e-3)
    with pytest.raises(ValueError, match="a callable 'd', which feeds the plant side"):
        simulate_sampled(*args, period=0.05, engine="compiled", d=lambda t: 1.0)
    pd = ct.nlsys(None, lambda t, x, u, p: [-20.0 * u[0]], inputs=["psi"], outputs=["tau"],
                  name="pd")
    with pytest.raises(ValueError, match="python-control system, not a Block"):
        simulate_sampled(*args[:1], pd, 1.0, period=0.05, engine="compiled")
    # The numpy engine keeps forwarding the solver options to solve_ivp.
    res = simulate_sampled(*args, period=0.05, engine="numpy", method="DOP853")
    assert res.states.shape[1] == 101


def test_auto_compiles_a_long_loop_and_falls_back_where_it_cannot(monkeypatch):
    monkeypatch.setattr(hybrid_module, "AUTO_COMPILED_SAMPLES", 1)
    kw = dict(period=0.05, x0=[[0, 0, 1.0], [0, 0, -1.0]])
    assert simulate_sampled_batch(steering_plant(), smc_controller(), 2.0,
                                  **kw).engine == "compiled"
    # a solver option, a method or a callable disturbance the kernel does not take: numpy
    assert simulate_sampled_batch(steering_plant(), smc_controller(), 2.0, method="RK23",
                                  **kw).engine == "numpy"
    assert simulate_sampled_batch(steering_plant(), smc_controller(), 2.0, d=lambda t: 0.0,
                                  **kw).engine == "numpy"
    monkeypatch.setattr(hybrid_module, "AUTO_COMPILED_SAMPLES", 10**9)
    assert simulate_sampled_batch(steering_plant(), smc_controller(), 2.0,
                                  **kw).engine == "numpy"


def test_without_numba_auto_runs_numpy_and_compiled_says_why(monkeypatch):
    monkeypatch.setattr(hybrid_module, "AUTO_COMPILED_SAMPLES", 1)
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba fails
    res = simulate_sampled_batch(steering_plant(), smc_controller(), 1.0, period=0.05)
    assert res.engine == "numpy"
    one = simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05,
                           x0=[0, 0, 1.0])
    assert one.states.shape == (3, 101)
    with pytest.raises(ValueError, match="needs numba"):
        simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05,
                         engine="compiled")


def test_a_diverging_compiled_run_is_named():
    # Run 1 pushes the lag away from y_d: y grows like exp(t) past the bound.
    lag = Block("lag", ["f"], ["y"], states=["y"], update=lambda t, x, u, p: [u[0] - x[0]])
    for engine in ("numpy", "compiled"):
        with pytest.raises(SimulationError, match="run 1"):
            simulate_sampled_batch(lag, PUSH, 10.0, period=0.05, x0=[0.1],
                                   inputs={"y_d": 0.5}, params={"k": np.array([2.0, -2.0])},
                                   limit=1e2, engine=engine)
