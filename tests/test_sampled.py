"""Sampled-data control: the sampled controller, the hybrid loop, its analysis and chatter."""

import control as ct
import numpy as np
import pytest
from scipy.optimize import brentq

import auv_control as ac
from auv_control import (
    Block,
    chatter_amplitude,
    chatter_bound,
    ismc_controller,
    sampled_controller,
    sampled_loop,
    simulate_sampled,
    simulate_sampled_batch,
    smc_controller,
    steering_plant,
)

PAPER = ac.SteeringParameters.paper()
M = PAPER.I_z - PAPER.N_rdot  # yaw inertia, 8.35 kg m^2
BETA, EPS = 20.0, 0.5  # Table II


# -- the sampled controller -------------------------------------------------------------


def test_ismc_integral_advances_by_forward_euler_and_delay_shifts_the_outputs():
    T = 0.02
    ctrl = sampled_controller(ismc_controller(), T, delay=2)
    assert ctrl.dt == T and ctrl.params == {"a1": 1.0, "a2": 0.25, "beta": BETA, "eps": EPS}
    assert ctrl.state_labels == ["z", "tau_d1", "s_d1", "e1_d1", "tau_d2", "s_d2", "e1_d2"]
    # At rest 1 rad off, z = 0: e1 = 1, S = a1 e1 = 1 saturates, tau = -M (a2 e1 + beta).
    u = [0.0, 0.0, 0.0, 1.0]
    x1 = ctrl.dynamics(0.0, np.zeros(7), u)
    np.testing.assert_allclose(x1, [T * 1.0, -M * (0.25 + BETA), 1.0, 1.0, 0, 0, 0], atol=1e-12)
    # two samples late: nothing yet, then the first command
    np.testing.assert_allclose(ctrl.output(0.0, x1, u), [0, 0, 0], atol=0)
    x2 = ctrl.dynamics(T, x1, u)
    np.testing.assert_allclose(x2[0], 2 * T)  # z_{k+1} = z_k + T e1_k
    np.testing.assert_allclose(ctrl.output(0.0, x2, u), [-M * (0.25 + BETA), 1.0, 1.0], atol=1e-12)


def test_sampled_controller_without_delay_is_the_law_at_the_sample():
    smc = smc_controller()
    ctrl = sampled_controller(smc, 0.05)
    u = [0.1, 0.2, -0.3, 0.4]
    np.testing.assert_allclose(ctrl.output(0.0, [], u), smc.output(0.0, [], u), rtol=1e-15)
    assert ctrl.nstates == 0 and ctrl.name == "smc"


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"period": 0.0}, ValueError, "period must be > 0"),
        ({"period": -0.1}, ValueError, "period must be > 0"),
        ({"period": 0.05, "delay": 1.0}, TypeError, "delay must be a whole number"),
        ({"period": 0.05, "delay": -1}, ValueError, "delay must be a whole number.*-1"),
        ({"period": 0.05, "delay": True}, TypeError, "delay must be a whole number"),
    ],
)
def test_sampled_controller_rejects_bad_arguments(kwargs, error, match):
    with pytest.raises(error, match=match):
        sampled_controller(smc_controller(), **kwargs)


def _pi_law(t, x, u, p):
    psi_d, r, psi = u
    return [-20.0 * (psi - psi_d) - 30.0 * r - 5.0 * x[0]]


def _pi_integral(t, x, u, p):
    return [u[2] - u[0]]  # xi' = psi - psi_d


def test_a_plain_continuous_python_control_controller_is_sampled_as_its_block_twin():
    # A PI written with ct.nlsys (no Block behind it) runs through its own
    # dynamics and output: the same forward Euler as the same law as a Block.
    T = 0.05
    labels = dict(inputs=["psi_d", "r", "psi"], outputs=["tau"], states=["xi"])
    plain = ct.nlsys(_pi_integral, _pi_law, name="pi", **labels)
    twin = Block("pi", update=_pi_integral, output=_pi_law, **labels)
    a = simulate_sampled(steering_plant(), plain, 3.0, period=T, x0=[0, 0, 1.0], psi_d=0.2,
                         delay=1)
    b = simulate_sampled(steering_plant(), twin, 3.0, period=T, x0=[0, 0, 1.0], psi_d=0.2,
                         delay=1)
    assert a.state_labels == b.state_labels == ["auv_v", "auv_r", "auv_psi", "pi_xi",
                                                "pi_tau_d1"]
    np.testing.assert_allclose(a.outputs, b.outputs, rtol=0, atol=1e-12)
    np.testing.assert_allclose(a.states, b.states, rtol=0, atol=1e-12)
    # xi_{k+1} = xi_k + T (psi_k - psi_d): forward Euler on the sampled error
    s = a.samples
    np.testing.assert_allclose(np.diff(s.states[0]), T * (s.inputs[2][:-1] - 0.2), atol=1e-15)
    # a state-space controller too: one step of x + T (A x + B u), C x + D u
    ss = ct.ss([[-2.0]], [[1.0]], [[3.0]], [[0.5]], inputs="psi", outputs="tau", name="lag")
    step = sampled_controller(ss, T)
    assert step.dt == T
    np.testing.assert_allclose(step.dynamics(0.0, [0.4], [1.0]), [0.4 + T * (-0.8 + 1.0)])
    np.testing.assert_allclose(step.output(0.0, [0.4], [1.0]), [1.2 + 0.5])
    # the batch needs array equations
    with pytest.raises(TypeError, match="controller must be a Block.*'pi'.*batch engine"):
        simulate_sampled_batch(steering_plant(), plain, 1.0, period=T)


