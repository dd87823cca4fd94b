"""The sampled finned loop: REMUS 100 behind its fin, the lagged bound, the actuator argument."""

import numpy as np
import pytest
from scipy.optimize import brentq

from auv_control import (
    RemusParameters,
    chatter_amplitude,
    chatter_bound,
    chatter_map,
    design_sliding_gains,
    remus_steering_plant,
    rudder_actuator,
    sampled_loop,
    simulate_sampled,
    smc_controller,
    steering_plant,
)

U0 = 1.5


def _remus(model=None):
    model = RemusParameters.prestero() if model is None else model
    fin = rudder_actuator()
    gains = design_sliding_gains(model, U0, fin.params["rudder_max"], box=0.1,
                                 time_constant=fin.params["rudder_time_constant"])
    smc = smc_controller(model, a1=0.3, beta=gains.beta, eps=gains.eps, wrap=True, u0=U0)
    return remus_steering_plant(model, U0), fin, smc, gains


def test_the_fin_state_is_held_with_the_plant_and_named():
    plant, fin, smc, _ = _remus()
    loop = sampled_loop(plant, smc, 0.1, actuator=fin)
    assert loop.plant.input_labels == ["delta_c", "d"]
    assert loop.plant.state_labels == ["v", "r", "psi", "rudder_delta"]
    # The fin's lag is inside the ZOH plant: its pole exp(-T / tau) is one of the
    # discrete plant's (the fin does not feel the plant).
    tau = fin.params["rudder_time_constant"]
    np.testing.assert_allclose(
        np.min(np.abs(np.linalg.eigvals(loop.plant.A) - np.exp(-0.1 / tau))), 0.0, atol=1e-9)


@pytest.mark.parametrize("Y_vv_scale", [1.0, 0.1])  # the preset and a tenth: both transcriptions
@pytest.mark.parametrize("delay", [0, 1])
def test_the_exact_limit_separates_a_calm_period_from_a_chattering_one(delay, Y_vv_scale):
    base = RemusParameters.prestero()
    plant, fin, smc, gains = _remus(base.replace(Y_vv=Y_vv_scale * base.Y_vv))

    def excess(T):
        return sampled_loop(plant, smc, T, delay=delay, actuator=fin).spectral_radius - 1.0

    # The limit of the linear loop at rest (Y_vv drops out there), bracketed on a coarse
    # grid; then one period 25 % below it and one 25 % above.
    grid = np.linspace(0.02, 1.0, 50)
    first = next(i for i, T in enumerate(grid) if excess(T) > 0)
    limit = brentq(excess, grid[first - 1], grid[first], xtol=1e-4)
    # The switching term's reach in rudder: beta / |b|, |b| = authority / fin limit.
    reach = gains.beta * fin.params["rudder_max"] / gains.authority
    swings = []
    for T in (0.75 * limit, 1.25 * limit):
        resp = simulate_sampled(plant, smc, 30.0, period=T, delay=delay,
                                psi_d=np.radians(30), actuator=fin)
        swings.append(chatter_amplitude(resp, 10.0, "delta_c"))
    # Below: the loop settles, what is left of the transient is a small fraction of the
    # switching reach; above: the linear loop is unstable, the oscillation grows until
    # the layer saturates, and the command swings by more than the reach.
    assert swings[0] < 0.05 * reach
    assert swings[1] > reach


def test_the_lagged_bound_adds_two_time_constants_when_the_lag_is_short():
    # With T >> tau the fin delivers the previous command for about tau of each
    # period: m_k = u_{k-1}, S_{k+1} = (1 - k T + k tau) S_k - k tau S_{k-1}, k = beta/eps;
    # its root at z = -1 gives k T = 2 + 2 k tau, i.e. T* = 2 eps / beta + 2 tau
    # (the neglected exp(-T*/tau) is e^-22 here).
    beta, eps, tau = 5.0, 1.0, 0.02
    np.testing.assert_allclose(chatter_bound(beta, eps, time_constant=tau),
                               2 * eps / beta + 2 * tau, rtol=1e-6)
    # And a vanishing lag gives the ideal bound, with and without delay.
    for n in (0, 1):
        np.testing.assert_allclose(chatter_bound(20.0, 0.5, n, time_constant=1e-7),
                                   chatter_bound(20.0, 0.5, n), rtol=1e-5)


def test_chatter_bound_rejects_a_negative_time_constant():
    with pytest.raises(ValueError, match="time_constant"):
        chatter_bound(20.0, 0.5, time_constant=-0.1)


def test_a_remus_chatter_map_needs_a_threshold_in_the_commands_unit():
    plant, fin, smc, gains = _remus()
    with pytest.raises(ValueError, match="threshold is required for the command 'delta_c'"):
        chatter_map([0.1], [gains.eps], plant=plant, controller=smc, actuator=fin)


def test_an_actuator_that_does_not_fit_is_refused():
    plant, fin, smc, _ = _remus()
    with pytest.raises(TypeError, match="actuator must be a python-control IO system.*got str"):
        sampled_loop(plant, smc, 0.1, actuator="rudder")
    with pytest.raises(ValueError, match="actuator 'rudder' must have one input .* "
                                         "it has inputs 'delta_c' and outputs 'delta'"):
        sampled_loop(steering_plant(), smc_controller(), 0.1, actuator=fin)
    with pytest.raises(TypeError, match="actuator must be a python-control IO system"):
        chatter_map([0.1], [0.5], actuator=3.0, threshold=1.0)


def test_the_fast_radii_with_the_fin_are_sampled_loops_explicit_and_implicit():
    from auv_control.analysis.sampled import LoopRadii

    plant, fin, smc, _ = _remus()
    sets = [None, {"N_uv": 1.1 * plant.params["N_uv"], "N_uudr": 0.9 * plant.params["N_uudr"]}]
    for discretization in ("explicit", "implicit"):
        radii = LoopRadii(plant, smc, param_sets=sets, actuator=fin,
                          discretization=discretization)
        for i, params in enumerate(sets):
            for T, n in ((0.3, 0), (1.0, 0), (0.2, 1)):
                loop = sampled_loop(plant, smc, T, delay=n, params=params, actuator=fin,
                                    discretization=discretization)
                assert radii(i, T, n) == pytest.approx(loop.spectral_radius, abs=1e-10)
    # Implicit, the linear loop holds to a longer period without delay (past 1 s here,
    # against 0.61 s explicit); the plant between samples still ends it.
    def limit(discretization, hi):
        return brentq(lambda T: sampled_loop(plant, smc, T, actuator=fin,
                                             discretization=discretization).spectral_radius
                      - 1.0, 0.3, hi, xtol=1e-4)

    assert limit("explicit", 1.0) < 0.7 < 1.0 < limit("implicit", 2.0)


def test_the_default_box_of_the_remus_plant_is_its_yaw_coefficients_and_the_fin():
    plant, fin, smc, gains = _remus()
    cmap = chatter_map([0.5], [gains.eps], plant=plant, controller=smc, actuator=fin,
                       psi0=0.1, duration=4.0, threshold=np.radians(0.5), box=0.1,
                       discretization="implicit")
    assert cmap.coefficients == ("I_z", "N_rdot", "N_uv", "N_rr", "N_uudr")
    assert cmap.box_amplitude.shape == (32, 1, 1, 1) and cmap.signal == "delta_c"
