"""Linear analysis: operating points, linearisation, loop transfer, margins, study, CLI.

Every number is checked against a closed form derived by hand (see the module
docstring of ``auv_control.analysis.loops`` and docs/guide/analysis.rst) or against
an independent frequency sweep of the state-space matrices, never against a
stored output of the code.
"""

import csv

import control as ct
import numpy as np
import pytest
from scipy import optimize

from auv_control import (
    Margins,
    OperatingPointError,
    SteeringParameters,
    bode_margins_plot,
    boundary_layer_plot,
    boundary_layer_study,
    closed_loop,
    complementary_sensitivity,
    disturbance_response,
    ismc_controller,
    linearize,
    loop_transfer,
    margins,
    nyquist_contour,
    nyquist_plot,
    operating_point,
    sensitivity,
    sensitivity_plot,
    simulate,
    smc_controller,
    steering_plant,
)

PAPER = SteeringParameters.paper()
M_V = PAPER.m - PAPER.Y_vdot  # 76 kg
M_R = PAPER.I_z - PAPER.N_rdot  # 8.35 kg m^2
SWAY_POLE = PAPER.Y_v / M_V  # -1.7237 1/s


# --------------------------------------------------------------------------
# Independent tools: closed forms and a frequency sweep of (A, B, C, D)
# --------------------------------------------------------------------------


def assert_same_roots(actual, expected, atol):
    """Match each expected root to the nearest actual one (handles ordering)."""
    actual = list(np.asarray(actual, dtype=complex))
    assert len(actual) == len(expected)
    for root in expected:
        k = int(np.argmin([abs(a - root) for a in actual]))
        np.testing.assert_allclose(actual.pop(k), root, atol=atol)


def freq(L, w):
    """C (jwI - A)^-1 B + D of a SISO state-space system, by hand, vectorised over w."""
    A, B, C, D = (np.asarray(M, dtype=float) for M in (L.A, L.B, L.C, L.D))
    w = np.atleast_1d(np.asarray(w, dtype=float))
    M = 1j * w[:, None, None] * np.eye(A.shape[0]) - A
    X = np.linalg.solve(M, np.broadcast_to(B, (w.size, *B.shape)))
    return (C @ X)[:, 0, 0] + D[0, 0]


def sweep_margins(L):
    """Gain/phase crossovers, margins and Ms from a dense sweep plus root refinement."""
    w = np.logspace(-4, 5, 20001)
    G = freq(L, w)
    mag = np.abs(G)
    cross = np.nonzero(np.diff(np.sign(mag - 1.0)))[0]
    wgc = [optimize.brentq(lambda x: abs(freq(L, x)[0]) - 1.0, w[i], w[i + 1], xtol=1e-14)
           for i in cross]
    pms = [np.degrees(np.angle(freq(L, x)[0])) + 180.0 for x in wgc]
    im = np.nonzero((np.diff(np.sign(G.imag)) != 0) & (G.real[:-1] < 0))[0]
    wpc = [optimize.brentq(lambda x: freq(L, x)[0].imag, w[i], w[i + 1], xtol=1e-14)
           for i in im]
    gms = [1.0 / abs(freq(L, x)[0]) for x in wpc]
    ms = np.max(1.0 / np.abs(1.0 + G))
    return wgc, pms, wpc, gms, ms


def smc_loop_by_hand(s, a1, k, p=PAPER):
    """L(s) of the nominal SMC inside the layer, broken at tau (derived in the docs)."""
    m_v, m_r = p.m - p.Y_vdot, p.I_z - p.N_rdot
    n_r = p.Y_rdot * p.u0 + p.N_r
    b = (p.X_udot - p.m) * p.u0 + p.Y_r
    P = (m_r * s - n_r) * (m_v * s - p.Y_v) - p.N_v * b
    return m_r * (s + a1) * (s + k) * (m_v * s - p.Y_v) / (s * P) - 1.0


# --------------------------------------------------------------------------
# Operating points
# --------------------------------------------------------------------------


def test_operating_point_smc_offset_closed_form():
    loop = closed_loop(steering_plant(), smc_controller(a1=1.0, beta=20.0, eps=0.5))
    op = operating_point(loop, psi_d=0.3, d=2.0)
    offset = 0.5 * 2.0 / (1.0 * 20.0 * M_R)  # eps d / (a1 beta (I_z - N_rdot))
    np.testing.assert_allclose(offset, 0.005988, atol=5e-7)
    np.testing.assert_allclose(op.states, [0.0, 0.0, 0.3 + offset], atol=1e-12)
    np.testing.assert_allclose(op.inputs, [0.3, 2.0])
    assert op.result.success


def test_operating_point_ismc_integral_takes_the_disturbance():
    a1, a2, beta, eps, d = 1.0, 0.5, 20.0, 0.5, 3.0
    loop = closed_loop(steering_plant(), ismc_controller(a1=a1, a2=a2, beta=beta, eps=eps))
    op = operating_point(loop, psi_d=-0.4, d=d)
    # e1 = 0 and -(I_z - N_rdot) beta a2 z / eps = -d
    np.testing.assert_allclose(op.states, [0.0, 0.0, -0.4, eps * d / (M_R * beta * a2)],
                               atol=1e-12)


