"""Sliding-mode control of the finned REMUS 100: the law, the controllers, the gains."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    RemusParameters,
    SteeringParameters,
    closed_loop,
    design_sliding_gains,
    desired_yaw_acceleration,
    fin_sliding_mode_law,
    ismc_controller,
    loop_transfer,
    margins,
    remus_derivatives,
    remus_steering_plant,
    remus_yaw_acceleration,
    rudder_actuator,
    simulate,
    simulate_batch,
    sliding_mode_law,
    smc_controller,
    yaw_inertia,
    yaw_moment,
)

P = RemusParameters.prestero()
#: The box the reaching condition covers at 1.5 m/s in a 5°/s turn (±20 % does not).
BOX = 0.1
RNG = np.random.default_rng(11)
STATES = RNG.uniform(-0.3, 0.3, size=(6, 20))  # psi_d, v, r, psi, z, r_d


def test_paper_law_is_the_desired_acceleration_times_the_inertia_minus_f():
    # Bit for bit: tau = (I_z - N_rdot) rdot_c - f, the operation order of the law.
    model = SteeringParameters.paper().as_dict()
    psi_d, v, r, psi, z, r_d = STATES
    for a2 in (0.0, 0.25):
        tau, s, e1 = sliding_mode_law(psi_d, r_d, 0.1, v, r, psi, z, model, 1.0, a2, 20.0, 0.5)
        rdot_c, s2, e12 = desired_yaw_acceleration(psi_d, r_d, 0.1, r, psi, z, 1.0, a2, 20.0, 0.5)
        expected = yaw_inertia(model) * rdot_c - yaw_moment(v, r, model)
        assert np.array_equal(tau, expected) and np.array_equal(s, s2) and np.array_equal(e1, e12)


def test_fin_law_gives_the_desired_yaw_acceleration_on_the_nominal_plant():
    # Inverting r' = a + b delta exactly: S' = -beta sat(S/eps) on the model.
    model = P.as_dict() | {"u0": 2.0}
    psi_d, v, r, psi, z, r_d = STATES
    delta_c, s, e1 = fin_sliding_mode_law(psi_d, r_d, 0.0, v, r, psi, z, model,
                                          0.3, 0.02, 0.5, 0.1, wrap=True)
    rdot_c, _, _ = desired_yaw_acceleration(psi_d, r_d, 0.0, r, psi, z, 0.3, 0.02, 0.5, 0.1,
                                            wrap=True)
    r_dot = remus_derivatives([v, r, psi], delta_c, 0.0, model)[1]
    np.testing.assert_allclose(r_dot, rdot_c, rtol=1e-12, atol=1e-15)


def test_fin_sway_force_lowers_the_rudder_effectiveness_by_4_6_percent():
    # b = u² (M11 N_uudr - M21 Y_uudr) / det; without the fin's sway force
    # Y_uudr the coupling term -M21 Y_uudr = 1.93 · 9.64 vanishes.
    model = P.as_dict() | {"u0": 1.5}
    _, b, _ = remus_yaw_acceleration(0.0, 0.0, model)
    _, b_no_sway, _ = remus_yaw_acceleration(0.0, 0.0, model | {"Y_uudr": 0.0})
    assert b / b_no_sway - 1 == pytest.approx(-1.93 * 9.64 / ((30.48 + 35.5) * 6.15), rel=1e-12)
    assert b / b_no_sway - 1 == pytest.approx(-0.0458, abs=1e-4)


def test_finned_controllers_output_the_rudder_command():
    smc = smc_controller(P, u0=2.5)
    assert smc.output_labels == ["delta_c", "s", "e1"] and smc.input_labels[0] == "psi_d"
    ismc = ismc_controller(P, beta=0.2, eps=0.04)
    assert ismc.state_labels == ["z"] and set(ismc.params) == {"a1", "a2", "beta", "eps"}
    # The paper's controllers are unchanged.
    assert smc_controller().output_labels == ["tau", "s", "e1"]


@pytest.mark.parametrize(
    ("call", "error", "match"),
    [
        (lambda: smc_controller(P, u0=0.0), ValueError, "u0 must be > 0"),
        (lambda: smc_controller(P, law="printed"), ValueError, "law must be 'corrected'"),
        (lambda: smc_controller(u0=1.5), ValueError, "u0 applies to a finned model"),
        (lambda: ismc_controller(max_angle=0.2), ValueError, "max_angle applies to a finned"),
        (lambda: ismc_controller(P, max_angle=-0.1), ValueError, "max_angle must be > 0"),
        (lambda: ismc_controller(P, max_angle=np.radians(95)), ValueError,
         r"max_angle must be an angle in \(0, pi/2\) rad, got 1.658"),
        (lambda: design_sliding_gains(max_angle=np.pi / 2), ValueError,
         r"max_angle must be an angle in \(0, pi/2\)"),
        (lambda: ismc_controller(P, anti_windup=1), TypeError, "anti_windup must be True"),
        (lambda: smc_controller({"m": 1.0}), TypeError, "model must be a SteeringParameters or"),
        (lambda: remus_steering_plant(SteeringParameters.paper()), TypeError,
         "params must be a RemusParameters"),
        (lambda: design_sliding_gains(SteeringParameters.paper()), TypeError,
         "model must be a RemusParameters"),
    ],
)
def test_finned_bad_input(call, error, match):
    with pytest.raises(error, match=match):
        call()


def _step(controller, psi_d, u0=1.5, T=40.0):
    loop = closed_loop(remus_steering_plant(u0=u0), controller, actuator=rudder_actuator())
    resp = simulate(loop, np.linspace(0.0, T, int(10 * T) + 1), psi_d=psi_d)
    return {k: resp.outputs[k] for k in ("psi", "delta")}


def test_ismc_anti_windup_cuts_the_overshoot_of_a_saturated_turn():
    g = design_sliding_gains(u0=1.5, box=BOX)
    step = np.radians(170)  # the fin saturates for seconds
    over = {}
    for anti_windup in (True, False):
        y = _step(ismc_controller(P, a1=0.3, a2=0.0225, beta=g.beta, eps=g.eps, wrap=True,
                                  anti_windup=anti_windup), step, T=30.0)
        limit = rudder_actuator().params["rudder_max"]
        assert np.max(np.abs(y["delta"])) <= limit  # the fin never exceeds its limit
        assert np.mean(np.abs(y["delta"]) > 0.99 * limit) > 0.1
        over[anti_windup] = np.max(y["psi"]) - step
    # The claim: conditional integration cuts the overshoot by more than half
    # (the example prints both overshoots).
    assert over[True] < 0.5 * over[False]


def test_designed_smc_tracks_a_step_within_the_fin():
    g = design_sliding_gains(u0=2.5, box=BOX)
    y = _step(smc_controller(P, a1=0.3, beta=g.beta, eps=g.eps, u0=2.5, wrap=True),
              np.radians(30), u0=2.5)
    assert abs(y["psi"][-1] - np.radians(30)) < 1e-4
    assert np.max(np.abs(y["delta"])) < rudder_actuator().params["rudder_max"]


def test_loop_transfer_breaks_the_finned_loop_at_the_fin_command():
    # L from the fin command back to itself: the plant's poles (one unstable),
    # the heading integrator and the fin's lag -1/T; the loop is closed stable.
    g = design_sliding_gains(u0=1.5, box=BOX)
    smc = smc_controller(P, a1=0.3, beta=g.beta, eps=g.eps, u0=1.5)
    L = loop_transfer(remus_steering_plant(), smc, actuator=rudder_actuator())
    assert L.input_labels == ["delta_in"]
    lin = ct.linearize(remus_steering_plant(), [0, 0, 0], [0, 0], eps=1e-9)
    expected = np.sort(np.r_[lin.poles().real, -10.0])
    # loop_transfer linearises with python-control's central difference, step
    # 1e-6: it sees Y_vv v|v| as a slope |Y_vv| 1e-6 = 1.3e-3 N/(m/s), which
    # moves A11 by 1.3e-3 / (m - Y_vdot) = 2e-5 1/s, and the poles as much.
    np.testing.assert_allclose(np.sort(L.poles().real), expected, atol=5e-5)
    m = margins(L)
    assert m.closed_loop_stable and m.open_loop_unstable_poles == 1


def test_gain_design_bounds_by_hand():
    # Box 0: k = 1, beta_min = |c| d_max + eta with c = M11 / det M, and
    # beta_max = share |b| max_angle with b from the mass matrix.
    m11, m22, m12 = 30.48 + 35.5, 3.45 + 4.88, -1.93
    det = m11 * m22 - m12 * m12
    b = 1.5**2 * (m11 * -6.15 - m12 * 9.64) / det
    g = design_sliding_gains(u0=1.5, max_angle=np.radians(15), box=0.0, d_max=1.0, eta=0.01)
    assert g.beta_min == pytest.approx(m11 / det * 1.0 + 0.01, rel=1e-12)
    assert g.authority == pytest.approx(abs(b) * np.radians(15), rel=1e-12)
    assert g.beta == g.beta_max == pytest.approx(0.5 * g.authority, rel=1e-12)
    assert g.eps == pytest.approx(2 * 0.1 * g.beta) and g.gain_ratio == (1.0, 1.0)


def test_gain_design_refuses_what_the_fin_cannot_fly():
    with pytest.raises(ValueError, match=r"beta = 20 rad/s² is beyond the fin's authority"):
        design_sliding_gains(u0=1.5, box=BOX, beta=20.0)  # the paper's gain
    # The paper's disturbance bound, 2 N·m, on the exact model (box 0): the
    # need |c| d_max + eta = 2 M11 / det M + 0.01 = 0.2517 rad/s² is more than
    # the 0.2089 the half fin gives at 1.5 m/s, less than the 0.5803 at 2.5.
    m11, m22, m12 = 30.48 + 35.5, 3.45 + 4.88, -1.93
    need = 2.0 * m11 / (m11 * m22 - m12 * m12) + 0.01
    with pytest.raises(ValueError, match=f"reaching condition needs beta >= {need:.4g}"):
        design_sliding_gains(u0=1.5, box=0.0, d_max=2.0)
    assert design_sliding_gains(u0=2.5, box=0.0, d_max=2.0).beta_min == pytest.approx(need)
    # With no disturbance at all, the plants' own model error in a 5°/s turn
    # over ±20 % of every coefficient is more than the fin gives at 1.5 m/s.
    with pytest.raises(ValueError, match=r"box = 0.2, d_max = 0 N·m, \|r\| <= 5°/s"):
        design_sliding_gains(u0=1.5)
    with pytest.raises(ValueError, match="below the"):
        design_sliding_gains(u0=1.5, box=BOX, d_max=1.0, beta=0.1)
    with pytest.raises(ValueError, match=r"box must be in \[0, 1\)"):
        design_sliding_gains(box=1.0)
    with pytest.raises(ValueError, match=r"max_angle must be an angle in \(0, pi/2\)"):
        design_sliding_gains(max_angle=np.radians(120))


def test_gain_design_bounds_the_model_error_over_every_corner_and_the_envelope(monkeypatch):
    # Brute force on a 5 x 5 envelope grid: every one of the 2^16 corners of
    # the box (mass matrix, rudder and hull), Delta = a - k a_hat + (k - 1) nu
    # + c d at its worst sign of nu (|nu| <= nu_max) and d; the helper bounds
    # the hull's eight coefficients in closed form instead.
    import itertools

    from auv_control.controllers import gains

    monkeypatch.setattr(gains, "GRID", 5)
    box, a1, a2, r_max, r_dot_max, d_max, eta = 0.1, 0.3, 0.0225, 0.08, 0.03, 0.5, 0.01
    v_max = abs((P.Y_ur - P.m) / P.Y_uv) * r_max
    g = design_sliding_gains(u0=2.0, box=box, d_max=d_max, a1=a1, a2=a2, r_max=r_max,
                             r_dot_max=r_dot_max, eta=eta)
    names = gains.BOX_FIELDS + gains.HULL_FIELDS
    signs = np.array(list(itertools.product((-1.0, 1.0), repeat=len(names)))).T
    nominal = P.as_dict() | {"u0": 2.0}
    plants = nominal | {n: nominal[n] * (1 + box * s) for n, s in zip(names, signs, strict=True)}
    v = np.linspace(-v_max, v_max, 5)[:, None, None]
    r = np.linspace(-r_max, r_max, 5)[None, :, None]
    a_hat, b_hat, _ = remus_yaw_acceleration(v, r, nominal)
    a, b, c = remus_yaw_acceleration(v, r, plants)
    k = b / b_hat
    nu_max = r_dot_max + 2 * a1 * r_max + a2 * np.pi
    worst = np.abs(a - k * a_hat) + np.abs(k - 1) * nu_max + np.abs(c) * d_max
    assert g.beta_min == pytest.approx(np.max((worst + eta) / k), rel=1e-12)


def test_batch_engine_runs_the_finned_loop_as_simulate_does():
    g = design_sliding_gains(u0=1.5, box=BOX)
    smc = smc_controller(P, a1=0.3, beta=g.beta, eps=g.eps, u0=1.5)
    t = np.linspace(0.0, 5.0, 51)
    tight = {"rtol": 1e-9, "atol": 1e-11}
    batch = simulate_batch(t, plant=remus_steering_plant(), controller=smc,
                           actuator=rudder_actuator(), psi_d=np.radians([30.0, 90.0]), **tight)
    loop = closed_loop(remus_steering_plant(), smc, actuator=rudder_actuator())
    one = simulate(loop, t, psi_d=np.radians(90.0), **tight)
    np.testing.assert_allclose(batch.psi[1], one.outputs["psi"], atol=1e-7)


def test_the_solver_does_not_crawl_at_the_fin_limit():
    # Right-hand-side evaluations of a 170° turn that saturates the fin (in
    # angle, then in rate) against the same turn with a fin that never
    # saturates: the clips cost no steps.
    from scipy.integrate import solve_ivp

    from auv_control.blocks.compose import batch_derivatives, compose

    g = design_sliding_gains(u0=1.5, box=BOX)
    smc = smc_controller(P, a1=0.3, beta=g.beta, eps=g.eps, u0=1.5, wrap=True)

    def run(fin):
        loop = compose([remus_steering_plant(), smc, fin], inplist=["psi_d", "d"])
        f = batch_derivatives(loop, 1, lambda t: [np.radians(170), 0.0], {})
        return solve_ivp(f, (0, 60), np.zeros(4), rtol=1e-7, atol=1e-9)

    free = run(rudder_actuator(max_angle=np.radians(80)))
    assert np.all(np.abs(free.y[3]) < 0.999 * np.radians(80))
    angle = run(rudder_actuator(max_angle=np.radians(15)))
    assert np.mean(np.abs(angle.y[3]) > 0.999 * np.radians(15)) > 0.05
    rate = np.radians(10)
    slewed = run(rudder_actuator(max_angle=np.radians(80), max_rate=rate))
    assert np.mean(np.abs(np.diff(slewed.y[3]) / np.diff(slewed.t)) > 0.999 * rate) > 0.05
    assert angle.nfev < 1.2 * free.nfev and slewed.nfev < 1.2 * free.nfev


def test_the_rudder_terms_given_once_are_those_computed_on_each_call():
    # The finned controllers compute the nominal (b, c) at build time: the same law, bitwise.
    from auv_control import RemusParameters, fin_sliding_mode_law, remus_yaw_acceleration

    model = RemusParameters.prestero().as_dict() | {"u0": 1.5}
    rudder = remus_yaw_acceleration(0.0, 0.0, model)[1:]
    rng = np.random.default_rng(2)
    for _ in range(10):
        v, r, psi, z = rng.normal(size=4)
        args = (0.3, 0.0, 0.0, v, r, psi, z, model, 1.0, 0.25, 0.2, 0.05)
        assert fin_sliding_mode_law(*args, rudder=rudder) == fin_sliding_mode_law(*args)