def test_a_discrete_python_control_controller_takes_a_delay_in_sampled_controller():
    # dt == period: its own difference equation, then the shift register
    T = 0.05
    pd = ct.nlsys(None, lambda t, x, u, p: [-20.0 * u[0]], inputs=["psi"], outputs=["tau"],
                  dt=T, name="pd")
    late = sampled_controller(pd, T, delay=2)
    assert late.dt == T and late.state_labels == ["tau_d1", "tau_d2"]
    x1 = late.dynamics(0.0, [0.0, 0.0], [0.5])
    np.testing.assert_allclose(x1, [-10.0, 0.0])
    np.testing.assert_allclose(late.output(0.0, x1, [0.0]), [0.0])
    np.testing.assert_allclose(late.output(0.0, late.dynamics(0.0, x1, [0.0]), [0.0]), [-10.0])


@pytest.mark.parametrize(("dt", "error", "match"), [
    (0.02, ValueError, r"controller 'pd' is discrete with dt = 0\.02 s, but period = 0\.05 s"),
    (None, ValueError, r"controller 'pd' has an unspecified timebase \(dt = None\)"),
])
def test_sampled_controller_refuses_another_timebase(dt, error, match):
    pd = ct.nlsys(None, lambda t, x, u, p: [-u[0]], inputs=["psi"], outputs=["tau"], dt=dt,
                  name="pd")
    with pytest.raises(error, match=match):
        sampled_controller(pd, 0.05)


def test_sampled_controller_refuses_what_is_not_a_system():
    with pytest.raises(TypeError, match="controller must be a Block or a python-control IO "
                                        "system.*got str"):
        sampled_controller("smc", 0.05)


# -- the hybrid loop --------------------------------------------------------------------


def test_one_millisecond_matches_the_continuous_loop_within_half_a_sample_of_delay():
    # The ZOH holds each command for T: to first order a delay of T/2 (its
    # phase lag w T/2), so the heading differs from the continuous loop's by
    # at most about (T/2) max|r|; the error is first order in T.
    times = np.linspace(0.0, 1.0, 101)
    cont = ac.simulate(ac.closed_loop(steering_plant(), smc_controller()), times, x0=[0, 0, 1.0])
    errors = []
    for T in (0.001, 0.002):
        resp = simulate_sampled(steering_plant(), smc_controller(), times, period=T,
                                x0={"psi": 1.0})
        errors.append(np.max(np.abs(resp.outputs["psi"] - cont.outputs["psi"])))
        bound = T / 2 * np.max(np.abs(cont.outputs["r"]))
        assert errors[-1] <= bound, (T, errors[-1], bound)
    assert errors[1] / errors[0] == pytest.approx(2.0, rel=0.05)  # first order in T


def test_user_discrete_nlsys_runs_and_equals_the_same_law_sampled_by_us():
    T = 0.05
    kp, kd = 20.0, 30.0

    def law(t, x, u, p):
        psi_d, r, psi = u
        return [-kp * (psi - psi_d) - kd * r]

    user = ct.nlsys(None, law, inputs=["psi_d", "r", "psi"], outputs=["tau"], dt=T, name="pd")
    ours = Block("pd", inputs=["psi_d", "r", "psi"], outputs=["tau"], output=law)
    a = simulate_sampled(steering_plant(), user, 5.0, period=T, x0=[0, 0, 1.0], psi_d=0.2)
    b = simulate_sampled(steering_plant(), ours, 5.0, period=T, x0=[0, 0, 1.0], psi_d=0.2)
    np.testing.assert_allclose(a.outputs, b.outputs, atol=1e-12)
    # the held command is the law at the last sample, psi_d read at the samples
    k = int(np.searchsorted(a.time, 2.5))
    sample = a.samples.time.searchsorted(a.time[k], side="right") - 1
    psi_k, r_k = a.samples.inputs[2, sample], a.samples.inputs[1, sample]
    assert a.outputs[a.output_labels.index("tau"), k] == pytest.approx(
        -kp * (psi_k - 0.2) - kd * r_k, rel=1e-12)


def test_a_discrete_controller_with_another_dt_gets_a_clear_error():
    ctrl = sampled_controller(smc_controller(), 0.02)
    with pytest.raises(ValueError, match=r"dt = 0\.02 s, but period = 0\.05 s"):
        simulate_sampled(steering_plant(), ctrl, 1.0, period=0.05)
    with pytest.raises(ValueError, match="a delay of 1 whole sample.* given, but "
                                         "controller 'smc' is already discrete"):
        simulate_sampled(steering_plant(), ctrl, 1.0, period=0.02, delay=1)
    user = ct.nlsys(None, lambda t, x, u, p: [-u[0]], inputs=["psi"], outputs=["tau"],
                    dt=0.05, name="user")
    with pytest.raises(ValueError, match=r"controller 'user' is discrete with dt = 0\.05 s, "
                                         r"but period = 0\.1 s"):
        simulate_sampled(steering_plant(), user, 1.0, period=0.1)
    with pytest.raises(ValueError, match="controller 'user' is already discrete"):
        simulate_sampled(steering_plant(), user, 1.0, period=0.05, delay=2)


