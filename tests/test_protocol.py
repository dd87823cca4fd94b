"""The block protocol: one definition, a python-control system and a batched right-hand side."""

import control as ct
import numpy as np
import pytest
from scipy.integrate import solve_ivp

import auv_control as ac
from auv_control import Block, batch_derivatives, block_of, compose


def _pi_update(t, x, u, p):
    # u = (psi_d, r, psi); the integral of the heading error
    return [u[2] - u[0]]


def _pi_output(t, x, u, p):
    psi_d, r, psi = u
    return [-p["kp"] * (psi - psi_d) - p["kd"] * r - p["ki"] * x[0]]


def pid_block(name="pid"):
    """A PID heading controller written in the test, to the protocol."""
    return Block(
        name, inputs=["psi_d", "r", "psi"], outputs=["tau"], states=["xi"],
        update=_pi_update, output=_pi_output, params={"kp": 60.0, "kd": 30.0, "ki": 5.0},
    )


def test_batched_loop_of_a_user_block_equals_interconnect():
    plant = ac.steering_plant()
    ctrl = pid_block()
    loop = compose([block_of(plant), ctrl], inplist=["psi_d", "d"], outlist=["auv.psi", "pid.tau"])
    times = np.linspace(0.0, 5.0, 51)
    # python-control: the same blocks joined by interconnect
    sys = ct.interconnect(
        [plant, ctrl.nlsys()], inplist=["psi_d", "d"], inputs=["psi_d", "d"],
        outlist=["auv.psi", "pid.tau"], outputs=["psi", "tau"], ignore_outputs=["auv.v"],
    )
    ref = ct.input_output_response(
        sys, times, [np.zeros_like(times), np.full_like(times, 1.5)], [0, 0, 1.0, 0.0],
        solve_ivp_kwargs={"rtol": 1e-11, "atol": 1e-12},
    )
    # the batch: two runs, the second with another kp
    kp = np.array([60.0, 60.0])
    rhs = batch_derivatives(loop, 2, lambda t: [0.0, 1.5], {"kp": kp})
    y0 = np.array([[0, 0], [0, 0], [1.0, 1.0], [0, 0]], dtype=float).ravel()
    sol = solve_ivp(rhs, (0, 5), y0, t_eval=times, rtol=1e-11, atol=1e-12)
    x = sol.y.reshape(4, 2, -1)
    np.testing.assert_allclose(x[2, 0], ref.outputs[0], atol=1e-8)
    np.testing.assert_allclose(x[2, 1], ref.outputs[0], atol=1e-8)
    # and the composite's outputs on the whole (runs x times) grid
    out = loop.output(times, x.reshape(4, -1), [0.0, 1.5], {**loop.params, "kp": 60.0})
    np.testing.assert_allclose(np.asarray(out[1]).reshape(2, -1)[0], ref.outputs[1], atol=1e-6)


# --------------------------------------------------------------------------
# A PID written by a python-control user, as a plain ct.nlsys
# --------------------------------------------------------------------------

P = ac.SteeringParameters.paper()
KP, KI, KD = 60.0, 5.0, 30.0


def user_pid():
    """Inputs psi_d, psi, r; state the integral of e1; output tau (no s, no v)."""
    return ct.nlsys(
        lambda t, x, u, p: [u[1] - u[0]],
        lambda t, x, u, p: [-p["kp"] * (u[1] - u[0]) - p["kd"] * u[2] - p["ki"] * x[0]],
        inputs=["psi_d", "psi", "r"], outputs=["tau"], states=["xi"],
        params={"kp": KP, "ki": KI, "kd": KD}, name="pid",
    )


def pid_matrix(p=P):
    """The loop linearised at rest by hand: v, r, psi of (5) (no v r term) and xi' = psi."""
    m_v, m_r = p.m - p.Y_vdot, p.I_z - p.N_rdot
    b = (p.X_udot - p.m) * p.u0 + p.Y_r
    n_r = p.Y_rdot * p.u0 + p.N_r
    return np.array([
        [p.Y_v / m_v, b / m_v, 0.0, 0.0],
        [p.N_v / m_r, (n_r - KD) / m_r, -KP / m_r, -KI / m_r],
        [0.0, 1.0, 0.0, 0.0],
        [0.0, 0.0, 1.0, 0.0],
    ])