def test_operating_point_of_the_plant_trims_the_disturbance():
    op = operating_point(steering_plant(), psi_d=0.5, d=2.0)
    np.testing.assert_allclose(op.states, [0.0, 0.0, 0.5], atol=1e-12)
    np.testing.assert_allclose(op.inputs, [-2.0, 2.0], atol=1e-12)  # tau = -d


def test_operating_point_params_reach_the_gains():
    loop = closed_loop(steering_plant(), smc_controller())
    op = operating_point(loop, d=2.0, params={"beta": 10.0})
    np.testing.assert_allclose(op.states[2], 0.5 * 2.0 / (10.0 * M_R), atol=1e-12)


def test_operating_point_failure_raises():
    # |d| > beta (I_z - N_rdot) = 167 N m: the switching term cannot hold it.
    loop = closed_loop(steering_plant(), smc_controller())
    with pytest.raises(OperatingPointError, match=r"no operating point of 'auv_loop'.*d = 1000"):
        operating_point(loop, d=1000.0)
    assert issubclass(OperatingPointError, ValueError)


# --------------------------------------------------------------------------
# Linearisation: poles and names
# --------------------------------------------------------------------------


@pytest.mark.parametrize("a1, beta, eps", [(1.0, 20.0, 0.5), (0.5, 10.0, 1.0), (2.0, 30.0, 0.25)])
@pytest.mark.parametrize("psi_d", [0.0, 0.7])
def test_smc_closed_loop_poles(a1, beta, eps, psi_d):
    lin = linearize(closed_loop(steering_plant(), smc_controller(a1=a1, beta=beta, eps=eps)),
                    psi_d=psi_d)
    assert_same_roots(lin.poles(), [-a1, -beta / eps, SWAY_POLE], atol=1e-6)


@pytest.mark.parametrize("a1, a2", [(1.0, 0.25), (2.0, 0.75), (1.5, 2.0)])
def test_ismc_closed_loop_poles(a1, a2):
    beta, eps = 20.0, 0.5
    lin = linearize(closed_loop(steering_plant(),
                                ismc_controller(a1=a1, a2=a2, beta=beta, eps=eps)))
    expected = [*np.roots([1.0, a1, a2]), -beta / eps, SWAY_POLE]
    # a2 = a1^2/4 is a double root: its eigenvalues split by ~sqrt(rounding).
    assert_same_roots(lin.poles(), expected, atol=1e-5)


def test_linearisation_keeps_names():
    loop = closed_loop(steering_plant(), smc_controller())
    lin = linearize(loop, name="heading_lin")
    assert lin.name == "heading_lin"
    assert lin.input_labels == ["psi_d", "d"]
    assert lin.output_labels[:3] == ["psi", "r", "v"]
    assert lin.state_labels == ["auv_v", "auv_r", "auv_psi"]
    channel = lin["psi", "d"]
    assert (channel.ninputs, channel.noutputs) == (1, 1)
    # DC gain of d -> psi: the SMC's steady offset per unit moment
    np.testing.assert_allclose(complex(channel(0)).real, 0.5 / (20.0 * M_R), rtol=1e-6)


def test_disturbance_response_smc_and_ismc():
    G = disturbance_response(closed_loop(steering_plant(), smc_controller(a1=2.0)))
    np.testing.assert_allclose(complex(G(0)).real, 0.5 / (2.0 * 20.0 * M_R), rtol=1e-6)
    assert (G.input_labels, G.output_labels) == (["d"], ["psi"])
    assert G.state_labels == ["auv_v", "auv_r", "auv_psi"]
    Gi = disturbance_response(closed_loop(steering_plant(), ismc_controller()))
    np.testing.assert_allclose(abs(complex(Gi(0))), 0.0, atol=1e-10)  # integral action


# --------------------------------------------------------------------------
# Loop transfer
# --------------------------------------------------------------------------


@pytest.mark.parametrize("a1, beta, eps", [(1.0, 20.0, 0.5), (0.5, 4.0, 2.0)])
def test_loop_transfer_at_tau_matches_hand_derivation(a1, beta, eps):
    L = loop_transfer(steering_plant(), smc_controller(a1=a1, beta=beta, eps=eps))
    assert (L.input_labels, L.output_labels, L.name) == (["tau_in"], ["tau_out"], "L_tau")
    w = np.logspace(-2, 3, 25)
    np.testing.assert_allclose(freq(L, w), smc_loop_by_hand(1j * w, a1, beta / eps),
                               rtol=1e-6)


def test_loop_transfer_at_psi_matches_hand_derivation():
    a1, k = 1.0, 40.0
    L = loop_transfer(steering_plant(), smc_controller(), at="psi")
    w = np.logspace(-2, 3, 25)
    np.testing.assert_allclose(freq(L, w), a1 * k / (1j * w * (1j * w + a1 + k)), rtol=1e-6)


def test_loop_transfer_closes_to_the_linearised_loop():
    plant, controller = steering_plant(), ismc_controller(a1=1.5, a2=0.5)
    poles = linearize(closed_loop(plant, controller)).poles()
    for at in ("tau", "psi"):
        L = loop_transfer(plant, controller, at=at)
        assert L.state_labels == ["auv_v", "auv_r", "auv_psi", "ismc_z"]
        assert_same_roots(sensitivity(L).poles(), poles, atol=1e-6)


