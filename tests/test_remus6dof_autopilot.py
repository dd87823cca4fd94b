"""The 6-DOF speed autopilot and the propeller: the law, its linear poles, the one-sided limit."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    Block,
    Remus6DOFParameters,
    block_of,
    compose,
    moment_actuator,
    remus6dof_plant,
    remus6dof_speed_controller,
    rudder_actuator,
    thrust_actuator,
    trace_block,
)
from auv_control.vehicles.actuators import THRUST_LIMIT

P = Remus6DOFParameters.prestero()
#: The surge mass (m - X_udot) [kg] and the nominal speed sqrt(-X_prop / X_uu) [m/s].
M_SURGE = P.m - P.X_udot
U0 = np.sqrt(-P.X_prop / P.X_uu)
#: python-control's linearize differences forward with eps = 1e-6: on the quadratic drag
#: X_uu u|u| that quotient is X_uu (2 u + eps) exactly (u > 0), the bias the closed forms add.
EPS = 1e-6


# -- the speed autopilot ----------------------------------------------------------


def test_speed_law_is_the_pi_over_the_drag_feedforward():
    speed = remus6dof_speed_controller()
    assert speed.input_labels == ["u_d", "u"]
    assert speed.state_labels == ["u_int"]
    assert speed.output_labels == ["thrust", "e_u"]
    # The gains are the only parameters: the nominal model is closed over.
    assert speed.params == {"kp_u": 14.0, "ki_u": 2.8}
    u_d, u, xi = 1.6, 1.5, -0.2
    thrust, e_u = speed.output(0, [xi], [u_d, u])
    # -X_uu u_d|u_d| - kp e - ki xi = 1.62 * 2.56 + 14 * 0.1 + 2.8 * 0.2 = 6.1072 N.
    assert thrust == pytest.approx(1.62 * 2.56 + 1.4 + 0.56, rel=1e-12)
    assert thrust == pytest.approx(6.1072, rel=1e-12)
    assert e_u == pytest.approx(-0.1, rel=1e-12)
    assert speed.dynamics(0, [xi], [u_d, u])[0] == pytest.approx(-0.1, rel=1e-12)
    # On speed with no integral the thrust is the feedforward: X_prop at u0.
    assert speed.output(0, [0.0], [U0, U0])[0] == pytest.approx(P.X_prop, rel=1e-12)
    # The propeller only pushes: far too fast asks for 0, far too slow for the limit.
    assert speed.output(0, [0.0], [U0, U0 + 2.0])[0] == 0.0
    assert speed.output(0, [0.0], [U0, 0.0])[0] == pytest.approx(3 * P.X_prop, rel=1e-12)
    assert remus6dof_speed_controller(thrust_max=5.0).output(0, [0.0], [U0, 0.0])[0] == 5.0
    # Params passed at run time change the gains, never the model (no X_uu among them).
    thrust = speed.output(0, [0.0], [U0, U0 - 0.1], params={"kp_u": 20.0})[0]
    assert thrust == pytest.approx(P.X_prop + 2.0, rel=1e-12)


def test_speed_feedforward_is_the_models_drag():
    model = P.replace(X_uu=-2.0)
    speed = remus6dof_speed_controller(model)
    assert speed.output(0, [0.0], [1.5, 1.5])[0] == pytest.approx(2.0 * 2.25, rel=1e-12)
    # The default limit is three times the model's X_prop.
    assert remus6dof_speed_controller(P.replace(X_prop=2.0)).output(0, [0.0], [2.0, 0.0])[0] \
        == pytest.approx(6.0, rel=1e-12)


@pytest.mark.parametrize("u_d", [U0, 1.4767])
def test_speed_loop_poles_are_the_closed_form(u_d):
    # Linearised about the run at u_d, (m - X_udot) u' = X_uu u|u| + thrust with the PI:
    # (m - X_udot) s² + (kp_u + 2 |X_uu| u_d) s + ki_u = 0.
    surge = Block(
        "surge", inputs=("thrust",), outputs=("u",), states=("u",),
        update=lambda t, x, u, p: [(P.X_uu * x[0] * np.abs(x[0]) + u[0]) / M_SURGE],
    )
    loop = compose([surge, block_of(remus6dof_speed_controller())], inplist=["u_d"]).nlsys()
    # On speed, the feedforward alone holds u_d: the integral is 0 at the equilibrium.
    np.testing.assert_allclose(loop.dynamics(0, [u_d, 0.0], [u_d]), 0.0, atol=1e-15)
    lin = ct.linearize(loop, [u_d, 0.0], [u_d])
    kp, ki = 14.0, 2.8
    slope = P.X_uu * (2 * u_d + EPS)  # d(X_uu u|u|)/du as linearize differences it
    np.testing.assert_allclose(lin.A, [[(slope - kp) / M_SURGE, -ki / M_SURGE], [1.0, 0.0]],
                               rtol=1e-8)
    poles = np.sort(lin.poles().real)
    np.testing.assert_allclose(np.imag(lin.poles()), 0.0, atol=1e-12)
    np.testing.assert_allclose(poles, np.sort(np.roots([M_SURGE, kp - slope, ki]).real),
                               rtol=1e-8)
    # The docstring's numbers: -0.351, -0.254 at u0 and -0.315, -0.283 at the 6-DOF trim.
    expected = [-0.351, -0.254] if u_d == U0 else [-0.315, -0.283]
    np.testing.assert_allclose(poles, expected, atol=5e-4)  # to the three decimals given
    # And the rule they were rounded from: the double pole at -0.3 rad/s at u0.
    assert 0.3**2 * M_SURGE == pytest.approx(2.83, abs=0.005)
    assert 2 * 0.3 * M_SURGE - 2 * abs(P.X_uu) * U0 == pytest.approx(13.84, abs=0.005)


def test_speed_controller_composes_with_the_plant_without_shared_parameters():
    loop = compose([block_of(remus6dof_plant()), block_of(remus6dof_speed_controller())],
                   inplist=["delta_r", "delta_s", "u_d", "d"])
    assert loop.inputs == ("delta_r", "delta_s", "u_d", "d")
    assert loop.states[-1] == "speed_u_int"
    assert {"kp_u", "ki_u"} <= set(loop.params)


def test_speed_law_traces_to_the_same_numbers():
    speed = block_of(remus6dof_speed_controller())
    functions = trace_block(speed).functions()
    p = np.array([14.0, 2.8])
    for x, u in (([-0.2], [1.6, 1.5]), ([0.0], [U0, U0 + 2.0]), ([0.0], [U0, 0.0])):
        out = np.empty(2)
        functions["output"](0.0, np.array(x), np.array(u), p, out)
        np.testing.assert_array_equal(out, speed.outputs_of(0.0, x, u, dict(speed.params)))
        dx = np.empty(1)
        functions["update"](0.0, np.array(x), np.array(u), p, dx)
        assert dx[0] == u[1] - u[0]


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"model": {"X_uu": -1.62}}, TypeError, "model must be a Remus6DOFParameters, got dict"),
        ({"kp_u": -1.0}, ValueError, "kp_u must be >= 0, got -1.0"),
        ({"ki_u": np.inf}, ValueError, "ki_u must be finite, got inf"),
        ({"ki_u": "2"}, TypeError, "ki_u must be a real number, got '2'"),
        ({"thrust_max": 0.0}, ValueError, "thrust_max must be > 0, got 0.0"),
        ({"name": ""}, TypeError, "name must be a non-empty str"),
    ],
)
def test_speed_controller_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        remus6dof_speed_controller(**kwargs)


# -- the propeller -----------------------------------------------------------------


def test_thrust_limit_holds_just_above_the_top_speed():
    # 3 X_prop = 11.58 N holds sqrt(3) u0 = 2.67 m/s against X_uu u|u|, above 2.5 m/s.
    assert THRUST_LIMIT == pytest.approx(3 * 3.86, rel=1e-12)
    assert np.sqrt(THRUST_LIMIT / -P.X_uu) == pytest.approx(2.67, abs=5e-3)
    # Its roll torque 3 |K_prop| is inside the restoring moment z_g W.
    assert 3 * abs(P.K_prop) == pytest.approx(1.63, abs=5e-3)
    assert P.z_g * P.m * P.g == pytest.approx(5.86, abs=5e-3)


def test_thrust_actuator_is_a_lag_with_a_one_sided_limit():
    prop = thrust_actuator(time_constant=0.5, max_thrust=10.0)
    assert prop.input_labels == ["thrust_c"] and prop.output_labels == ["thrust"]
    assert prop.params == {"propeller_time_constant": 0.5, "propeller_max": 10.0,
                           "propeller_max_rate": np.inf}
    # Inside [0, 10]: (c - x) / T; below 0 toward 0, not toward -10; above, toward 10.
    assert prop.dynamics(0, [2.0], [4.0])[0] == pytest.approx((4.0 - 2.0) / 0.5)
    assert prop.dynamics(0, [2.0], [-5.0])[0] == pytest.approx((0.0 - 2.0) / 0.5)
    assert prop.dynamics(0, [2.0], [50.0])[0] == pytest.approx((10.0 - 2.0) / 0.5)
    # The output is the state clipped to [0, 10] (module notes: RK45's dense output).
    assert prop.output(0, [-0.1], [0.0])[0] == 0.0
    assert prop.output(0, [10.5], [0.0])[0] == 10.0
    assert prop.output(0, [3.0], [0.0])[0] == 3.0
    # From 0 toward a command of 6 N: 6 (1 - exp(-t / T)).
    t = np.linspace(0.0, 2.0, 41)
    resp = ct.input_output_response(prop, t, 6.0, [0.0],
                                    solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    np.testing.assert_allclose(resp.outputs, 6.0 * (1 - np.exp(-t / 0.5)), atol=1e-9)
    # A reverse command from 4 N: 4 exp(-t / T), never below 0.
    resp = ct.input_output_response(prop, t, -6.0, [4.0],
                                    solve_ivp_kwargs={"rtol": 1e-10, "atol": 1e-12})
    np.testing.assert_allclose(resp.outputs, 4.0 * np.exp(-t / 0.5), atol=1e-9)
    assert np.min(resp.outputs) >= 0.0


def test_thrust_actuator_defaults_and_names():
    prop = thrust_actuator()
    assert prop.params["propeller_time_constant"] == 1.0
    assert prop.params["propeller_max"] == THRUST_LIMIT
    other = thrust_actuator(name="prop2", input="n_c", output="T")
    assert other.input_labels == ["n_c"] and other.state_labels == ["T"]
    assert set(other.params) == {"prop2_time_constant", "prop2_max", "prop2_max_rate"}


def test_fin_and_moment_limits_stay_symmetric():
    # The one-sided limit is the propeller's alone: the rudder and the moment actuator
    # still lag toward -max for a large negative command, and follow <name>_max.
    fin = rudder_actuator(0.1, np.radians(15))
    assert fin.dynamics(0, [0.0], [-1.0])[0] == pytest.approx(-np.radians(15) / 0.1)
    assert fin.output(0, [-0.3], [0.0])[0] == pytest.approx(-np.radians(15))
    act = moment_actuator(50.0, time_constant=0.2)
    assert act.dynamics(0, [0.0], [-100.0], params={"actuator_max": 20.0})[0] \
        == pytest.approx(-20.0 / 0.2)
    assert act.output(0, [-60.0], [0.0])[0] == -50.0


def test_thrust_actuator_traces_to_the_same_numbers():
    prop = block_of(thrust_actuator(max_thrust=10.0))
    functions = trace_block(prop).functions()
    p = np.array([1.0, 10.0, np.inf])
    for x, c in ((2.0, -5.0), (2.0, 4.0), (2.0, 50.0), (-0.1, 0.0), (10.5, 0.0)):
        dx, out = np.empty(1), np.empty(1)
        functions["update"](0.0, np.array([x]), np.array([c]), p, dx)
        functions["output"](0.0, np.array([x]), np.array([c]), p, out)
        assert dx[0] == prop.update(0.0, [x], [c], dict(prop.params))[0]
        assert out[0] == prop.outputs_of(0.0, [x], [c], dict(prop.params))[0]


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"time_constant": 0.0}, ValueError, "time_constant must be > 0, got 0.0"),
        ({"max_thrust": -1.0}, ValueError, "max_thrust must be > 0, got -1.0"),
        ({"max_thrust": "10"}, TypeError, "max_thrust must be a real number, got '10'"),
        ({"input": "thrust"}, ValueError, "input and output must differ, both are 'thrust'"),
        ({"name": 3}, TypeError, "name must be a non-empty str"),
    ],
)
def test_thrust_actuator_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        thrust_actuator(**kwargs)