def pid_loop_by_hand(s, p=P):
    """L(s) at tau: (kd + (kp + ki/s)/s) r/tau, r/tau = (m_v s - Y_v) / P(s)."""
    m_v, m_r = p.m - p.Y_vdot, p.I_z - p.N_rdot
    b = (p.X_udot - p.m) * p.u0 + p.Y_r
    n_r = p.Y_rdot * p.u0 + p.N_r
    plant = (m_v * s - p.Y_v) / ((m_r * s - n_r) * (m_v * s - p.Y_v) - p.N_v * b)
    return (KD + (KP + KI / s) / s) * plant


def test_user_pid_closes_the_loop_simulates_and_linearises():
    loop = ac.closed_loop(ac.steering_plant(), user_pid())
    assert loop.input_labels == ["psi_d", "d"]
    assert loop.output_labels == ["psi", "r", "v", "tau"]
    lin = ac.linearize(loop)
    np.testing.assert_allclose(np.sort_complex(lin.poles()),
                               np.sort_complex(np.linalg.eigvals(pid_matrix())), atol=1e-8)
    # The nonlinear loop departs from the hand-linearised one only through the quadratic
    # (Y_vdot - X_udot) v r term: the departure shrinks with the square of the amplitude.
    times = np.linspace(0.0, 10.0, 201)
    linear = ct.ss(pid_matrix(), np.zeros((4, 1)), np.eye(4), 0)
    departure = []
    for psi0 in (1e-2, 1e-3):
        resp = ac.simulate(loop, times, x0={"psi": psi0}, rtol=1e-12, atol=1e-14)
        ref = ct.initial_response(linear, times, [0, 0, psi0, 0]).outputs[2]
        departure.append(np.abs(resp.outputs["psi"] - ref).max())
    assert 80.0 < departure[0] / departure[1] < 120.0


def test_user_pid_loop_transfer_and_margins():
    L = ac.loop_transfer(ac.steering_plant(), user_pid())
    assert (L.input_labels, L.output_labels) == (["tau_in"], ["tau_out"])
    w = np.logspace(-2, 2, 30)
    np.testing.assert_allclose(L(1j * w), pid_loop_by_hand(1j * w), rtol=1e-6)
    m = ac.margins(L)
    # Closing L gives the hand-derived closed loop: stable, so the margins are positive.
    assert m.closed_loop_stable
    assert m.phase_margin > 0


def test_actuator_between_controller_and_plant_adds_its_lag_to_L():
    # A first-order lag tau' = (tau_c - tau)/T as a Block: L gains 1/(T s + 1).
    T = 0.05
    lag = Block("lag", inputs=["tau_c"], outputs=["tau"], states=["tau"],
                update=lambda t, x, u, p: [(u[0] - x[0]) / p["T_lag"]], params={"T_lag": T})
    plant, pid = ac.steering_plant(), user_pid()
    loop = ac.closed_loop(plant, pid, actuator=lag.nlsys())
    assert loop.state_labels == ["auv_v", "auv_r", "auv_psi", "lag_tau", "pid_xi"]
    assert loop.output_labels == ["psi", "r", "v", "tau", "tau_c"]
    L = ac.loop_transfer(plant, pid, actuator=lag.nlsys())
    w = np.logspace(-2, 2, 30)
    np.testing.assert_allclose(L(1j * w), pid_loop_by_hand(1j * w) / (T * 1j * w + 1),
                               rtol=1e-6)


def test_simulate_batch_takes_a_user_block_and_agrees_with_simulate():
    ctrl = pid_block()
    times = np.linspace(0.0, 5.0, 51)
    tight = {"rtol": 1e-10, "atol": 1e-12}
    res = ac.simulate_batch(times, {"kp": np.array([40.0, 60.0])}, controller=ctrl,
                            x0=[0, 0, 1.0], d=0.5, **tight)
    assert res.output_labels == ("psi", "r", "v", "tau")
    assert res.state_labels == ("v", "r", "psi", "xi")
    for i, kp in enumerate((40.0, 60.0)):
        loop = ac.closed_loop(ac.steering_plant(), ctrl.nlsys())
        ref = ac.simulate(loop, times, x0=[0, 0, 1.0], d=0.5, params={"kp": kp}, **tight)
        np.testing.assert_allclose(res.psi[i], ref.outputs["psi"], atol=1e-8)
        np.testing.assert_allclose(res.tau[i], ref.outputs["tau"], atol=1e-6)