def _with_rudder(plant, T_r):
    rudder = ct.tf2ss([1.0], [T_r, 1.0], inputs="tau_c", outputs="tau", name="rudder")
    return ct.interconnect(
        [rudder, plant], connections=[["auv.tau", "rudder.tau"]],
        inplist=["rudder.tau_c", "auv.d"], inputs=["tau", "d"],
        outlist=["auv.v", "auv.r", "auv.psi"], outputs=["v", "r", "psi"], name="auv_rudder")


def test_loop_transfer_of_a_spliced_plant():
    # A rudder lag 1/(T_r s + 1) between command and moment, spliced with interconnect:
    # L gains the lag's pole, L_rudder(s) = L(s) / (T_r s + 1), and breaking the
    # loop then closing it gives the poles of the linearised spliced loop.
    T_r = 0.05
    plant, controller = steering_plant(), smc_controller()
    actuated = _with_rudder(plant, T_r)
    L = loop_transfer(actuated, controller)
    w = np.logspace(-2, 3, 25)
    np.testing.assert_allclose(freq(L, w), smc_loop_by_hand(1j * w, 1.0, 40.0)
                               / (T_r * 1j * w + 1.0), rtol=1e-6)
    poles = linearize(closed_loop(actuated, controller)).poles()
    assert_same_roots(sensitivity(L).poles(), poles, atol=1e-6)


def test_sensitivity_and_complementary_sum_to_one():
    L = loop_transfer(steering_plant(), smc_controller(eps=5.0))
    S, T = sensitivity(L), complementary_sensitivity(L)
    assert isinstance(S, ct.StateSpace) and isinstance(T, ct.StateSpace)
    w = np.logspace(-2, 3, 30)
    Lw = freq(L, w)
    np.testing.assert_allclose(freq(S, w), 1.0 / (1.0 + Lw), rtol=1e-9)
    np.testing.assert_allclose(freq(T, w), Lw / (1.0 + Lw), rtol=1e-9)


# --------------------------------------------------------------------------
# Margins
# --------------------------------------------------------------------------


@pytest.mark.parametrize("make", [
    lambda: loop_transfer(steering_plant(), smc_controller()),
    lambda: loop_transfer(steering_plant(), smc_controller(eps=5.0)),  # finite gain margin
    lambda: loop_transfer(steering_plant(), smc_controller(), at="psi"),
    lambda: loop_transfer(steering_plant(), ismc_controller(a1=2.0, a2=1.0)),
], ids=["smc-tau", "smc-eps5", "smc-psi", "ismc"])
def test_margins_against_own_sweep(make):
    L = make()
    m = margins(L)
    wgc, pms, wpc, gms, ms = sweep_margins(L)
    assert len(wgc) == 1
    np.testing.assert_allclose(m.gain_crossover, wgc[0], rtol=1e-8)
    np.testing.assert_allclose(m.phase_margin, pms[0], rtol=1e-8)
    np.testing.assert_allclose(m.delay_margin, np.radians(pms[0]) / wgc[0], rtol=1e-8)
    if gms:
        np.testing.assert_allclose(m.gain_margin, gms[0], rtol=1e-8)
        np.testing.assert_allclose(m.phase_crossover, wpc[0], rtol=1e-8)
    else:
        assert m.gain_margin == np.inf and np.isnan(m.phase_crossover)
    # Ms by Hamiltonian bisection >= every swept value, and within the grid's resolution
    assert m.peak_sensitivity >= ms * (1 - 1e-12)
    np.testing.assert_allclose(m.peak_sensitivity, ms, rtol=1e-4)
    assert m.closed_loop_stable and m.open_loop_unstable_poles == 0 and m.encirclements == 0


def test_margins_textbook_third_order():
    # L = 1 / (s (s + 1) (s + 2)): -180 deg at w = sqrt(2), |L| = 1/6 there;
    # |L| = 1 where x = w^2 solves x^3 + 5 x^2 + 4 x - 1 = 0.
    L = ct.ss(ct.tf([1.0], [1.0, 3.0, 2.0, 0.0]))
    m = margins(L)
    x = max(r.real for r in np.roots([1.0, 5.0, 4.0, -1.0]) if abs(r.imag) < 1e-12)
    wc = np.sqrt(x)
    pm = 90.0 - np.degrees(np.arctan(wc) + np.arctan(wc / 2.0))
    np.testing.assert_allclose(
        [m.gain_margin, m.phase_crossover, m.gain_crossover, m.phase_margin, m.delay_margin],
        [6.0, np.sqrt(2.0), wc, pm, np.radians(pm) / wc], rtol=1e-9)
    w = np.logspace(-3, 3, 200001)
    np.testing.assert_allclose(m.peak_sensitivity, np.max(1 / np.abs(1 + freq(L, w))),
                               rtol=1e-8)
    assert m.closed_loop_stable and m.open_loop_unstable_poles == 0
    assert isinstance(m, Margins) and m.as_dict()["encirclements"] == 0


