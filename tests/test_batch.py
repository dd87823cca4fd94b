"""Batched simulation: agreement with the IO closed loop, closed forms, rejections."""

import matplotlib.pyplot as plt
import numpy as np
import pytest

from auv_control import (
    SimulationError,
    SteeringParameters,
    closed_loop,
    ismc_controller,
    simulate,
    smc_controller,
    steering_plant,
    yaw_inertia,
)
from auv_control.simulation.batch import BatchResult, simulate_batch

P = SteeringParameters.paper()
J = yaw_inertia(P.as_dict())  # the nominal model's yaw inertia, 8.35 kg m^2
TIGHT = {"rtol": 1e-10, "atol": 1e-12}
#: Agreement required between the batch and simulate() on the IO loop, with
#: TIGHT tolerances in both (max abs difference, in each output's unit), plus
#: AGREE_REL of the value for large outputs: the moment tau (~100 N m) is
#: ~350 x the yaw rate's error (J (a1 + beta/eps)), as the solvers' own mixed test.
AGREE = 1e-6
AGREE_REL = 1e-8
OUTPUTS = ("psi", "r", "v", "tau", "s", "e1")

# Four different runs: plant, gains, initial state, reference and disturbance.
RUNS = [
    {"plant": P, "x0": [0.0, 0.0, 1.0], "psi_d": 0.0, "d": 0.0,
     "gains": {"a1": 1.0, "beta": 20.0, "eps": 0.5}},
    {"plant": P.perturbed(1.2), "x0": [0.1, -0.2, 0.5], "psi_d": 0.3, "d": 2.0,
     "gains": {"a1": 2.0, "beta": 15.0, "eps": 0.3}},
    {"plant": P.perturbed(0.8, N_r=1.2), "x0": [0.0, 0.0, -1.0], "psi_d": 0.2, "d": -1.0,
     "gains": {"a1": 0.5, "beta": 25.0, "eps": 0.8}},
    {"plant": P.perturbed(Y_v=0.8, m=1.2), "x0": [0.0, 0.3, 0.0], "psi_d": -0.5, "d": 0.5,
     "gains": {"a1": 1.5, "beta": 20.0, "eps": 0.5}},
]


def _stack(key):
    return np.array([run[key] for run in RUNS])


def _coefficients(plants):
    """The plants' coefficients by field name, one per run: the dict form of params."""
    return {f: np.array([getattr(p, f) for p in plants]) for f in P.fields()}


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
@pytest.mark.parametrize("controller", ["smc", "ismc"])
def test_batch_of_different_runs_agrees_with_simulate(controller, engine):
    T = np.linspace(0.0, 3.0, 61)
    gains = {k: np.array([run["gains"][k] for run in RUNS]) for k in ("a1", "beta", "eps")}
    if controller == "ismc":
        gains["a2"] = gains["a1"] ** 2 / 4
    res = simulate_batch(
        T, _coefficients([run["plant"] for run in RUNS]) | gains, controller=controller,
        x0=_stack("x0"), psi_d=_stack("psi_d"), d=_stack("d"), **TIGHT, engine=engine,
    )
    assert isinstance(res, BatchResult) and res.engine == engine
    assert res.n_runs == len(RUNS) and res.states.shape == (4, 3 + (controller == "ismc"), 61)
    for i, run in enumerate(RUNS):
        g = {k: float(v[i]) for k, v in gains.items()}
        build = smc_controller if controller == "smc" else ismc_controller
        loop = closed_loop(steering_plant(run["plant"]), build(**g))
        ref = simulate(loop, T, psi_d=run["psi_d"], d=run["d"], x0=run["x0"], **TIGHT)
        for name in OUTPUTS:
            np.testing.assert_allclose(
                getattr(res, name)[i], ref.outputs[name], rtol=AGREE_REL, atol=AGREE,
                err_msg=name,
            )


def test_ismc_initial_integral_and_cosine_disturbance_agree_with_simulate():
    # simulate() interpolates d linearly between output times: with a 2.5 ms
    # grid the interpolation error of 2 cos t is below 2 * dt^2 / 8 = 1.6e-6 N m.
    T = np.linspace(0.0, 2.0, 801)
    plant = P.perturbed(1.1)
    x0 = [0.0, 0.0, 1.0, -4.0]  # z(0) = -a1 e1(0) / a2: S_R(0) = 0
    res = simulate_batch(T, plant, controller="ismc", x0=x0, d_amplitude=2.0,
                         d_frequency=1.0, **TIGHT)
    loop = closed_loop(steering_plant(plant), ismc_controller())
    ref = simulate(loop, T, d=lambda t: 2.0 * np.cos(t), x0=x0, **TIGHT)
    for name in OUTPUTS:
        np.testing.assert_allclose(getattr(res, name)[0], ref.outputs[name], atol=AGREE)