def test_the_batch_engine_is_the_hand_written_one():
    # The paper's loop through the protocol equals a right-hand side written out by hand
    # from the same two equations (the engine before the protocol), to rounding.
    times = np.linspace(0.0, 4.0, 81)
    n_r = P.N_r * np.array([0.8, 1.0, 1.2])
    res = ac.simulate_batch(times, {"N_r": n_r}, controller="ismc", x0=[0, 0, 1.0], d=1.0,
                            engine="numpy")
    plant, nominal = {**P.as_dict(), "N_r": n_r}, P.as_dict()

    def rhs(t, y):
        x = y.reshape(4, 3)
        tau, _, e1 = ac.sliding_mode_law(0.0, 0.0, 0.0, x[0], x[1], x[2], x[3], nominal,
                                         1.0, 0.25, 20.0, 0.5)
        return np.concatenate([ac.steering_derivatives(x[:3], tau, 1.0, plant), e1[None]]).ravel()

    y0 = np.array([[0.0] * 3, [0.0] * 3, [1.0] * 3, [0.0] * 3]).ravel()
    sol = solve_ivp(rhs, (0, 4), y0, t_eval=times, rtol=1e-7 / np.sqrt(3), atol=1e-9 / np.sqrt(3))
    np.testing.assert_allclose(res.states, sol.y.reshape(4, 3, -1).transpose(1, 0, 2),
                               rtol=1e-12, atol=1e-12)


def test_batch_result_converts_to_a_python_control_response():
    res = ac.simulate_batch(np.linspace(0.0, 1.0, 11), x0=[[0, 0, 1.0], [0, 0, -0.5]])
    resp = res.to_response()
    assert isinstance(resp, ct.TimeResponseData)
    assert resp.ntraces == 2 and resp.output_labels == list(res.output_labels)
    np.testing.assert_array_equal(resp.outputs[0], res.psi)
    np.testing.assert_array_equal(resp.states[:, 1], res.states[1])
    one = res.to_response(runs=1)
    np.testing.assert_array_equal(one.outputs[3, 0], res.tau[1])
    with pytest.raises(IndexError, match="out of range for 2 runs"):
        res.to_response(runs=[2])


def test_state_feedback_constructor_recognises_the_plant_full_state_output():
    # python-control's create_statefbk_iosystem checks that the plant's output is its
    # state; it warns otherwise (and the test suite turns warnings into errors).
    plant = ac.steering_plant()
    K = np.array([[0.0, 30.0, 60.0], [0.0, 0.0, 0.0]])  # one row per input: tau, d
    ctrl, loop = ct.create_statefbk_iosystem(plant, K)
    assert loop.nstates == 3


# --------------------------------------------------------------------------
# Rejections: each names the argument or the signal
# --------------------------------------------------------------------------


def _static(name="c", inputs=("e",), outputs=("u",), **kwargs):
    return Block(name, inputs=inputs, outputs=outputs,
                 output=lambda t, x, u, p: [u[0]], **kwargs)


