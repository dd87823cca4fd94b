import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_control import (
    SimulationError,
    SteeringParameters,
    closed_loop,
    ismc_controller,
    simulate,
    smc_controller,
    steering_derivatives,
    steering_plant,
)

# With X_udot = m and Y_r = 0 the sway equation decouples (v stays 0 from rest) and the
# yaw rate obeys the linear r' = ((Y_rdot u0 + N_r) r + tau + d) / (I_z - N_rdot).
DECOUPLED = SteeringParameters.paper().replace(X_udot=40.0, Y_r=0.0)
K = DECOUPLED.Y_rdot * DECOUPLED.u0 + DECOUPLED.N_r  # -74.7
M_R = DECOUPLED.I_z - DECOUPLED.N_rdot  # 8.35
T = np.linspace(0.0, 1.0, 101)


def _yaw_closed_form(t, moment, psi0=0.0):
    lam = -K / M_R
    r = moment / -K * (1.0 - np.exp(-lam * t))
    psi = psi0 + moment / -K * (t - (1.0 - np.exp(-lam * t)) / lam)
    return r, psi


def test_plant_alone_against_closed_form():
    resp = simulate(steering_plant(DECOUPLED), T, d=2.0, inputs={"tau": 5.0}, x0=[0, 0, 0.3])
    r, psi = _yaw_closed_form(T, 7.0, psi0=0.3)
    np.testing.assert_allclose(resp.outputs["v"], 0.0, atol=1e-12)
    np.testing.assert_allclose(resp.outputs["r"], r, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(resp.outputs["psi"], psi, rtol=1e-6, atol=1e-9)


def test_number_array_and_callable_inputs_agree():
    plant = steering_plant()
    as_number = simulate(plant, T, inputs={"tau": 3.0})
    as_array = simulate(plant, T, inputs={"tau": np.full(T.size, 3.0)})
    as_callable = simulate(plant, T, inputs={"tau": lambda t: 3.0})
    np.testing.assert_allclose(as_array.states, as_number.states, rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(as_callable.states, as_number.states, rtol=1e-9, atol=1e-12)


def test_callable_input_is_sampled_on_T():
    # A callable is sampled at T and interpolated linearly; against the exact input the
    # interpolation error of sin(w t) is at most (w dt)^2 / 8 of the response's size.
    plant = steering_plant(DECOUPLED)
    times = np.linspace(0.0, 1.0, 1001)
    resp = simulate(plant, times, d=lambda t: np.sin(5 * t))
    p = DECOUPLED.as_dict()
    exact = solve_ivp(lambda t, x: steering_derivatives(x, 0.0, np.sin(5 * t), p), (0, 1),
                      [0.0, 0.0, 0.0], t_eval=times, rtol=1e-12, atol=1e-14)
    bound = (5 * 1e-3) ** 2 / 8 * np.max(np.abs(exact.y[2]))
    np.testing.assert_allclose(resp.outputs["psi"], exact.y[2], rtol=0, atol=bound)


def test_final_time_as_a_number():
    resp = simulate(steering_plant(), 2.0)
    np.testing.assert_allclose(resp.time, np.linspace(0.0, 2.0, 201))


def test_x0_padding_and_names():
    loop = closed_loop(steering_plant(), ismc_controller())
    padded = simulate(loop, T, x0=[0, 0, 1.0])
    assert padded.states[:, 0].tolist() == [0.0, 0.0, 1.0, 0.0]
    named = simulate(loop, T, x0={"psi": 1.0, "ismc_z": -4.0})
    assert named.states[:, 0].tolist() == [0.0, 0.0, 1.0, -4.0]
    # z(0) = -a1 e1(0) / a2 starts the ISMC on its surface: no reaching phase.
    np.testing.assert_allclose(named.outputs["s"][0], 0.0, atol=1e-12)


def test_params_change_the_run_only():
    loop = closed_loop(steering_plant(), smc_controller())
    slow = simulate(loop, T, x0=[0, 0, 1.0], params={"a1": 0.5})
    fast = simulate(loop, T, x0=[0, 0, 1.0])
    assert slow.outputs["psi"][-1] > fast.outputs["psi"][-1] + 0.1
    assert loop.params["a1"] == 1.0
    assert slow.params == loop.params | {"a1": 0.5}
    assert fast.params == loop.params


def test_solver_options_pass_through():
    loop = closed_loop(steering_plant(), smc_controller())
    a = simulate(loop, T, x0=[0, 0, 1.0], method="LSODA", rtol=1e-9, atol=1e-11)
    b = simulate(loop, T, x0=[0, 0, 1.0], method="DOP853", rtol=1e-10, atol=1e-12)
    np.testing.assert_allclose(a.outputs["psi"], b.outputs["psi"], atol=1e-6)


def test_divergence_raises_simulation_error_with_time_and_state():
    unstable = steering_plant(SteeringParameters.paper().replace(N_r=500.0))
    with pytest.raises(SimulationError, match=r"at t = [0-9.]+ s") as info:
        simulate(unstable, np.linspace(0, 30, 31), inputs={"tau": 1.0})
    assert 0.0 < info.value.time < 30.0
    assert set(info.value.state) == {"v", "r", "psi"}
    assert info.value.hint


LOOP = closed_loop(steering_plant(), smc_controller())


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"system": "loop"}, TypeError, "system must be a python-control IO system"),
        ({"T": [0.0, 1.0, 1.0]}, ValueError, r"T must be strictly increasing; T\[1\] = 1.0"),
        ({"T": -1.0}, ValueError, "T must be a positive final time"),
        ({"T": [1.0]}, ValueError, "T must be a 1-D array of at least 2 times"),
        ({"T": [0.0, np.nan]}, ValueError, "T must hold finite times"),
        ({"x0": [0, 0, 1, 0, 0]}, ValueError, "x0 has 5 values but 'auv_loop' has 3 states"),
        ({"x0": {"phi": 1.0}}, ValueError, r"x0 has unknown name 'phi' \(did you mean 'psi'\?\)"),
        ({"x0": [np.inf]}, ValueError, "x0 must be finite"),
        ({"x0": "abc"}, TypeError, "x0 must be a sequence of numbers or a dict"),
        ({"x0": {"psi": "a"}}, TypeError, r"x0\['psi'\] must be a real number"),
        ({"params": {"N_R": -80.0}}, ValueError,
         r"params has unknown name 'N_R' \(did you mean 'N_r'\?\)"),
        ({"params": {"Y_vdot": 50.0}}, ValueError, "m - Y_vdot"),
        ({"params": {"beta": -1.0}}, ValueError, "beta must be > 0"),
        ({"params": [("beta", 1.0)]}, TypeError, "params must be a dict"),
        ({"inputs": {"tau": 1.0}}, ValueError, "inputs of 'auv_loop' has unknown name 'tau'"),
        ({"inputs": {"psi_d": 1.0}, "psi_d": 1.0}, ValueError, "psi_d is given twice"),
        ({"psi_d": np.zeros(7)}, ValueError, "input 'psi_d' must be a number, an array of 101"),
        ({"d": lambda t: "x"}, TypeError, "input 'd': the callable must return a number"),
        ({"d": [np.nan] * 101}, ValueError, "input 'd' has non-finite values"),
    ],
)
def test_simulate_rejections(kwargs, error, match):
    arguments = {"system": LOOP, "T": T} | kwargs
    with pytest.raises(error, match=match):
        simulate(**arguments)


def test_input_the_system_lacks_is_an_error_only_when_given():
    plant = steering_plant()
    simulate(plant, T)  # psi_d defaults to 0 where there is one: no error here
    with pytest.raises(ValueError, match="inputs of 'auv' has unknown name 'psi_d'"):
        simulate(plant, T, psi_d=0.5)


def test_discrete_system_is_refused():
    with pytest.raises(ValueError, match="must be continuous-time"):
        simulate(ct.ss([[0.5]], [[1]], [[1]], [[0]], dt=0.1), T)
