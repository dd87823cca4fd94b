import numpy as np
import pytest

from auv_control import (
    SteeringParameters,
    ismc_controller,
    sliding_mode_law,
    smc_controller,
)

MODEL = SteeringParameters.paper()


def test_smc_signals_and_gains():
    smc = smc_controller(a1=2.0, beta=10.0, eps=0.25)
    assert smc.input_labels == ["psi_d", "v", "r", "psi"]
    assert smc.output_labels == ["tau", "s", "e1"]
    assert smc.nstates == 0
    # Only the gains are parameters: the nominal model is closed over.
    assert smc.params == {"a1": 2.0, "beta": 10.0, "eps": 0.25}


def test_ismc_signals_and_gains():
    ismc = ismc_controller(a1=2.0, a2=1.0, name="c")
    assert ismc.name == "c"
    assert ismc.state_labels == ["z"]
    assert ismc.params == {"a1": 2.0, "a2": 1.0, "beta": 20.0, "eps": 0.5}


def test_feedforward_adds_reference_inputs():
    smc = smc_controller(feedforward=True)
    assert smc.input_labels == ["psi_d", "r_d", "rdot_d", "v", "r", "psi"]
    u = [0.1, 0.2, 0.3, 0.4, -0.1, 0.9]
    expected = sliding_mode_law(0.1, 0.2, 0.3, 0.4, -0.1, 0.9, 0.0, MODEL.as_dict(),
                                1.0, 0.0, 20.0, 0.5)
    np.testing.assert_allclose(smc.output(0, [], u), expected)


@pytest.mark.parametrize("law", ["corrected", "reused", "printed"])
def test_ismc_output_is_the_law_with_its_state(law):
    model = MODEL.perturbed(1.1)
    ismc = ismc_controller(model, a1=1.5, a2=0.5, beta=12.0, eps=0.3, law=law)
    u = [0.2, 0.5, -0.3, 1.1]
    expected = sliding_mode_law(0.2, 0.0, 0.0, 0.5, -0.3, 1.1, 0.7, model.as_dict(),
                                1.5, 0.5, 12.0, 0.3, law=law)
    np.testing.assert_allclose(ismc.output(0, [0.7], u), expected)
    np.testing.assert_allclose(ismc.dynamics(0, [0.7], u), [1.1 - 0.2])


def test_call_time_gains_are_used():
    smc = smc_controller()
    u = [0.0, 0.0, 0.0, 1.0]
    tau_default = smc.output(0, [], u)[0]
    tau_strong = smc.output(0, [], u, params={"beta": 40.0})[0]
    assert tau_default == pytest.approx(-8.35 * 20.0)
    assert tau_strong == pytest.approx(-8.35 * 40.0)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"a1": 0.0}, ValueError, "a1 must be > 0, got 0.0"),
        ({"beta": -1.0}, ValueError, "beta must be > 0, got -1.0"),
        ({"eps": float("nan")}, ValueError, "eps must be finite"),
        ({"eps": "0.5"}, TypeError, "eps must be a real number"),
        ({"law": "printd"}, ValueError, r"law must be one of .* \(did you mean 'printed'\?\)"),
        ({"law": "reused"}, ValueError, "law must be one of 'corrected', 'sign-fixed', 'printed'"),
        ({"boundary": "sign"}, ValueError, "boundary must be one of 'sat', 'tanh'"),
        ({"wrap": 1}, TypeError, "wrap must be True or False"),
        ({"feedforward": "no"}, TypeError, "feedforward must be True or False"),
        ({"name": ""}, TypeError, "name must be a non-empty str"),
        ({"model": {"m": 40.0}}, TypeError, "model must be a SteeringParameters"),
    ],
)
def test_smc_rejections(kwargs, error, match):
    with pytest.raises(error, match=match):
        smc_controller(**kwargs)


def test_ismc_rejects_negative_integral_gain_and_accepts_zero():
    with pytest.raises(ValueError, match="a2 must be >= 0, got -0.1"):
        ismc_controller(a2=-0.1)
    assert ismc_controller(a2=0.0).params["a2"] == 0.0


def test_ismc_initial_integral_solves_the_surface():
    from auv_control import ismc_initial_integral

    z0 = ismc_initial_integral(1.2, psi_d=0.2, r0=0.3, r_d=0.1, a1=2.0, a2=0.5)
    # a1 e1 + e1' + a2 z = 2*1.0 + 0.2 + 0.5*z = 0
    assert z0 == pytest.approx(-4.4)
    assert ismc_initial_integral(3.5, psi_d=-3.0, wrap=True) == pytest.approx(
        -(3.5 + 3.0 - 2 * np.pi) / 0.25)


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"a2": 0.0}, ValueError, "a2 must be > 0, got 0.0"),
        ({"a1": -1.0}, ValueError, "a1 must be > 0"),
        ({"psi0": "1"}, TypeError, "psi0 must be a real number"),
        ({"r0": float("nan")}, ValueError, "r0 must be finite"),
        ({"wrap": None}, TypeError, "wrap must be True or False"),
    ],
)
def test_ismc_initial_integral_rejections(kwargs, error, match):
    from auv_control import ismc_initial_integral

    with pytest.raises(error, match=match):
        ismc_initial_integral(**({"psi0": 1.0} | kwargs))