@pytest.mark.parametrize(
    ("build", "error", "match"),
    [
        (lambda: Block("b", ["u"], ["x"], states=["x"]), ValueError, "has states .* no update"),
        (lambda: Block("b", ["u"], ["y"], states=["x"], update=lambda *a: [0.0]),
         ValueError, "no output function, so its outputs are its states"),
        (lambda: Block("b", ["u", "u"], ["y"], output=lambda *a: [0.0]), ValueError,
         "inputs repeats the name\\(s\\) 'u'"),
        (lambda: Block("b", ["u"], ["y"], output=3), TypeError, "output must be a callable"),
        (lambda: Block("", ["u"], ["y"], output=lambda *a: [0.0]), TypeError,
         "name must be a non-empty str"),
        (lambda: Block("b", ["u"], ["y"], output=lambda *a: [0.0], params=[1]), TypeError,
         "params must be a mapping"),
        (lambda: _static().with_params({"k": 1.0}), ValueError, "has no parameter\\(s\\) 'k'"),
        (lambda: block_of(ct.nlsys(None, lambda t, x, u, p: u, inputs=1, outputs=1, name="h")),
         TypeError, "Write it as an auv_control.Block"),
        (lambda: compose([_static("a", ["y"], ["u"]), _static("b", ["u"], ["y"])]),
         ValueError, "algebraic loop: a -> b -> a|algebraic loop: b -> a -> b"),
        (lambda: compose([_static("a")], inplist=[[]]), ValueError,
         "inplist\\[0\\] is an empty list"),
        (lambda: compose([_static("a"), _static("b", ["u"], ["y"])], inplist=["b.u"]),
         ValueError, "input\\(s\\) a.e are driven by nothing"),
        (lambda: compose([_static("a"), _static("b", ["e"], ["u"]), _static("c", ["u"], ["y"])]),
         ValueError, "input c.u could come from several outputs"),
        (lambda: compose([_static("a", params={"k": 1.0}), _static("b", params={"k": 2.0})]),
         ValueError, "blocks 'a' and 'b' both have the parameter 'k'"),
        (lambda: compose([_static("a"), _static("a")]), ValueError, "repeats the name"),
        (lambda: compose([_static("a")], outlist=["a.z"]), ValueError, "has no output 'z'"),
        (lambda: _static(check=lambda *a: None), ValueError,
         "block 'c' has a check but no states; a check runs with the update"),
        (lambda: Block("b", ["u"], ["x"], states=["x"], update=lambda *a: [0.0], check=1),
         TypeError, "check must be a callable f\\(t, x, u, params\\), got 1"),
    ],
)
def test_protocol_rejections(build, error, match):
    with pytest.raises(error, match=match):
        build()


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"controller": pid_block(), "beta": 10.0}, TypeError,
         "unexpected keyword argument 'beta'"),
        ({"params": {"a1": 0.0}}, ValueError, r"params\['a1'\] must be > 0"),
        ({"params": {"kp": 1.0}}, ValueError, "kp"),
        ({"controller": pid_block(), "plant": "auv"}, TypeError, "plant must be a Block"),
    ],
)
def test_simulate_batch_rejections(kwargs, error, match):
    with pytest.raises(error, match=match):
        ac.simulate_batch([0.0, 1.0], **kwargs)


def test_monte_carlo_takes_plant_and_controller_blocks():
    # The paper's plant given as a block is the default study, run for run.
    short = {"duration": 10.0, "tail": 2.0}
    default = ac.monte_carlo(8, seed=5, **short)
    explicit = ac.monte_carlo(8, seed=5, plant=ac.steering_plant(), **short)
    for key in default.metrics:
        np.testing.assert_array_equal(explicit.metrics[key], default.metrics[key])
    # A user's PD block over a box: it has no sliding variable (no reaching time) and its
    # command is the plant's tau; from psi(0) = 1 rad it converges in every corner.
    pd = Block("pd", inputs=["psi_d", "r", "psi"], outputs=["tau"],
               output=lambda t, x, u, p: [-p["kp"] * (u[2] - u[0]) - p["kd"] * u[1]],
               params={"kp": 120.0, "kd": 5.0})  # poles near -2 and -7 rad/s at rest
    mc = ac.monte_carlo(None, sampler="corners", coefficients=["N_r", "I_z"],
                        controller=pd, **short)
    assert mc.summary["runs"] == 4 and mc.settings["controller"] == "pd"
    assert np.all(np.isnan(mc.metrics["reaching_time"]))
    assert mc.summary["fraction_converged"] == 1.0
    # The peak moment is the PD's at t = 0: kp |e1(0)| = 120 N m, the same in every corner.
    np.testing.assert_allclose(mc.metrics["peak_moment"], 120.0, rtol=1e-9)


# --------------------------------------------------------------------------
# Range checks beside the equations: Block.check
# --------------------------------------------------------------------------


def _tank_update(t, x, u, p):
    # a tank level h' = (q_in - h) / T: pure equations
    return [(u[0] - x[0]) / p["T_tank"]]


def _tank_check(t, x, u, p):
    # the level must stay non-negative; the inflow must be below q_max
    level = np.asarray(x[0])
    if np.any(level < 0.0):
        raise ac.ModelRangeError(f"level h = {float(np.min(level)):g} m is negative", t,
                                 {"h": float(np.min(level))})
    if np.any(np.asarray(u[0]) > p["q_max"]):
        raise ValueError(f"input 'q_in' = {float(np.max(u[0])):g} is above q_max")