_INTEGRATOR = Block("cart", inputs=["tau", "d"], outputs=["psi"], states=["psi"],
                    update=lambda t, x, u, p: [u[0] + u[1]])
_P = Block("p", inputs=["psi_d", "psi"], outputs=["tau"],
           output=lambda t, x, u, p: [-p["kp"] * (u[1] - u[0])], params={"kp": 4.0})


@pytest.mark.parametrize("whole", [0, 1])
def test_a_delay_in_seconds_lags_the_hold_behind_the_samples(whole):
    # psi' = tau, tau_k = -kp psi_k computed at t_k reaches the plant at
    # t_k + n T + f: over [t_k, t_k+1) the plant gets u_(k-n-1) until t_k + f,
    # then u_(k-n), so psi_(k+1) = psi_k + f u_(k-n-1) + (T - f) u_(k-n),
    # with u_j = 0 for j < 0.
    T, f, kp = 0.1, 0.025, 4.0
    times = np.linspace(0.0, 2.0, 201)  # no output time on a switching instant t_k + f
    resp = simulate_sampled(_INTEGRATOR, _P, times, period=T, delay_time=whole * T + f,
                            x0=[1.0], rtol=1e-12, atol=1e-14)
    assert resp.delay == whole and resp.delay_time == pytest.approx(whole * T + f)
    psi, u = [1.0], []
    for k in range(resp.samples.time.size):
        u.append(-kp * psi[k])
        late = [u[j] if j >= 0 else 0.0 for j in (k - whole - 1, k - whole)]
        psi.append(psi[k] + f * late[0] + (T - f) * late[1])
    np.testing.assert_allclose(resp.samples.inputs["psi"], psi[:-1], rtol=0, atol=1e-12)
    # the held moment at t: the u computed at the last t_k with t_k + n T + f <= t
    m = np.floor((times - f) / T).astype(int) - whole
    expected = np.where(m >= 0, np.array(u)[np.maximum(m, 0)], 0.0)
    np.testing.assert_allclose(resp.outputs["tau"], expected, rtol=0, atol=1e-12)


def test_a_delay_in_whole_periods_is_the_delay_in_samples_and_the_batch_takes_seconds():
    two = simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05, delay=2,
                           x0={"psi": 1.0})
    same = simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05,
                            delay_time=0.1, x0={"psi": 1.0})
    np.testing.assert_array_equal(two.outputs, same.outputs)
    assert same.state_labels == two.state_labels and same.delay == 2
    # the fraction of a period works with a controller that is discrete already
    digital = sampled_controller(smc_controller(), 0.05)
    a = simulate_sampled(steering_plant(), digital, 1.0, period=0.05, delay_time=0.02,
                         x0={"psi": 1.0})
    b = simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05,
                         delay_time=0.02, x0={"psi": 1.0})
    np.testing.assert_allclose(a.outputs, b.outputs, rtol=0, atol=1e-12)
    batch = simulate_sampled_batch(steering_plant(), smc_controller(), 1.0, period=0.05,
                                   delay_time=0.07, x0=[0, 0, 1.0])
    one = simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05,
                           delay_time=0.07, x0={"psi": 1.0})
    assert batch.delay == 1 and batch.delay_time == pytest.approx(0.07)
    np.testing.assert_allclose(batch.to_response().outputs[:, 0], one.outputs, rtol=0, atol=1e-9)


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"delay_time": -0.01}, ValueError, r"delay_time must be >= 0, got -0\.01"),
    ({"delay_time": "20 ms"}, TypeError, "delay_time must be a real number"),
    ({"delay_time": 0.02, "delay": 1}, ValueError,
     r"delay = 1 samples and delay_time = 0\.02 s both given"),
    ({"delay_time": 0.07, "controller": sampled_controller(smc_controller(), 0.05)},
     ValueError, "a delay of 1 whole sample.* controller 'smc' is already discrete"),
])
def test_a_delay_in_seconds_is_checked(kwargs, error, match):
    controller = kwargs.pop("controller", smc_controller())
    with pytest.raises(error, match=match):
        simulate_sampled(steering_plant(), controller, 0.1, period=0.05, **kwargs)
    with pytest.raises(error, match=match):
        simulate_sampled_batch(steering_plant(), controller, 0.1, period=0.05, **kwargs)


def test_inputs_and_initial_state_are_checked_as_simulate_checks_them():
    with pytest.raises(ValueError, match="unknown name 'dd'"):
        simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05,
                         inputs={"dd": 1.0})
    with pytest.raises(ValueError, match="x0 has unknown name 'psy'"):
        simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05,
                         x0={"psy": 1.0})
    with pytest.raises(ValueError, match="params has unknown name 'betta'"):
        simulate_sampled(steering_plant(), smc_controller(), 1.0, period=0.05,
                         params={"betta": 1.0})