def test_margins_textbook_first_order_unstable():
    # L = 2 / (s - 1): P = 1; closed-loop pole at -1; |L| = 1 at sqrt(3), phase -120 deg;
    # L(0) = -2, so the gain may be halved (gain margin 1/2); S = (s - 1)/(s + 1) is all-pass.
    m = margins(ct.tf([2.0], [1.0, -1.0]))
    np.testing.assert_allclose(
        [m.gain_margin, m.phase_crossover, m.phase_margin, m.gain_crossover, m.delay_margin,
         m.peak_sensitivity],
        [0.5, 0.0, 60.0, np.sqrt(3.0), (np.pi / 3) / np.sqrt(3.0), 1.0], rtol=1e-9, atol=1e-12)
    assert m.open_loop_unstable_poles == 1
    assert m.encirclements == -1  # one counter-clockwise encirclement: Z = N + P = 0
    assert m.closed_loop_stable


def test_peak_sensitivity_of_a_sharp_resonance():
    # L = 0.5 w0^2 / (s^2 + 2 z w0 s + w0^2): S = (s^2 + 2 z w0 s + w0^2) / (... + 1.5 w0^2)
    # has a peak of ~20 only ~0.3 rad/s wide, which a coarse grid would miss.
    w0, z = 10.0, 0.01
    m = margins(ct.ss(ct.tf([0.5 * w0**2], [1.0, 2 * z * w0, w0**2])))

    def S(w):
        s = 1j * w
        return abs((s**2 + 2 * z * w0 * s + w0**2) / (s**2 + 2 * z * w0 * s + 1.5 * w0**2))

    peak = optimize.minimize_scalar(lambda w: -S(w), bracket=(12.0, 12.25, 12.5), tol=1e-12)
    np.testing.assert_allclose([m.peak_sensitivity, m.peak_frequency], [-peak.fun, peak.x],
                               rtol=1e-8)


def test_margins_ignore_rounding_level_phase_crossovers():
    # L = 1 / (s^2 + 0.2 s + 1) never reaches -180 deg, yet python-control 0.10.2 reports
    # a phase crossing far up the roll-off with |L| at rounding level (gain margin
    # > 1e15): dropped. |L| = 1 where w^2 (w^2 - 1.96) = 0: w = 1.4, where the phase is
    # -(180 deg - atan(0.28 / 0.96)).
    L = ct.ss(ct.tf([1.0], [1.0, 0.2, 1.0]))
    reported = ct.stability_margins(L, returnall=True)[0]
    assert np.any(np.asarray(reported) > 1e15)  # what python-control gives: not vacuous
    m = margins(L)
    assert m.gain_margin == np.inf and np.isnan(m.phase_crossover)
    np.testing.assert_allclose([m.phase_margin, m.gain_crossover],
                               [np.degrees(np.arctan(0.28 / 0.96)), 1.4], rtol=1e-9)
    # while a genuine crossing is kept: 10 / (s (s + 1) (0.1 s + 1)) at sqrt(10), |L| = 10/11
    m = margins(ct.ss(ct.tf([10.0], [0.1, 1.1, 1.0, 0.0])))
    np.testing.assert_allclose([m.gain_margin, m.phase_crossover], [1.1, np.sqrt(10.0)],
                               rtol=1e-9)


def test_the_cutoff_is_at_1e9_on_either_side():
    # A genuine crossing of k / (s + 1)^3 at sqrt(3), where |L| = k / 8: kept for
    # k = 1e-8 (gain margin 8e8 < 1e9), dropped as |L| < 1e-9 for k = 1e-11 (8e11).
    m = margins(ct.ss(ct.tf([1e-8], [1.0, 3.0, 3.0, 1.0])))
    np.testing.assert_allclose([m.gain_margin, m.phase_crossover], [8e8, np.sqrt(3.0)],
                               rtol=1e-4)  # python-control's root of the crossing
    m = margins(ct.ss(ct.tf([1e-11], [1.0, 3.0, 3.0, 1.0])))
    assert m.gain_margin == np.inf and np.isnan(m.phase_crossover)


def test_two_gain_crossovers_smallest_phase_and_delay_margins_wrapped():
    # L = 5 (s + 0.1) / (s + 1)^2 (closed loop s^2 + 7 s + 1.5: stable) rises from
    # L(0) = 0.5 through |L| = 1 and falls back: 25 (x + 0.01) = (x + 1)^2, x = w^2, i.e.
    # x^2 - 23 x + 0.75 = 0. Phase atan(10 w) - 2 atan(w): +40.6 deg at the first
    # crossover (phase margin 220.6 deg, which python-control reports as -139.4), -67.6 deg
    # at the second (112.4 deg). Delay margins: the margin taken mod 360 deg over w.
    L = ct.tf([5.0, 0.5], [1.0, 2.0, 1.0])
    w = np.sqrt(np.sort(np.roots([1.0, -23.0, 0.75]).real))
    pm = 180.0 + np.degrees(np.arctan(10.0 * w) - 2.0 * np.arctan(w))
    delays = np.radians(pm) / w
    assert pm[0] > 180.0 and delays[0] > 50 * delays[1]  # the two differ, both ways
    m = margins(L)
    assert m.closed_loop_stable
    np.testing.assert_allclose([m.phase_margin, m.gain_crossover], [pm[1], w[1]], rtol=1e-9)
    np.testing.assert_allclose(m.delay_margin, delays[1], rtol=1e-9)


