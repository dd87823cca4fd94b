"""simulate's fused path equals python-control's input_output_response on the same loop."""

import dataclasses

import control as ct
import numpy as np
import pytest

import auv_control as ac
from auv_control.simulation.fused import fused_block
from auv_control.vehicles.actuators import clip

TIMES = np.linspace(0.0, 4.0, 201)


def lag():
    return ac.Block("lag", inputs=["tau_c"], outputs=["tau"], states=["tau"],
                    update=lambda t, x, u, p: [(u[0] - x[0]) / p["T_lag"]],
                    params={"T_lag": 0.05}).nlsys()


def pid():
    """A user's PID heading controller, written as a Block (inputs by name, state xi)."""
    return ac.Block(
        "pid", inputs=["psi_d", "psi", "r"], outputs=["tau"], states=["xi"],
        update=lambda t, x, u, p: [u[1] - u[0]],
        output=lambda t, x, u, p: [-p["kp"] * (u[1] - u[0]) - p["kd"] * u[2] - p["ki"] * x[0]],
        params={"kp": 60.0, "ki": 5.0, "kd": 30.0},
    ).nlsys()


REMUS = ac.RemusParameters.prestero()
#: Gains for REMUS at 1.5 m/s over a +-10 % box (as tests/test_fin_control.py).
FIN_GAINS = ac.design_sliding_gains(u0=1.5, box=0.1)


def finned(controller, **options):
    gains = {"a1": 0.3, "beta": FIN_GAINS.beta, "eps": FIN_GAINS.eps, "wrap": True}
    return lambda: ac.closed_loop(
        ac.remus_steering_plant(), controller(REMUS, **gains, **options),
        actuator=ac.rudder_actuator())


LOOPS = {
    "smc": lambda: ac.closed_loop(ac.steering_plant(), ac.smc_controller()),
    "ismc": lambda: ac.closed_loop(ac.steering_plant(), ac.ismc_controller()),
    "ismc-tanh": lambda: ac.closed_loop(ac.steering_plant(), ac.ismc_controller(boundary="tanh")),
    "feedforward": lambda: ac.closed_loop(ac.steering_plant(),
                                          ac.smc_controller(feedforward=True)),
    "actuator": lambda: ac.closed_loop(ac.steering_plant(), ac.smc_controller(), actuator=lag()),
    "user-pid": lambda: ac.closed_loop(ac.steering_plant(), pid()),
    "remus-smc": finned(ac.smc_controller),
    "remus-ismc": finned(ac.ismc_controller, a2=0.0225),  # conditional integration
    "remus-ismc-windup": finned(ac.ismc_controller, a2=0.0225, anti_windup=False),
}


@pytest.mark.parametrize("name", sorted(LOOPS))
def test_fused_and_interconnected_paths_agree(name):
    loop = LOOPS[name]()
    assert fused_block(loop) is not None
    if name.startswith("remus"):  # a 60° step, which saturates the fin, and a yaw moment
        kwargs = {"psi_d": np.radians(60.0), "d": lambda t: 0.5 * np.cos(t),
                  "params": {"N_rr": -80.0}}
    else:
        kwargs = {"x0": {"psi": 1.0}, "d": lambda t: 2.0 * np.cos(t), "params": {"N_r": -80.0}}
    if "r_d" in loop.input_labels:
        kwargs["inputs"] = {"r_d": 0.1, "rdot_d": 0.0}
        kwargs["psi_d"] = lambda t: 0.1 * t
    fused = ac.simulate(loop, TIMES, **kwargs)
    reference = ac.simulate(loop, TIMES, fused=False, **kwargs)
    assert fused.rhs_calls > 100 and reference.rhs_calls is None  # each took its path
    assert fused.output_labels == reference.output_labels
    np.testing.assert_allclose(fused.states, reference.states, rtol=0, atol=1e-9)
    np.testing.assert_allclose(fused.outputs, reference.outputs, rtol=1e-9, atol=1e-9)
    np.testing.assert_array_equal(fused.inputs, reference.inputs)


def test_the_fused_path_evaluates_each_block_once_per_call():
    # A controller that counts its evaluations: once per right-hand-side call, plus one
    # evaluation on the whole output grid; python-control's interconnection evaluates it
    # several times per call and once per output time.
    smc = ac.smc_controller().block
    calls = []

    def counted(t, x, u, p):
        calls.append(np.shape(t))
        return smc.output(t, x, u, p)

    loop = ac.closed_loop(ac.steering_plant(),
                          dataclasses.replace(smc, output=counted).nlsys())
    resp = ac.simulate(loop, TIMES, x0=[0, 0, 1.0])
    assert resp.rhs_calls > 100
    assert calls.count(()) == resp.rhs_calls  # scalar time: the solver's calls
    assert calls.count(TIMES.shape) == 1  # the outputs, once, on all 201 times
    assert len(calls) == resp.rhs_calls + 1
    calls.clear()
    reference = ac.simulate(loop, TIMES, x0=[0, 0, 1.0], fused=False)
    assert reference.rhs_calls is None
    assert len(calls) > 2 * resp.rhs_calls + TIMES.size
    np.testing.assert_allclose(resp.outputs, reference.outputs, rtol=1e-9, atol=1e-9)