def test_a_diverging_loop_raises_simulation_error():
    # A double integrator under positive feedback grows like exp(10 t) / 2:
    # the command 100 psi passes the bound 1e6 of simulate when psi passes 1e4,
    # near t = ln(2e4) / 10 = 0.99 s; the run stops at that sample and says where.
    plant = Block("cart", inputs=["tau", "d"], outputs=["psi", "r"], states=["psi", "r"],
                  update=lambda t, x, u, p: [x[1], u[0] + u[1]])
    wrong = Block("wrong", inputs=["psi_d", "psi"], outputs=["tau"],
                  output=lambda t, x, u, p: [100.0 * (u[1] - u[0])])
    with pytest.raises(ac.SimulationError, match="passed the divergence bound 1e\\+06") as info:
        simulate_sampled(plant, wrong, 5.0, period=0.05, x0=[1.0])
    assert 0.95 < info.value.time < 1.5 and set(info.value.state) == {"cart_psi", "cart_r"}
    assert abs(info.value.state["cart_psi"]) > 1e4


def test_batch_equals_single_runs():
    eps = np.array([0.5, 1.0])
    tight = {"rtol": 1e-10, "atol": 1e-12}
    res = simulate_sampled_batch(steering_plant(), ismc_controller(), 2.0, period=0.05,
                                 delay=1, x0=[0, 0, 1.0], params={"eps": eps}, **tight)
    for i, e in enumerate(eps):
        one = simulate_sampled(steering_plant(), ismc_controller(eps=e), 2.0, period=0.05,
                               delay=1, x0=[0, 0, 1.0], **tight)
        np.testing.assert_allclose(res.psi[i], one.outputs["psi"], atol=1e-9)
        np.testing.assert_allclose(res.commands[i], one.samples.outputs, atol=1e-6)


def test_the_sampled_batch_result_is_a_batch_result_with_its_samples():
    res = simulate_sampled_batch(steering_plant(), smc_controller(), 1.0, period=0.05,
                                 x0=[[0, 0, 1.0], [0, 0, -1.0]])
    assert isinstance(res, ac.SampledBatchResult) and isinstance(res, ac.BatchResult)
    assert (res.controller, res.engine, res.dropped) == ("smc", "numpy", ())
    assert res.nfev > 0 and res.state_labels == ("auv_v", "auv_r", "auv_psi")
    assert res.output_labels == ("psi", "r", "v", "tau", "s", "e1")
    np.testing.assert_array_equal(res.to_response(runs=1).outputs[3, 0], res.tau[1])
    cplt = res.plot()
    assert [ax.get_ylabel() for ax in cplt.axes[:, 0]] == list(res.output_labels)
    # the held moment at each sample instant (an output time here) is that sample's command
    k = np.rint(res.sample_time / 0.01).astype(int)
    np.testing.assert_array_equal(res.tau[:, k], res.commands[:, res.command_labels.index("tau")])
    # a continuous batch has no samples
    with pytest.raises(AttributeError, match="BatchResult has no attribute or output 'commands'"):
        ac.simulate_batch(0.1).commands  # noqa: B018


def test_simulate_batch_and_monte_carlo_take_period_and_delay():
    times = np.linspace(0.0, 4.0, 401)
    res = ac.simulate_batch(times, {"eps": np.array([0.5, 1.0])}, controller="ismc",
                            x0=[0, 0, 1.0], period=0.05, delay=1)
    assert res.output_labels == ("psi", "r", "v", "tau", "s", "e1")
    assert res.state_labels == ("v", "r", "psi", "z")
    one = simulate_sampled(steering_plant(), ismc_controller(eps=1.0), times, period=0.05,
                           delay=1, x0=[0, 0, 1.0])
    np.testing.assert_allclose(res.psi[1], one.outputs["psi"], atol=1e-7)
    np.testing.assert_allclose(res.states[1, 3], one.states[3], atol=1e-7)  # z, held
    with pytest.raises(ValueError, match="needs a sampling period"):
        ac.simulate_batch(times, delay=1)
    # 20 Hz keeps the paper's box converging; one sample late, nothing converges
    mc = ac.monte_carlo(4, seed=1, duration=10.0, period=0.05)
    late = ac.monte_carlo(4, seed=1, duration=10.0, period=0.05, delay=1)
    assert mc.summary["fraction_converged"] == 1.0 and mc.settings["period"] == 0.05
    assert late.summary["fraction_converged"] == 0.0 and late.settings["delay"] == 1


def test_actuator_is_spliced_between_controller_and_plant():
    lag = Block("rudder", inputs=["tau_c"], outputs=["tau"], states=["tau"],
                update=lambda t, x, u, p: [(u[0] - x[0]) / p["t_act"]], params={"t_act": 0.1})
    resp = simulate_sampled(steering_plant(), smc_controller(), 0.2, period=0.05,
                            x0={"psi": 1.0}, actuator=lag)
    assert resp.state_labels[:4] == ["auv_v", "auv_r", "auv_psi", "rudder_tau"]
    assert "tau_c" in resp.output_labels  # the command; 'tau' is the actuator's moment
    # the lag: tau(t) = tau_c (1 - exp(-t / 0.1)) over the first sample
    tau_c = resp.samples.outputs[0, 0]
    k = int(np.searchsorted(resp.time, 0.03))
    assert resp.outputs[resp.output_labels.index("tau"), k] == pytest.approx(
        tau_c * (1 - np.exp(-resp.time[k] / 0.1)), rel=1e-6)