def test_two_phase_crossovers_the_gain_margin_nearest_one():
    # A conditionally stable loop, L = 2 (s + 1)^2 / (s^3 (s/100 + 1)^2): the phase
    # -270 + 2 atan(w) - 2 atan(w/100) crosses -180 where tan(atan w - atan(w/100)) = 1,
    # i.e. w^2 - 99 w + 100 = 0; |L| = 2 (1 + w^2) / (w^3 (1 + w^2/1e4)) there. The
    # gain may be divided by 1/gm_low or multiplied by gm_high; python-control's choice,
    # the margin nearest 1 on a log scale, is gm_low ~ 0.26 (gm_high ~ 96).
    p = 100.0
    L = ct.tf(2.0 * np.poly([-1.0, -1.0]), np.polymul([1.0, 0, 0, 0], np.poly([-p, -p]) / p**2))
    w = np.sort(np.roots([1.0, -(p - 1.0), p]).real)
    gm = w**3 * (1.0 + w**2 / p**2) / (2.0 * (1.0 + w**2))
    assert abs(np.log(gm[0])) < abs(np.log(gm[1]))
    m = margins(L)
    np.testing.assert_allclose([m.gain_margin, m.phase_crossover], [gm[0], w[0]], rtol=1e-8)
    assert m.closed_loop_stable and m.open_loop_unstable_poles == 0
    assert m.encirclements == 0  # three poles at 0: the indentation must be right


def test_closed_loop_poles_on_the_axis_are_not_stable():
    # 6 / (s (s + 1) (s + 2)): closed loop s^3 + 3 s^2 + 2 s + 6 = (s + 3)(s^2 + 2),
    # poles at +-j sqrt(2): marginal, not stable, and no margin left.
    m = margins(ct.tf([6.0], [1.0, 3.0, 2.0, 0.0]))
    assert not m.closed_loop_stable and m.delay_margin == 0.0
    np.testing.assert_allclose([m.gain_margin, m.phase_crossover], [1.0, np.sqrt(2.0)],
                               rtol=1e-9)


def test_peak_of_t_against_the_second_order_closed_form():
    # L = wn^2 / (s (s + 2 z wn)): T = wn^2 / (s^2 + 2 z wn s + wn^2), whose peak is
    # 1 / (2 z sqrt(1 - z^2)) at wn sqrt(1 - 2 z^2) (z < 1/sqrt 2).
    z, wn = 0.3, 2.0
    m = margins(ct.ss(ct.tf([wn**2], [1.0, 2 * z * wn, 0.0])))
    np.testing.assert_allclose(
        [m.peak_complementary, m.peak_complementary_frequency],
        [1.0 / (2 * z * np.sqrt(1 - z**2)), wn * np.sqrt(1 - 2 * z**2)], rtol=1e-8)
    # Beyond z = 1/sqrt 2, |T| falls from T(0) = 1: the peak is 1 at w = 0.
    m = margins(ct.ss(ct.tf([wn**2], [1.0, 2 * 0.9 * wn, 0.0])))
    np.testing.assert_allclose([m.peak_complementary, m.peak_complementary_frequency],
                               [1.0, 0.0], atol=1e-9)


def test_the_ismc_amplifies_near_its_slow_poles_the_smc_does_not():
    # |T| of the ISMC loop rises above 1 at a fraction of a rad/s (its integral action);
    # the SMC's T = L / (1 + L) stays at or below T(0) = 1. Checked on a sweep.
    w = np.logspace(-3, 3, 4001)
    for controller, above in ((ismc_controller(), True), (smc_controller(), False)):
        L = loop_transfer(steering_plant(), controller)
        swept = np.abs(freq(L, w) / (1 + freq(L, w)))
        m = margins(L)
        assert m.peak_complementary >= swept.max() * (1 - 1e-12)
        np.testing.assert_allclose(m.peak_complementary, swept.max(), rtol=1e-4)
        assert (m.peak_complementary > 1.0 + 1e-3) is above


def test_margins_print_as_lines_with_units():
    m = margins(ct.ss(ct.tf([1.0], [1.0, 3.0, 2.0, 0.0])))
    lines = str(m).splitlines()
    assert lines[0] == "gain margin   6 (15.6 dB) at 1.414 rad/s"
    assert lines[1].startswith("phase margin  53.41 deg at 0.4457 rad/s")
    assert lines[2] == f"delay margin  {m.delay_margin:.4g} s"
    assert lines[3] == f"peak |S|      {m.peak_sensitivity:.4g} at {m.peak_frequency:.4g} rad/s"
    assert lines[4].startswith("peak |T|") and lines[5].startswith("closed loop   stable")
    smc = str(margins(loop_transfer(steering_plant(), smc_controller())))
    assert "gain margin   inf (the phase never crosses -180 deg)" in smc
    assert "delay margin  58.88 ms" in smc  # the pure delay of DESIGN 7: 58.9 ms
    unstable = str(margins(ct.tf([0.5], [1.0, -1.0])))
    assert "peak |S|      NaN (the closed loop is unstable)" in unstable
    assert "closed loop   UNSTABLE" in unstable


