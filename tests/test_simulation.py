import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import auv_control as ac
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


@pytest.mark.parametrize("fused", [False, True])
def test_each_solver_option_reaches_the_solver(monkeypatch, fused):
    # Record what simulate hands to the solver, through python-control or through the
    # fused path: every option given, the defaults for the others, and max_step = the
    # spacing of T only when an input varies in time.
    import importlib

    seen = []
    if fused:
        module = importlib.import_module("auv_control.simulation.fused")
        real = module.solve_ivp

        def spy(*args, **kwargs):
            seen.append({k: v for k, v in kwargs.items() if k not in ("t_eval", "vectorized")})
            return real(*args, **kwargs)

        monkeypatch.setattr(module, "solve_ivp", spy)
    else:
        real = ct.input_output_response

        def spy(*args, solve_ivp_kwargs, **kwargs):
            seen.append(dict(solve_ivp_kwargs))
            return real(*args, solve_ivp_kwargs=solve_ivp_kwargs, **kwargs)

        monkeypatch.setattr(ct, "input_output_response", spy)
    loop = closed_loop(steering_plant(), smc_controller())
    simulate(loop, T, x0=[0, 0, 1.0], fused=fused)
    assert seen[-1] == {"method": "RK45", "rtol": 1e-7, "atol": 1e-9}
    simulate(loop, T, x0=[0, 0, 1.0], d=lambda t: t, fused=fused)
    assert seen[-1] == {"method": "RK45", "rtol": 1e-7, "atol": 1e-9,
                        "max_step": pytest.approx(0.01, rel=1e-12)}
    options = {"method": "DOP853", "rtol": 1e-5, "atol": 1e-6, "max_step": 0.05,
               "first_step": 1e-4}
    simulate(loop, T, x0=[0, 0, 1.0], d=lambda t: t, fused=fused, **options)
    assert seen[-1] == options


def test_a_loose_tolerance_changes_the_answer():
    # The options act: the linear plant alone against its closed form, the error of a
    # loose rtol = 1e-2 RK23 solve is far above that of the default 1e-7 (the default
    # run's error is below 1e-6 of the response, as test_plant_alone_against_closed_form).
    plant = steering_plant(DECOUPLED)
    r, psi = _yaw_closed_form(T, 7.0)
    tight = simulate(plant, T, d=2.0, inputs={"tau": 5.0})
    loose = simulate(plant, T, d=2.0, inputs={"tau": 5.0}, method="RK23", rtol=1e-2, atol=1e-2)
    tight_error = np.max(np.abs(tight.outputs["psi"] - psi))
    loose_error = np.max(np.abs(loose.outputs["psi"] - psi))
    assert tight_error < 1e-6 * np.max(psi) < 1e-3 * loose_error


def test_divergence_raises_simulation_error_with_time_and_state():
    unstable = steering_plant(SteeringParameters.paper().replace(N_r=500.0))
    with pytest.raises(SimulationError, match=r"at t = [0-9.]+ s") as info:
        simulate(unstable, np.linspace(0, 30, 31), inputs={"tau": 1.0})
    assert 0.0 < info.value.time < 30.0
    assert set(info.value.state) == {"v", "r", "psi"}
    assert info.value.hint


def test_a_run_away_loop_is_a_simulation_error_not_a_success():
    # N_r = +500: the solver "succeeds" with psi near -1e19 after 20 s (finite numbers,
    # no meaning); a disturbance of 1e4 N m, 60 times the switching authority
    # beta (I_z - N_rdot) = 167 N m, makes tau pass 1e6 N m. Both pass the bound.
    loop = closed_loop(steering_plant(), smc_controller())
    for case in ({"params": {"N_r": 500.0}}, {"d": 1e4}):
        with pytest.raises(SimulationError, match=r"diverged \(\w+ = -?[0-9.e+]+ at t = ") as info:
            simulate(loop, 20.0, x0=[0, 0, 1.0], **case)
        assert 0.0 < info.value.time < 1.0
        assert max(abs(v) for v in info.value.state.values()) <= 1e6
        assert "switching authority" in info.value.hint
    # With the bound lifted the same run "succeeds": the bound is what catches it.
    resp = simulate(loop, 20.0, x0=[0, 0, 1.0], params={"N_r": 500.0}, limit=1e300)
    assert abs(resp.outputs["psi"][-1]) > 1e15


def test_the_bound_is_crossed_where_the_closed_form_says():
    # The decoupled plant under tau + d = 7 N m from rest: r(t) = 7/-K (1 - exp(-lam t)),
    # lam = -K / M_R. With limit = 0.05 rad/s, r passes it at
    # t* = -ln(1 - 0.05 (-K) / 7) / lam; the error is at the last output time before t*.
    lam = -K / M_R
    crossing = -np.log(1.0 - 0.05 * -K / 7.0) / lam
    with pytest.raises(SimulationError, match=r"diverged \(r = 0.05") as info:
        simulate(steering_plant(DECOUPLED), T, d=2.0, inputs={"tau": 5.0}, limit=0.05)
    assert T[T < crossing][-1] == info.value.time
    assert info.value.state["r"] < 0.05


def test_strings_are_not_numbers():
    with pytest.raises(TypeError, match=r"input 'psi_d' must be a number, got '1' \(a string\)"):
        simulate(LOOP, T, psi_d="1")
    with pytest.raises(TypeError, match=r"input 'd': its values must be numbers, got a list of"):
        simulate(LOOP, T, d=["1"] * T.size)
    with pytest.raises(TypeError, match="input 'd': the callable must return a number"):
        simulate(LOOP, T, d=lambda t: "1")


def test_an_array_of_parameters_points_to_simulate_batch():
    with pytest.raises(TypeError, match=r"params\['N_r'\] is an array of shape \(2,\).*"
                       r"use simulate_batch"):
        simulate(LOOP, T, params={"N_r": np.array([-94.0, -80.0])})
    with pytest.raises(TypeError, match=r"params\['beta'\] is an array of shape \(3,\)"):
        simulate(LOOP, T, params={"beta": [10.0, 20.0, 30.0]})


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
        ({"d": [[1.0, 2.0], [3.0]]}, ValueError, "input 'd': its values must be numbers, got a "
         "ragged sequence"),
        ({"limit": 0.0}, ValueError, "limit must be > 0"),
        ({"limit": "big"}, TypeError, "limit must be a real number"),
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


@pytest.mark.parametrize(
    "run, match",
    [
        (lambda: ac.simulate(ac.closed_loop(ac.steering_plant(), ac.smc_controller()), 1.0,
                             rtoll=1e-3),
         r"simulate got unknown keyword\(s\) 'rtoll' \(did you mean 'rtol'\?\)"),
        (lambda: ac.simulate_sampled(ac.steering_plant(), ac.smc_controller(), 1.0, period=0.1,
                                     discretisation="implicit"),
         r"simulate_sampled got unknown keyword\(s\) 'discretisation' \(did you mean "
         r"'discretization'\?\)"),
        (lambda: ac.simulate_sampled_batch(ac.steering_plant(), ac.smc_controller(), 1.0,
                                           period=0.1, bogus=1),
         r"simulate_sampled_batch got unknown keyword\(s\) 'bogus'; the solver options"),
    ],
)
def test_an_unknown_keyword_is_an_error_not_a_solver_warning(run, match):
    # solve_ivp only warns about an option it does not know, and runs on
    with pytest.raises(TypeError, match=match):
        run()