# -- chatter on the paper preset --------------------------------------------------------


def _chatter(period, delay):
    res = simulate_sampled_batch(steering_plant(), smc_controller(), 10.0, period=period,
                                 delay=delay, x0=[0, 0, 1.0])
    return float(chatter_amplitude(res, window=2.0)[0])


def test_chatter_bound_closed_form():
    # S_{k+1} = S_k - g S_{k-n}: z^{n+1} - z^n + g = 0 inside the unit circle
    # iff g < 2 sin(pi / (2 (2n + 1))).
    assert chatter_bound(BETA, EPS) == pytest.approx(2 * EPS / BETA)  # 50 ms
    assert chatter_bound(BETA, EPS, delay=1) == pytest.approx(EPS / BETA)  # 25 ms
    for n in (0, 1, 2, 3):
        g = chatter_bound(BETA, EPS, delay=n) * BETA / EPS
        roots = np.roots([1, -1] + [0] * (n - 1) + [g]) if n else np.roots([1, g - 1])
        assert np.max(np.abs(roots)) == pytest.approx(1.0, abs=1e-9)


def test_a_period_inside_the_bound_is_chatter_free_and_a_long_one_chatters():
    # 40 ms: beta T / eps = 1.6 < 2 (chatter-free by the bound);
    # 80 ms: the linearised sampled loop is unstable at rest, so the nonlinear
    # loop cannot settle: it ends in a limit cycle of the moment.
    safe, unsafe = 0.04, 0.08
    assert BETA * safe / EPS < 2
    assert sampled_loop(steering_plant(), smc_controller(), unsafe).spectral_radius > 1
    threshold = 0.01 * BETA * M  # 1 % of the switching authority, 1.67 N m
    assert _chatter(safe, 0) < 0.1 * threshold
    assert _chatter(unsafe, 0) > 50 * threshold  # a swing of about 250 N m


def test_one_sample_of_delay_makes_the_safe_period_chatter():
    # With one sample of delay the bound halves to eps / beta = 25 ms; at 40 ms
    # the linear loop is unstable (|z| = 1.047) and the moment chatters.
    loop = sampled_loop(steering_plant(), smc_controller(), 0.04, delay=1)
    assert loop.spectral_radius > 1
    assert _chatter(0.04, 1) > 5.0


def test_the_bound_is_conservative_the_plant_damping_helps():
    # 60 ms violates beta T / eps < 2, yet the ZOH loop is stable (the yaw
    # damping acts between the samples) and the simulation settles.
    assert BETA * 0.06 / EPS > 2
    assert sampled_loop(steering_plant(), smc_controller(), 0.06).stable
    assert _chatter(0.06, 0) < 1.0


# -- the linear sampled loop ------------------------------------------------------------


def test_sampled_loop_poles_tend_to_exp_of_the_continuous_ones():
    T = 0.001
    loop = sampled_loop(steering_plant(), smc_controller(), T)
    sway = PAPER.Y_v / (PAPER.m - PAPER.Y_vdot)
    slow, fast = np.sort(loop.poles.real)[::-1][:2], np.min(loop.poles.real)
    # the slow poles: exp(p T) of the continuous -a1 and sway pole, to O(T^2)
    np.testing.assert_allclose(np.sort(slow), np.sort(np.exp(np.array([-1.0, sway]) * T)),
                               atol=T**2)
    # the fast pole of S: the bound's 1 - beta T / eps, nudged towards
    # exp(-beta T / eps) by the plant's damping between the samples
    g = BETA * T / EPS
    assert 1 - g < fast < np.exp(-g)
    assert np.all(np.abs(loop.poles.imag) < 1e-12)
    assert loop.closed_loop.state_labels == ["auv_v", "auv_r", "auv_psi"]
    assert loop.closed_loop.input_labels == ["psi_d", "d"]


def test_sampled_delay_margin_is_the_continuous_one_less_half_a_sample():
    # The ZOH adds the phase lag w T / 2 at every frequency: the delay margin
    # of the continuous loop (58.9 ms) less T / 2, to first order.
    T = 0.001
    continuous = ac.margins(ac.loop_transfer(steering_plant(), smc_controller())).delay_margin
    loop = sampled_loop(steering_plant(), smc_controller(), T)
    assert loop.delay_margin == pytest.approx(continuous - T / 2, abs=2e-5)
    # one sample of computation delay costs one more period
    late = sampled_loop(steering_plant(), smc_controller(), T, delay=1)
    assert late.delay_margin == pytest.approx(loop.delay_margin - T, abs=2e-5)


def test_a_python_control_actuator_gives_the_same_loop_as_a_block():
    # interconnect (a tf2ss lag) and compose (the same lag as a block) agree
    lag = ct.tf2ss(ct.tf([1], [0.1, 1]), inputs="tau_c", outputs="tau", name="lag")
    block = Block("lag", inputs=["tau_c"], outputs=["tau"], states=["x"],
                  update=lambda t, x, u, p: [(u[0] - x[0]) / 0.1],
                  output=lambda t, x, u, p: [x[0]], feedthrough=False)
    a = simulate_sampled(steering_plant(), smc_controller(), 2.0, period=0.05,
                         x0={"psi": 1.0}, actuator=lag)
    b = simulate_sampled(steering_plant(), smc_controller(), 2.0, period=0.05,
                         x0={"psi": 1.0}, actuator=block)
    assert a.output_labels == b.output_labels == ["psi", "r", "v", "tau", "tau_c", "s", "e1"]
    assert a.output_labels == ac.closed_loop(steering_plant(), smc_controller(),
                                             actuator=lag).output_labels
    np.testing.assert_allclose(a.outputs, b.outputs, atol=1e-8)