def test_nyquist_counts_right_where_python_controls_range_does_not():
    # N_r = -10: the yaw mode is unstable (P = 1); the stable closed loop needs one
    # counter-clockwise encirclement. python-control's default range ends before |L|
    # (relative degree one, high-frequency gain C B = 32 rad/s) has rolled off.
    L = loop_transfer(steering_plant(PAPER.replace(N_r=-10.0)), smc_controller())
    with pytest.warns(UserWarning, match="non-integer"):
        ct.nyquist_response(L)
    assert ct.nyquist_response(L, **nyquist_contour(L)).count == -1
    cp = nyquist_plot(L)  # no warning (they are errors here)
    assert cp.lines.size and margins(L).encirclements == -1


@pytest.mark.parametrize("L, unstable_cl", [
    (ct.tf([0.5], [1.0, -1.0]), 1),  # pole at +0.5
    (ct.tf([10.0], [1.0, 3.0, 2.0, 0.0]), 2),  # gain 10 > 6
])
def test_margins_unstable_closed_loop_obeys_nyquist(L, unstable_cl):
    m = margins(L)
    Z = int(np.sum(ct.feedback(L, 1).poles().real > 0))
    assert Z == unstable_cl
    assert m.encirclements + m.open_loop_unstable_poles == Z
    assert not m.closed_loop_stable and m.delay_margin == 0.0
    # max |S(jw)| of an unstable loop is no robustness measure: not reported.
    assert np.isnan(m.peak_sensitivity) and np.isnan(m.peak_frequency)


@pytest.mark.parametrize("matched", [False, True], ids=["nominal-model", "matched-model"])
def test_open_loop_unstable_auv(matched):
    # N_r = -10 makes Y_rdot u0 + N_r = 9.3 > 0: the yaw mode is unstable.
    p10 = PAPER.replace(N_r=-10.0)
    a1, beta, eps = 1.0, 20.0, 0.5
    k = beta / eps
    controller = smc_controller(p10 if matched else PAPER, a1=a1, beta=beta, eps=eps)
    L = loop_transfer(steering_plant(p10), controller)
    m = margins(L)
    assert m.open_loop_unstable_poles == 1
    assert m.encirclements == -1
    assert m.closed_loop_stable
    # Closed-loop poles: the residual moment (N_r - N_r_model) r adds -Delta/m_r to s^2's s.
    delta = 0.0 if matched else (-10.0) - PAPER.N_r
    expected = [*np.roots([1.0, a1 + k - delta / M_R, a1 * k]), SWAY_POLE]
    assert_same_roots(sensitivity(L).poles(), expected, atol=1e-6)
    # The margins are where the closed loop reaches the imaginary axis:
    # the gain gm L puts a pole at j wpc, the delay e^{-s dm} one at j wgc.
    assert m.gain_margin < 1.0  # gain reduction margin of an open-loop unstable loop
    np.testing.assert_allclose(1.0 + m.gain_margin * freq(L, m.phase_crossover)[0], 0.0,
                               atol=1e-8)
    wgc = m.gain_crossover
    np.testing.assert_allclose(
        1.0 + freq(L, wgc)[0] * np.exp(-1j * wgc * m.delay_margin), 0.0, atol=1e-8)
    poles = ct.feedback(m.gain_margin * L, 1).poles()
    np.testing.assert_allclose(np.min(np.abs(poles - 1j * m.phase_crossover)), 0.0, atol=1e-6)


# --------------------------------------------------------------------------
# Nonlinear against linear
# --------------------------------------------------------------------------


def test_small_step_nonlinear_matches_linear():
    """A 0.05 rad heading step on a +20 % plant: the nonlinear and linear responses
    agree to 1e-3 of the step, and the gap is quadratic in the step (a second-order
    nonlinearity, the (Y_vdot - X_udot) v r moment the mismatched model leaves)."""
    loop = closed_loop(steering_plant(PAPER.perturbed(1.2)), smc_controller())
    heading = linearize(loop)["psi", "psi_d"]
    T = np.linspace(0.0, 6.0, 121)
    gaps = []
    for step in (0.01, 0.05):
        nonlinear = simulate(loop, T, psi_d=step).outputs["psi"]
        linear = ct.forced_response(heading, T, step * np.ones_like(T)).outputs
        np.testing.assert_allclose(nonlinear, linear, atol=1e-3 * step)
        gaps.append(np.max(np.abs(nonlinear - linear)))
    np.testing.assert_allclose(gaps[1] / gaps[0], 25.0, rtol=0.2)


# --------------------------------------------------------------------------
# Boundary-layer study
# --------------------------------------------------------------------------