def test_boundary_layer_dynamics_closed_form():
    # Nominal plant, inside the layer: s' = -(beta/eps) s, e1' = -a1 e1 + s, so
    # e1 = e0 exp(-a1 t) + s0 (exp(-a1 t) - exp(-k t)) / (k - a1), k = beta/eps.
    t = np.linspace(0.0, 3.0, 61)
    a1 = np.array([0.5, 1.0, 2.0, 3.0])
    beta, eps = 20.0, 0.5
    k = beta / eps
    e0 = np.array([1.0, -0.5, 0.2, 2.0])
    s0 = np.array([0.0, 0.3, -0.4, 0.1])  # |s0| < eps
    r0 = s0 - a1 * e0  # s = a1 e1 + r with psi_d = 0
    res = simulate_batch(t, {"a1": a1, "beta": beta, "eps": eps},
                         x0=np.column_stack([np.zeros(4), r0, e0]), **TIGHT)
    ea, ek = np.exp(-a1[:, None] * t), np.exp(-k * t)
    expected = e0[:, None] * ea + s0[:, None] * (ea - ek) / (k - a1[:, None])
    np.testing.assert_allclose(res.e1, expected, rtol=0, atol=1e-8)
    np.testing.assert_allclose(res.s, s0[:, None] * ek, rtol=0, atol=1e-8)


def test_constant_disturbance_offset_smc_and_its_removal_by_ismc():
    # At rest: tau = -d and tau = -J beta a1 e1 / eps, so e1 = eps d / (a1 beta J),
    # whatever the plant (f(0, 0) = 0). The ISMC's integral removes it.
    d = np.array([2.0, -1.0, 3.0])
    a1, beta, eps = 2.0, np.array([20.0, 10.0, 30.0]), np.array([0.5, 0.2, 1.0])
    plants = [P, P.perturbed(1.2), P.perturbed(0.8)]
    t = np.linspace(0.0, 20.0, 41)
    gains = {"a1": a1, "beta": beta, "eps": eps}
    smc = simulate_batch(t, _coefficients(plants) | gains, x0=[0, 0, 1.0], d=d)
    np.testing.assert_allclose(smc.e1[:, -1], eps * d / (a1 * beta * J), rtol=1e-5)
    assert eps[0] * d[0] / (1.0 * beta[0] * J) == pytest.approx(0.005988, abs=1e-6)
    ismc = simulate_batch(t, _coefficients(plants) | gains | {"a2": 1.0}, controller="ismc",
                          x0=[0, 0, 1.0], d=d)
    np.testing.assert_allclose(ismc.e1[:, -1], 0.0, atol=1e-6)


def test_parameter_forms_and_callable_disturbance_agree():
    t = np.linspace(0.0, 3.0, 31)
    plants = [P.perturbed(0.9), P.perturbed(1.1)]
    as_list = simulate_batch(t, plants, x0=[0, 0, 1.0], d_amplitude=2.0, d_frequency=1.0,
                             **TIGHT)
    as_dict = simulate_batch(
        t, {f: np.array([getattr(p, f) for p in plants]) for f in P.fields()},
        x0=[0, 0, 1.0], d=lambda time: 2.0 * np.cos(time) * np.ones(2), **TIGHT,
    )
    # The same ODE; only rounding differs, so the two solves (local tolerance
    # 1e-10) agree to within a global error budget of 1e-8.
    np.testing.assert_allclose(as_dict.states, as_list.states, rtol=0, atol=1e-8)
    # A dict may give a subset of the fields; the others are the model's.
    subset = simulate_batch(t, {"N_r": [P.N_r, 1.2 * P.N_r]}, x0=[0, 0, 1.0], **TIGHT)
    one = simulate_batch(t, P.replace(N_r=1.2 * P.N_r), x0=[0, 0, 1.0], **TIGHT)
    np.testing.assert_allclose(subset.states[1], one.states[0], rtol=0, atol=1e-8)