@pytest.mark.parametrize("analysis", ["sampled_loop", "chatter_map"])
def test_a_discrete_controller_is_refused_with_the_remedy(analysis):
    # A user's own discrete controller (a PD at 20 Hz) meets no bare "incompatible
    # timebases": the message names the controller, its dt and what to give instead.
    import control as ct

    import auv_control as ac

    pd = ct.nlsys(None, lambda t, x, u, p: [-60.0 * (u[1] - u[0]) - 30.0 * u[2]],
                  inputs=["psi_d", "psi", "r"], outputs=["tau"], dt=0.05, name="pd",
                  params={"beta": 20.0, "eps": 0.5})
    call = (lambda: ac.sampled_loop(ac.steering_plant(), pd, 0.05)) if analysis == \
        "sampled_loop" else (lambda: ac.chatter_map([0.05], [0.5], controller=pd))
    with pytest.raises(ValueError, match=r"controller 'pd' is discrete \(dt = 0.05\); this "
                                         r"analysis samples a continuous controller itself"):
        call()


# -- explicit against implicit ------------------------------------------------------------


def test_the_implicit_map_is_calm_and_unbiased_where_the_explicit_one_chatters():
    # The paper preset at 0.1 and 0.2 s, two and four times the explicit bound
    # 2 eps / beta = 50 ms: the explicit loop is unstable at rest and cycles with a
    # heading bias (the bilinear yaw moment rectifies the cycle); the implicit one is
    # stable at rest, settles, and keeps no bias.
    kw = dict(duration=8.0, window=2.0)
    explicit = ac.chatter_map([0.1, 0.2], [EPS], **kw)
    implicit = ac.chatter_map([0.1, 0.2], [EPS], discretization="implicit", **kw)
    assert explicit.discretization == "explicit" and implicit.discretization == "implicit"
    assert explicit.chattering.all() and not implicit.chattering.any()
    assert np.all(explicit.amplitude > 100 * explicit.threshold)  # a swing of ~240 N m
    assert np.all(implicit.amplitude < 0.1 * implicit.threshold)
    assert np.all(explicit.spectral_radius > 1) and np.all(implicit.spectral_radius < 1)
    assert explicit.bias[0, 0, 0] < -0.1  # rad, at 0.1 s
    assert np.all(np.abs(implicit.bias) < 2e-3)
    assert not explicit.diverged.any() and not implicit.diverged.any()
    # the bound: beta T / eps < 2 explicit, none implicit (beta T / (eps + T beta) < 1)
    assert explicit.bound[0, 0] == pytest.approx(2 * EPS / BETA)
    assert implicit.bound[0, 0] == np.inf
    # no box: the ranges are the nominal numbers
    assert implicit.box == 0 and implicit.coefficients == ()
    assert implicit.box_amplitude.shape == (0, 1, 2, 1)
    np.testing.assert_array_equal(explicit.amplitude_range, [explicit.amplitude] * 2)
    np.testing.assert_array_equal(explicit.onset_range, [explicit.onset] * 2)
    assert explicit.onset[0, 0] == 0.1 and np.isnan(implicit.onset[0, 0])


def test_implicit_sampled_loop_on_the_undamped_plant_closed_form():
    # Without yaw damping and sway coupling (N_r = N_v = Y_rdot = 0) and with the
    # model the plant, the ZOH plant in (psi, r) is the double integrator under the
    # held acceleration u = -a1 r - b' S (the cancelled f is 0), b' = beta / eps
    # explicit, beta / (eps + T beta) implicit. So
    #   A = [[1 - T^2 b' a1 / 2, T - T^2 (a1 + b') / 2], [-T b' a1, 1 - T (a1 + b')]],
    #   trace 2 - T (a1 + b') - T^2 a1 b' / 2, det 1 - T (a1 + b') + T^2 a1 b' / 2,
    # plus the sway pole exp(T Y_v / (m - Y_vdot)). Jury's test leaves one condition,
    # 1 + trace + det = 4 - 2 T (a1 + b') > 0: the loop is stable iff T (a1 + b') < 2;
    # explicit T < 2 / (a1 + beta / eps) = 48.8 ms, implicit about 1.02 s.
    model = PAPER.replace(N_r=0.0, N_v=0.0, Y_rdot=0.0)
    plant, smc = steering_plant(model), smc_controller(model)
    a1 = 1.0
    sway = np.exp(model.Y_v / (model.m - model.Y_vdot) * np.array([0.04, 0.3, 0.9]))

    def gain(T, discretization):
        return BETA / EPS if discretization == "explicit" else BETA / (EPS + T * BETA)

    for discretization in ("explicit", "implicit"):
        for T, pole in zip((0.04, 0.3, 0.9), sway, strict=True):
            b = gain(T, discretization)
            quadratic = np.roots([1.0, -(2 - T * (a1 + b) - T**2 * a1 * b / 2),
                                  1 - T * (a1 + b) + T**2 * a1 * b / 2])
            loop = sampled_loop(plant, smc, T, discretization=discretization)
            np.testing.assert_allclose(np.sort_complex(loop.poles),
                                       np.sort_complex(np.append(quadratic, pole)), atol=1e-9)

        def excess(T, discretization=discretization):
            return sampled_loop(plant, smc, T, discretization=discretization).spectral_radius - 1

        def jury(T, discretization=discretization):
            return T * (a1 + gain(T, discretization)) - 2.0

        span = (0.02, 0.1) if discretization == "explicit" else (0.5, 1.5)
        assert brentq(excess, *span, xtol=1e-9) == pytest.approx(brentq(jury, *span), abs=1e-7)
    assert brentq(lambda T: jury(T, "explicit"), 0.01, 0.1) == pytest.approx(2 / 41)
    # The paper's plant, damped: at 0.1 s the explicit loop is unstable, the implicit
    # one stable.
    assert sampled_loop(steering_plant(), smc_controller(), 0.1).spectral_radius > 1
    assert sampled_loop(steering_plant(), smc_controller(), 0.1,
                        discretization="implicit").spectral_radius < 1