def test_boundary_layer_study_depends_on_beta_over_eps():
    rows = boundary_layer_study(eps_values=[0.5, 1.0], beta_values=[10.0, 20.0],
                                a1_values=[1.0])
    assert [(r["beta"], r["eps"]) for r in rows] == [(10, 0.5), (10, 1.0), (20, 0.5), (20, 1.0)]
    for row in rows:
        a1, k = row["a1"], row["beta"] / row["eps"]
        assert row["layer_gain"] == k
        # |a1 k / ((jw + a1)(jw + k))|^2 = 1/2  <=>  x^2 + (a1^2 + k^2) x - a1^2 k^2 = 0, x = w^2
        x = max(np.roots([1.0, a1**2 + k**2, -(a1**2) * k**2]).real)
        np.testing.assert_allclose(row["heading_bandwidth"], np.sqrt(x), rtol=1e-8)
        w = np.logspace(-2, 4, 4001)
        Lw = smc_loop_by_hand(1j * w, a1, k)
        i = int(np.nonzero(np.diff(np.sign(np.abs(Lw) - 1)))[0][0])
        wc = optimize.brentq(lambda x, a1=a1, k=k: abs(smc_loop_by_hand(1j * x, a1, k)) - 1,
                             w[i], w[i + 1])
        np.testing.assert_allclose(row["gain_crossover"], wc, rtol=1e-7)
    # beta = 10, eps = 0.5 and beta = 20, eps = 1.0 share beta/eps = 20: same loop.
    same = [rows[0][c] for c in ("gain_crossover", "phase_margin", "delay_margin")]
    np.testing.assert_allclose(same, [rows[3][c] for c in ("gain_crossover", "phase_margin",
                                                           "delay_margin")], rtol=1e-7)


def test_boundary_layer_plot():
    fig = boundary_layer_plot(boundary_layer_study(eps_values=[0.5, 2.0]))
    assert len(fig.axes) == 3
    assert "[rad/s]" in fig.axes[0].get_ylabel() and "[deg]" in fig.axes[1].get_ylabel()
    assert "[1/s]" in fig.axes[2].get_xlabel()


# --------------------------------------------------------------------------
# Plots
# --------------------------------------------------------------------------


def test_plots_return_control_plots_on_new_figures():
    L = loop_transfer(steering_plant(), smc_controller())
    bode = bode_margins_plot(L, omega=np.logspace(-1, 3, 200))
    nyq = nyquist_plot(L)
    st = sensitivity_plot(sensitivity(L), complementary_sensitivity(L))
    for cp in (bode, nyq, st):
        assert isinstance(cp, ct.ControlPlot)
    assert len({id(bode.figure), id(nyq.figure), id(st.figure)}) == 3
    assert bode.axes.shape == (2, 1) and "[deg]" in bode.axes[1, 0].get_ylabel()
    m = margins(L)
    assert bode.axes[0, 0].get_title() == (
        f"gain margin ∞, phase margin {m.phase_margin:.1f}° at {m.gain_crossover:.3g} rad/s, "
        f"delay margin {m.delay_margin:.3g} s")
    assert "nan" not in bode.axes[0, 0].get_title()
    assert "[rad/s]" in st.axes[0, 0].get_xlabel()
    labels = [t.get_text() for t in st.axes[0, 0].get_legend().get_texts()]
    assert labels[:2] == ["S", "T"]  # then their peaks (tests/test_plot_style.py)


# --------------------------------------------------------------------------
# Command line
# --------------------------------------------------------------------------


def test_cli_analyze_end_to_end(tmp_path, capsys):
    from auv_control.cli import main

    out = tmp_path / "an"
    assert main(["analyze", "--controller", "ismc", "--out", str(out), "--format", "svg"]) == 0
    for name in ("bode.svg", "nyquist.svg", "sensitivity.svg", "margins.csv"):
        assert (out / name).stat().st_size > 0
    printed = capsys.readouterr().out
    assert "  phase margin  103.7 deg at 30.7" in printed and "  peak |T|      1.028 at" in printed
    with open(out / "margins.csv", newline="") as stream:
        rows = {row["quantity"]: row for row in csv.DictReader(stream)}
    expected = margins(loop_transfer(steering_plant(), ismc_controller()))
    np.testing.assert_allclose(float(rows["phase_margin"]["value"]), expected.phase_margin,
                               rtol=1e-9)
    assert rows["phase_margin"]["unit"] == "deg" and rows["gain_margin"]["value"] == "inf"
    assert rows["closed_loop_stable"]["value"] == "True"
    np.testing.assert_allclose(
        [float(rows[k]["value"]) for k in ("peak_complementary", "peak_complementary_frequency")],
        [expected.peak_complementary, expected.peak_complementary_frequency], rtol=1e-9)
    assert expected.peak_complementary > 1  # the ISMC's |T| peak above 1 (sub-rad/s)
    # a second run overwrites its own files
    assert main(["analyze", "--controller", "ismc", "--out", str(out), "--format", "svg"]) == 0


def test_cli_analyze_refuses_foreign_files(tmp_path, capsys):
    from auv_control.cli import main

    (tmp_path / "margins.csv").write_text("mine\n")
    assert main(["analyze", "--out", str(tmp_path)]) == 2
    assert "--force" in capsys.readouterr().err
    assert (tmp_path / "margins.csv").read_text() == "mine\n"
    assert not (tmp_path / "bode.png").exists()  # refused before any work
    assert main(["analyze", "--out", str(tmp_path), "--force"]) == 0


@pytest.mark.parametrize("argv", [
    ["analyze", "--controller", "pid"],
    ["analyze", "--format", "jpg"],
])
def test_cli_analyze_rejects_bad_choices(argv, capsys):
    from auv_control.cli import main

    with pytest.raises(SystemExit) as exc:
        main(argv)
    assert exc.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


# --------------------------------------------------------------------------
# Rejections
# --------------------------------------------------------------------------