def test_pooled_and_per_run_tolerances_meet_the_reference():
    # solve_ivp measures the error of the whole state vector (an RMS over N runs); the
    # per-run tolerance divides rtol and atol by sqrt(N) so that each run is solved at
    # least as accurately as it would be alone, at the price of more steps. Pooled does
    # not, and a run's error can then exceed what it would have alone.
    rng = np.random.default_rng(3)
    n = 50
    params = {f: getattr(P, f) * rng.uniform(0.8, 1.2, n) for f in P.fields() if f != "u0"}
    t = np.linspace(0.0, 5.0, 51)
    ref = simulate_batch(t, params, x0=[0, 0, 1.0], rtol=1e-11, atol=1e-13)
    alone = max(
        np.max(np.abs(simulate_batch(t, {f: v[i] for f, v in params.items()},
                                     x0=[0, 0, 1.0]).psi[0] - ref.psi[i]))
        for i in range(n)
    )
    per_run = simulate_batch(t, params, x0=[0, 0, 1.0], tolerance="per-run")
    pooled = simulate_batch(t, params, x0=[0, 0, 1.0], tolerance="pooled")
    error = {name: np.max(np.abs(res.psi - ref.psi)) for name, res in
             (("per-run", per_run), ("pooled", pooled))}
    assert error["per-run"] <= alone < error["pooled"]
    assert per_run.nfev > pooled.nfev  # the tighter tolerance takes more steps
    for res in (per_run, pooled):  # and both stay far inside the loop's scale (1 rad)
        np.testing.assert_allclose(res.psi, ref.psi, rtol=0, atol=1e-6)


def test_printed_sign_fixed_law_raises_simulation_error():
    with pytest.raises(SimulationError, match="batched") as info:
        simulate_batch(np.linspace(0.0, 1.0, 11), x0=[0, 0, 1.0],
                       controller=smc_controller(law="sign-fixed"))
    assert info.value.time < 0.2
    assert set(info.value.state) == {"v", "r", "psi"}


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"controller": "pid"}, ValueError, "controller must be one of 'smc', 'ismc'"),
        ({"controller": "smcc"}, ValueError, "did you mean 'smc'"),
        ({"tolerance": "max"}, ValueError, "tolerance must be one of"),
        ({"method": "LSODA"}, ValueError, "method must be one of"),
        ({"rtol": 0.0}, ValueError, "rtol must be > 0"),
        ({"atol": "1e-9"}, TypeError, "atol must be a real number"),
        ({"max_step": -1.0}, ValueError, "max_step must be > 0"),
        ({"max_step": "0.1"}, TypeError, "max_step must be None or a number of seconds"),
        ({"model": P.as_dict()}, TypeError, "model must be a SteeringParameters"),
        ({"params": {"a2": 0.5}}, ValueError,
         r"params has unknown name 'a2'; accepted: .*a1, beta, eps"),  # the SMC has no a2
        ({"params": {"a1": 0.0}}, ValueError, r"params\['a1'\] must be > 0"),
        ({"params": {"a1": [1.0, -1.0]}}, ValueError,
         r"params\['a1'\]\[1\] = -1.0 is invalid; need finite and > 0"),
        ({"params": {"beta": "20"}}, TypeError, r"params\['beta'\] must be a number or an array"),
        ({"params": {"eps": [[0.5]]}}, ValueError,
         r"params\['eps'\] must be a number or a 1-D array"),
        ({"params": {"eps": [0.5, np.nan]}}, ValueError, r"params\['eps'\]\[1\] = nan is invalid"),
        ({"controller": "ismc", "params": {"a2": [0.25, -1.0]}}, ValueError,
         r"params\['a2'\]\[1\] = -1.0 is invalid; need finite and >= 0"),
        ({"psi_d": [0.0, 1.0], "params": {"beta": [1.0, 2.0, 3.0]}}, ValueError,
         "disagree on the number of runs"),
        ({"d_frequency": -1.0}, ValueError, "d_frequency must be >= 0"),
        ({"d_amplitude": np.inf}, ValueError, "d_amplitude must be finite"),
        ({"d": lambda t: "x"}, TypeError, r"d\(t\) must return a number"),
        ({"d": lambda t: np.ones(3)}, ValueError, r"d\(t\) must return a finite number"),
        ({"params": "paper"}, TypeError, "params must be a SteeringParameters, a list"),
        ({"params": [P, 1.0]}, TypeError, "params as a list must hold SteeringParameters"),
        ({"params": {"N_rr": 1.0}}, ValueError, "did you mean 'N_r'"),
        ({"params": {"m": [40.0, -1.0]}}, ValueError, r"params\['m'\]\[1\] = -1.0|m must be"),
        ({"params": {"Y_vdot": [0.0, 50.0]}}, ValueError,
         r"params\['Y_vdot'\] makes run 1 invalid: the sway inertia"),
        ({"params": {"N_rdot": 5.0}}, ValueError, "the yaw inertia I_z - N_rdot must be > 0"),
        ({"x0": [0, 0, 1.0, 0.0]}, ValueError, r"x0 must have shape \(k,\) or \(1, k\)"),
        ({"x0": [[0, 0, 1.0]] * 2, "psi_d": [0, 1, 2]}, ValueError, "disagree"),
        ({"x0": [0, np.nan]}, ValueError, "x0 must be finite"),
        ({"x0": "psi"}, TypeError, "x0 must be an array"),
        ({"x0": [[0, 0, 1.0], [0, 1.0]]}, TypeError, "x0 must be an array"),
        ({"x0": [[[0.0]]]}, ValueError, "x0 must have shape"),
    ],
)
def test_rejections(kwargs, error, match):
    with pytest.raises(error, match=match):
        simulate_batch([0.0, 0.1], **kwargs)