def test_the_implicit_bound_closed_form():
    # S_{k+1} = S_k - g S_{k-n}, g = beta T / (eps + T beta) < 1: no limit for
    # n = 0, 1 (g_0 = 2, g_1 = 1); T* = g_n eps / ((1 - g_n) beta) for n >= 2.
    for n in (0, 1):
        assert chatter_bound(BETA, EPS, n, discretization="implicit") == np.inf
    for n in (2, 3):
        g = 2 * np.sin(np.pi / (2 * (2 * n + 1)))
        T = chatter_bound(BETA, EPS, n, discretization="implicit")
        assert T == pytest.approx(g * EPS / ((1 - g) * BETA))
        assert BETA * T / (EPS + T * BETA) == pytest.approx(g)
        # a vanishing actuator lag gives the same period
        assert chatter_bound(BETA, EPS, n, time_constant=1e-7,
                             discretization="implicit") == pytest.approx(T, rel=1e-5)
    np.testing.assert_array_equal(
        chatter_bound(BETA, np.array([0.5, 1.0]), discretization="implicit"), [np.inf] * 2)


def test_the_fast_radii_are_sampled_loops():
    # chatter_map's radii (one linearisation of the plant per parameter set, joined by
    # the signal rule's selection matrices) are sampled_loop's spectral radii.
    from auv_control.analysis.sampled import LoopRadii

    sets = [None, {"I_z": 0.8 * PAPER.I_z, "N_r": 1.2 * PAPER.N_r}, {"eps": 0.3}]
    for discretization in ("explicit", "implicit"):
        radii = LoopRadii(steering_plant(), ismc_controller(), param_sets=sets,
                          discretization=discretization)
        for i, params in enumerate(sets):
            for T, n in ((0.05, 0), (0.3, 1), (0.1, 2)):
                loop = sampled_loop(steering_plant(), ismc_controller(), T, delay=n,
                                    params=params, discretization=discretization)
                assert radii(i, T, n) == pytest.approx(loop.spectral_radius, abs=1e-10)


def test_a_box_records_each_corner_and_its_spread():
    cmap = ac.chatter_map([0.05, 0.08], [EPS], duration=4.0, box=0.2,
                          coefficients=("N_r",))
    np.testing.assert_array_equal(cmap.corner_factors, [[0.8], [1.2]])
    assert cmap.coefficients == ("N_r",) and cmap.box == 0.2
    assert cmap.box_amplitude.shape == cmap.box_bias.shape == (2, 1, 2, 1)
    assert cmap.box_linear_boundary.shape == (2, 1, 1)
    for c, factor in enumerate((0.8, 1.2)):
        params = {"eps": EPS, "N_r": factor * PAPER.N_r}
        loop = sampled_loop(steering_plant(), smc_controller(), 0.08, params=params)
        assert cmap.box_spectral_radius[c, 0, 1, 0] == pytest.approx(loop.spectral_radius)
        limit = brentq(lambda T, p=params: sampled_loop(
            steering_plant(), smc_controller(), T, params=p).spectral_radius - 1, 0.05, 0.08)
        assert cmap.box_linear_boundary[c, 0, 0] == pytest.approx(limit, abs=1e-4)
    for name in ("amplitude", "bias", "spectral_radius"):
        low, high = getattr(cmap, f"{name}_range")
        nominal = getattr(cmap, name)
        assert np.all(low <= nominal) and np.all(nominal <= high)
    low, high = cmap.linear_boundary_range
    assert low[0, 0] <= cmap.linear_boundary[0, 0] <= high[0, 0]


def test_the_default_box_scales_the_yaw_coefficients_the_plant_has():
    cmap = ac.chatter_map([0.02], [EPS], duration=4.0, box=0.1)
    assert cmap.coefficients == ("I_z", "N_rdot", "N_v", "N_r")
    assert cmap.corner_factors.shape == (16, 4)