def _toy(inputs, states=("psi",)):
    return ct.nlsys(lambda t, x, u, p: -x, lambda t, x, u, p: x, inputs=list(inputs),
                    states=list(states), outputs=list(states), name="toy")


LOOP = closed_loop(steering_plant(), smc_controller())
L_TAU = loop_transfer(steering_plant(), smc_controller())


@pytest.mark.parametrize("call, error, match", [
    (lambda: operating_point("loop"), TypeError, "system must be a python-control nonlinear"),
    (lambda: operating_point(ct.ss(-1, 1, 1, 0)), ValueError, "state named 'psi'"),
    (lambda: operating_point(LOOP, psi_d="0"), TypeError, "psi_d must be a real number"),
    (lambda: operating_point(LOOP, d=np.nan), ValueError, "d must be finite"),
    (lambda: operating_point(LOOP, params={"N_rr": 1.0}), ValueError,
     "unknown name 'N_rr' .*did you mean 'N_r'"),
    (lambda: operating_point(LOOP, params=[1.0]), TypeError, "params must be a dict"),
    (lambda: operating_point(LOOP, params={"beta": -1.0}), ValueError, "beta must be > 0"),
    (lambda: operating_point(LOOP, x0=[0, 0, 0, 0, 0]), ValueError, "x0 has 5 values"),
    (lambda: operating_point(_toy(["u"])), ValueError, "neither the input 'psi_d'"),
    (lambda: operating_point(_toy(["tau"]), d=1.0), ValueError, "has no input 'd'"),
    (lambda: operating_point(_toy(["tau"], ["x"])), ValueError, "state named 'psi'"),
    (lambda: operating_point(ct.nlsys(lambda t, x, u, p: x, None, inputs=["psi_d"],
                                      states=["psi"], dt=0.1)),
     ValueError, "must be continuous-time"),
    (lambda: linearize(LOOP, name=5), TypeError, "name must be a non-empty str"),
    (lambda: loop_transfer(steering_plant(), smc_controller(), at="rudder"), ValueError,
     "at must be one of 'tau', 'v', 'r', 'psi', got 'rudder'"),
    (lambda: loop_transfer(steering_plant(), smc_controller(), at="ta"), ValueError,
     "did you mean 'tau'"),
    (lambda: loop_transfer("plant", smc_controller()), TypeError, "plant must be a python"),
    (lambda: loop_transfer(steering_plant(), smc_controller(), params={"bta": 1}),
     ValueError, "did you mean 'beta'"),
    (lambda: disturbance_response(_toy(["tau"])), ValueError, "no input 'd'"),
    (lambda: margins(np.array([1.0])), TypeError, "L must be a control.StateSpace"),
    (lambda: margins(ct.ss(-np.eye(2), np.eye(2), np.eye(2), 0)), ValueError,
     "L must be SISO, got 2 output"),
    (lambda: margins(ct.ss(0.5, 1, 1, 0, dt=0.1)), ValueError, "L must be continuous-time"),
    (lambda: margins(ct.ss(-1.0, 1.0, 1.0, -1.0)), ValueError, "not well posed"),
    (lambda: sensitivity("L"), TypeError, "L must be a control.StateSpace"),
    (lambda: complementary_sensitivity(ct.ss(-np.eye(2), np.eye(2), np.eye(2), 0)),
     ValueError, "L must be SISO"),
    (lambda: bode_margins_plot(L_TAU, omega=[1.0]), ValueError, "at least 2 positive"),
    (lambda: bode_margins_plot(L_TAU, omega=[-1.0, 1.0]), ValueError, "at least 2 positive"),
    (lambda: nyquist_plot(L_TAU, omega="fast"), TypeError, "omega must be an array"),
    (lambda: sensitivity_plot(L_TAU, "T"), TypeError, "T must be a control.StateSpace"),
    (lambda: boundary_layer_study(eps_values=[]), ValueError, "eps_values must hold at least"),
    (lambda: boundary_layer_study(beta_values=[20.0, -1.0]), ValueError,
     r"beta_values\[1\] must be > 0"),
    (lambda: boundary_layer_study(a1_values="1"), TypeError, "a1_values must be a sequence"),
    (lambda: boundary_layer_study(params={"m": 1}), TypeError, "params must be a"),
    (lambda: boundary_layer_study(at="x"), ValueError, "at must be one of"),
    (lambda: boundary_layer_plot([]), ValueError, "at least one row"),
    (lambda: boundary_layer_plot("rows"), TypeError, "rows must be a list of dicts"),
    (lambda: boundary_layer_plot([{"eps": 1.0}]), ValueError, r"rows\[0\] lacks the column"),
])
def test_rejections(call, error, match):
    with pytest.raises(error, match=match):
        call()


def test_linearised_systems_have_names_that_read_in_plot_titles():
    loop = closed_loop(steering_plant(), smc_controller())
    assert linearize(loop).name == "auv_loop_linearized"
    assert linearize(loop, name="mine").name == "mine"
    G = disturbance_response(loop)
    assert G.name == "auv_loop_d_to_psi"
    cp = ct.bode_plot(G)
    assert cp.figure.get_suptitle() == "Bode plot for auv_loop_d_to_psi"
    assert "$" not in loop_transfer(steering_plant(), smc_controller()).name