@pytest.mark.parametrize(
    ("option", "error", "match"),
    [
        ({"law": "reused"}, ValueError, "law must be one of"),
        ({"boundary": "sign"}, ValueError, "boundary must be one of"),
        ({"wrap": 1}, TypeError, "wrap must be True or False"),
    ],
)
def test_a_law_boundary_or_wrap_is_chosen_by_a_controller_block(option, error, match):
    # simulate_batch has no such keyword: the controller block that it takes checks them.
    (name,) = option
    with pytest.raises(TypeError, match=f"unexpected keyword argument '{name}'"):
        simulate_batch([0.0, 0.1], **option)
    with pytest.raises(error, match=match):
        smc_controller(**option)


def test_the_result_plots_its_outputs_with_python_control():
    res = simulate_batch(np.linspace(0.0, 1.0, 11), x0=[[0, 0, 1.0], [0, 0, -1.0]],
                         keep=("psi", "tau"))
    cplt = res.plot()
    try:
        assert [ax.get_ylabel() for ax in cplt.axes[:, 0]] == ["psi", "tau"]
        assert [len(lines) for lines in cplt.lines[:, 0]] == [2, 2]  # one line per run
        np.testing.assert_array_equal(cplt.lines[1, 0][1].get_ydata(), res.tau[1])
    finally:
        plt.close(cplt.figure)
    one = res.plot(runs=1, title="run 1")
    try:
        assert one.figure.get_suptitle() == "run 1" and len(one.lines[0, 0]) == 1
        np.testing.assert_array_equal(one.lines[0, 0][0].get_ydata(), res.psi[1])
    finally:
        plt.close(one.figure)
    columns = res.plot(overlay_traces=False)  # python-control's own layout: a run a column
    try:
        assert columns.axes.shape == (2, 2)
    finally:
        plt.close(columns.figure)
    with pytest.raises(IndexError, match="out of range for 2 runs"):
        res.plot(runs=[2])


def test_rejects_bad_times():
    with pytest.raises(ValueError, match="T must be strictly increasing"):
        simulate_batch([0.0, 0.2, 0.1])
    with pytest.raises(ValueError, match="T must be a positive final time"):
        simulate_batch(-1.0)


def test_cosine_disturbance_defaults_to_one_rad_per_second():
    # d_amplitude alone is the paper's eq. (20), 2 cos t, not a constant 2 N m:
    # from rest on the nominal plant, e1 = D / (J (s + beta/eps)(s + a1)), so
    # after the transient (exp(-t)) its amplitude is 2 / (J |j + 40| |j + 1|).
    T = np.linspace(0.0, 20.0, 2001)
    res = simulate_batch(T, x0=[0.0, 0.0, 0.0], d_amplitude=2.0)
    amplitude = 2.0 / (J * abs(1j + 40.0) * abs(1j + 1.0))
    late = T >= 20.0 - 2 * np.pi
    np.testing.assert_allclose(np.abs(res.e1[0, late]).max(), amplitude, rtol=1e-4)
    # and the steady error of a constant 2 N m would be eps d / (a1 beta J), larger.
    assert 0.5 * 2.0 / (20.0 * J) > 1.4 * amplitude