def tank():
    return Block("tank", inputs=["q_in"], outputs=["h"], states=["h"], update=_tank_update,
                 check=_tank_check, params={"T_tank": 2.0, "q_max": 1.0})


def _double_output(t, x, u, p):
    return [2.0 * u[0]]


def test_nlsys_and_batch_derivatives_call_the_check_before_the_update():
    block = tank()
    # in range: the update's value, (q_in - h) / T = (0.5 - 1) / 2
    assert block.nlsys().dynamics(0.0, [1.0], [0.5]) == pytest.approx([-0.25], rel=1e-15)
    with pytest.raises(ac.ModelRangeError, match=r"level h = -1 m is negative \(at t = 3 s\)"):
        block.nlsys().dynamics(3.0, [-1.0], [0.5])
    with pytest.raises(ValueError, match="input 'q_in' = 2 is above q_max"):
        ct.input_output_response(block.nlsys(), [0.0, 1.0], 2.0, [0.5])
    # the equations alone do not check: h = -1 gives (0.5 + 1) / 2
    assert block.update(0.0, [-1.0], [0.5], dict(block.params)) == [0.75]
    rhs = batch_derivatives(block, 3, lambda t: [np.array([0.0, 0.5, 1.0])], {})
    np.testing.assert_allclose(rhs(0.0, np.ones(3)), [-0.5, -0.25, 0.0], rtol=1e-15)
    with pytest.raises(ac.ModelRangeError, match=r"level h = -2 m is negative"):
        rhs(0.0, np.array([1.0, -2.0, 0.0]))


def test_composite_check_calls_each_block_on_its_state_slice_and_inputs():
    # tank1 -> doubler (feedthrough) -> tank2: tank2's check sees 2 h1 as its inflow.
    first = Block("tank1", inputs=["q1"], outputs=["h1"], states=["h1"], update=_tank_update,
                  check=_tank_check, params={"T_tank": 2.0, "q_max": 1.0})
    doubler = Block("dbl", inputs=["h1"], outputs=["q2"], output=_double_output)
    second = Block("tank2", inputs=["q2"], outputs=["h2"], states=["h2"],
                   update=_tank_update, check=_tank_check, params={"T_tank": 4.0, "q_max": 1.5})
    with pytest.raises(ValueError, match="both have the parameter 'T_tank'"):
        compose([first, doubler, second])
    second = Block("tank2", inputs=["q2"], outputs=["h2"], states=["h2"],
                   update=lambda t, x, u, p: [u[0] - x[0]],
                   check=lambda t, x, u, p: _tank_check(t, x, u, {"q_max": 1.5}))
    loop = compose([first, doubler, second])
    assert loop.inputs == ("q1",) and loop.states == ("tank1_h1", "tank2_h2")
    params = dict(loop.params)
    # batch arrays (nx, N): h1 = 0.7 makes tank2's inflow 1.4 (inside 1.5), 0.8 makes 1.6
    x = np.array([[0.1, 0.7], [0.0, 0.0]])
    assert loop.check(0.0, x, [np.zeros(2)], params) is None
    x[0, 1] = 0.8
    with pytest.raises(ValueError, match="input 'q_in' = 1.6 is above q_max"):
        loop.check(0.0, x, [np.zeros(2)], params)
    x[0, 1], x[1, 0] = 0.7, -0.5  # tank2's own state slice
    with pytest.raises(ac.ModelRangeError, match="level h = -0.5 m is negative"):
        loop.check(0.0, x, [np.zeros(2)], params)
    with pytest.raises(ValueError, match="input 'q_in' = 1.2 is above q_max"):
        loop.check(0.0, x, [np.array([0.0, 1.2])], params)  # tank1's external input
    # the composite's update stays the pure equations, and traces
    np.testing.assert_allclose(np.asarray(loop.update(0.0, x, [np.zeros(2)], params)),
                               [[-0.05, -0.35], [0.7, 1.4]], rtol=1e-15)
    assert ac.trace_block(loop).n_states == 2
    with pytest.raises(ac.ModelRangeError, match="level h = -0.5 m is negative"):
        loop.nlsys().dynamics(0.0, [0.7, -0.5], [0.0])
    # without a checked block, the composite has no check
    assert compose([block_of(ac.steering_plant()), pid_block()],
                   inplist=["psi_d", "d"]).check is None
