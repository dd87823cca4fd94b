"""Sampled-data control: the sampled controller, the hybrid loop, its analysis and chatter."""

import control as ct
import numpy as np
import pytest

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