def test_a_spliced_loop_takes_python_controls_path():
    # interconnect() of our systems with a block of python-control's own has no .block.
    plant, smc = ac.steering_plant(), ac.smc_controller()
    rudder = ct.tf2ss(ct.tf([1], [0.1, 1]), inputs="tau_c", outputs="tau", name="rudder")
    loop = ac.closed_loop(plant, smc, actuator=rudder)
    assert fused_block(loop) is None
    resp = ac.simulate(loop, TIMES, x0={"psi": 1.0})
    assert resp.rhs_calls is None
    assert abs(resp.outputs[0, -1]) < 1.0


def test_both_paths_fail_the_same_way():
    loop = ac.closed_loop(ac.steering_plant(), ac.smc_controller(law="sign-fixed"))
    errors = []
    for fused in (True, False):
        with pytest.raises(ac.SimulationError) as info:
            ac.simulate(loop, TIMES, x0={"psi": 1.0}, fused=fused)
        errors.append(info.value)
    assert errors[0].time < 0.2
    np.testing.assert_allclose(errors[0].time, errors[1].time, rtol=1e-9)


def test_fused_must_be_a_bool():
    loop = LOOPS["smc"]()
    with pytest.raises(TypeError, match="fused must be True or False"):
        ac.simulate(loop, TIMES, fused="yes")


# --------------------------------------------------------------------------
# The scalar fast paths of the blocks' equations give numpy's numbers
# --------------------------------------------------------------------------

VALUES = [-np.inf, -2.0, -1.0, -0.25, -0.0, 0.0, 0.5, 1.0, 3.0, np.inf, np.nan]


@pytest.mark.parametrize("low, high", [(-1.0, 1.0), (0.0, 1.0), (-np.inf, np.inf)])
def test_clip_of_a_float_is_numpys_clip(low, high):
    for x in VALUES:
        for value in (x, np.float64(x)):
            got = clip(value, low, high)
            assert isinstance(got, float)
            np.testing.assert_array_equal(got, np.clip(x, low, high))  # NaN stays NaN
    # a batch: arrays, and arrays of limits
    np.testing.assert_array_equal(clip(np.array(VALUES), low, high),
                                  np.clip(VALUES, low, high))
    limits = np.full(len(VALUES), high)
    np.testing.assert_array_equal(clip(np.array(VALUES), low, limits),
                                  np.clip(VALUES, low, limits))


@pytest.mark.parametrize("make", [
    lambda: ac.ismc_controller(),
    lambda: ac.ismc_controller(wrap=True, feedforward=True),
    lambda: ac.ismc_controller(REMUS, a1=0.3, beta=FIN_GAINS.beta, eps=FIN_GAINS.eps,
                               wrap=True, anti_windup=False),
])
def test_the_ismc_integrates_the_laws_heading_error(make):
    # z' = e1, computed without the law, is the law's own third output (bit for bit),
    # for one run and for a batch, the heading error far outside (-pi, pi] included.
    block = make().block
    rng = np.random.default_rng(3)
    u = rng.uniform(-6.0, 6.0, size=(len(block.inputs), 5))
    x = rng.uniform(-1.0, 1.0, size=(1, 5))
    p = dict(block.params)
    for k in range(5):
        (dz,) = block.update(0.0, x[:, k], list(u[:, k]), p)
        assert dz == block.output(0.0, x[:, k], list(u[:, k]), p)[2]
    np.testing.assert_array_equal(block.update(0.0, x, u, p)[0], block.output(0.0, x, u, p)[2])


def test_the_wrapped_heading_error_of_a_float_is_that_of_an_array():
    # One run's floats take math.ceil, a batch's arrays np.ceil: the same numbers, bit for
    # bit, from far turns to non-finite headings (NaN, not an exception from math.ceil).
    psi = np.array([-20.0, -np.pi, -3.0, 0.0, 0.25 + np.pi, 3.5, 7 * np.pi, 1e17, np.inf, np.nan])
    with np.errstate(invalid="ignore"):  # inf - inf, as before the fast path
        want = ac.heading_error(psi, 0.25, wrap=True)
        got = [ac.heading_error(float(value), 0.25, wrap=True) for value in psi]
    np.testing.assert_array_equal(got, want)
    assert np.all((want[:-2] > -np.pi) & (want[:-2] <= np.pi)) and np.isnan(want[-2:]).all()
    np.testing.assert_allclose(np.exp(1j * want[:7]), np.exp(1j * (psi[:7] - 0.25)), atol=1e-14)