def test_a_run_that_diverges_is_marked_and_the_others_of_its_batch_are_kept():
    # 0.3 s with one sample of delay: eps = 0.5 diverges (the bilinear yaw moment
    # blows up), eps = 2 settles; they run as one batch, which stops at the first.
    cmap = ac.chatter_map([0.3], [0.5, 2.0], delays=(1,), duration=10.0)
    assert cmap.diverged[0, 0].tolist() == [True, False]
    assert cmap.amplitude[0, 0, 0] == np.inf and np.isnan(cmap.bias[0, 0, 0])
    assert cmap.chattering[0, 0].tolist() == [True, False]
    assert np.isfinite(cmap.amplitude[0, 0, 1]) and np.isfinite(cmap.bias[0, 0, 1])


@pytest.mark.parametrize("analysis", ["sampled_loop", "chatter_map", "chatter_bound"])
def test_a_bad_discretization_is_refused(analysis):
    call = {
        "sampled_loop": lambda d: sampled_loop(steering_plant(), smc_controller(), 0.1,
                                               discretization=d),
        "chatter_map": lambda d: ac.chatter_map([0.1], [EPS], discretization=d),
        "chatter_bound": lambda d: chatter_bound(BETA, EPS, discretization=d),
    }[analysis]
    with pytest.raises(ValueError, match="discretization"):
        call("backward")


def test_implicit_needs_a_controller_with_an_implicit_map():
    smooth = smc_controller(boundary="tanh")  # no implicit map: tanh is not solved
    with pytest.raises(ValueError, match="has no implicit discretisation"):
        sampled_loop(steering_plant(), smooth, 0.1, discretization="implicit")
    with pytest.raises(ValueError, match="has no implicit discretisation"):
        ac.chatter_map([0.1], [EPS], controller=smooth, discretization="implicit")


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"box": 1.0}, ValueError, r"box must be in \[0, 1\)"),
    ({"box": -0.1}, ValueError, "box"),
    ({"coefficients": ("N_r",)}, ValueError, "give box > 0"),
    ({"box": 0.1, "coefficients": ("N_q",)}, ValueError, "N_q"),
    ({"box": 0.1, "coefficients": ("N_r", "N_r")}, ValueError, "distinct"),
    ({"box": 0.1, "coefficients": ()}, ValueError, "at least one"),
    ({"box": 0.1, "coefficients": "N_r"}, TypeError, "sequence of names"),
])
def test_the_box_arguments_are_checked(kwargs, error, match):
    with pytest.raises(error, match=match):
        ac.chatter_map([0.1], [EPS], **kwargs)


def test_the_comparison_figure_draws_a_pair_of_panels_per_delay_and_checks_its_rows():
    import dataclasses

    explicit = ac.chatter_map([0.05, 0.1], [EPS], delays=(0, 1), duration=4.0)
    implicit = ac.chatter_map([0.05, 0.1], [EPS], delays=(0, 1), duration=4.0,
                              discretization="implicit")
    fig = ac.plot_chatter_comparison({"paper preset": [explicit, implicit]})
    assert len(fig.axes) == 4  # swing and bias, two delays
    assert fig.axes[0].get_yscale() == "log"
    assert fig.axes[0].get_ylabel() == "swing of tau,\nlast 2 s [N·m]"
    labels = [t.get_text() for t in fig.legends[0].get_texts()]
    assert {"explicit", "implicit", "threshold", "explicit: linear loop |z| = 1"} <= set(labels)
    with pytest.raises(TypeError, match="mapping"):
        ac.plot_chatter_comparison([explicit])
    with pytest.raises(TypeError, match="ChatterMaps"):
        ac.plot_chatter_comparison({"x": [explicit, 3]})
    late = dataclasses.replace(implicit, delays=(1, 2))
    with pytest.raises(ValueError, match="share delays"):
        ac.plot_chatter_comparison({"x": [explicit, late]})
    with pytest.raises(ValueError, match="eps_index = 1"):
        ac.plot_chatter_comparison({"x": [explicit]}, eps_index=1)


def test_the_implicit_layer_keeps_the_continuous_offset_plus_t_delta():
    # On the forward-Euler map of the plant (the controller's nominal model) with a
    # constant disturbance, S_{k+1} = S_k eps / (eps + T beta) + T delta inside the
    # layer: S settles at (eps + T beta) delta / beta = eps delta / beta + T delta.
    d, plant = 20.0, steering_plant()
    delta = d / M
    for T in (0.05, 0.2):
        ctrl = sampled_controller(smc_controller(), T, discretization="implicit")
        x = np.array([0.0, 0.0, 0.05])
        for k in range(150):
            tau, s, _ = ctrl.output(k * T, [], [0.0, *x])
            x = x + T * np.asarray(plant.dynamics(k * T, x, [tau, d]), dtype=float)
        assert float(s) == pytest.approx((EPS + T * BETA) * delta / BETA, rel=1e-9)


def test_the_explicit_cycle_is_biased_without_the_bilinear_yaw_moment():
    # X_udot = Y_vdot removes (Y_vdot - X_udot) v r from plant and model: the explicit
    # cycle at 0.1 s still holds the heading off its reference.
    model = PAPER.replace(X_udot=PAPER.Y_vdot)
    cmap = ac.chatter_map([0.1], [EPS], duration=8.0, plant=steering_plant(model),
                          controller=smc_controller(model))
    assert cmap.chattering[0, 0, 0] and cmap.bias[0, 0, 0] < -0.1
