"""The 6-DOF REMUS plant in the compiled engine: pure equations traced, range checks apart."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_control import (
    Block,
    ModelRangeError,
    Remus6DOFParameters,
    batch_derivatives,
    block_of,
    compiled_available,
    compose,
    remus6dof_derivatives,
    remus6dof_mass_matrix,
    remus6dof_plant,
    trace_block,
)
from auv_control.vehicles.remus6dof import STATES, _inverse_mass

P = Remus6DOFParameters.prestero()
IDX = {name: i for i, name in enumerate(STATES)}


def _autopilot_output(t, x, u, p):
    # u = (psi_d, psi, r, theta, q): heading and pitch held by clipped PD laws on the fins.
    psi_d, psi, r, theta, q = u
    limit = p["fin_max"]
    delta_r = np.clip(p["k_psi"] * (psi - psi_d) + p["k_r"] * r, -limit, limit)
    delta_s = np.clip(p["k_theta"] * theta + p["k_q"] * q, -limit, limit)
    return [delta_r, delta_s, p["thrust_c"] + 0.0 * psi]


def autopilot():
    """A saturating heading and pitch autopilot, fins clipped to ±0.2 rad (inside ±13.6°)."""
    return Block(
        "ap", inputs=["psi_d", "psi", "r", "theta", "q"],
        outputs=["delta_r", "delta_s", "thrust"], output=_autopilot_output,
        params={"k_psi": 2.0, "k_r": 4.0, "k_theta": 2.0, "k_q": 2.0, "fin_max": 0.2,
                "thrust_c": P.X_prop},
    )


def six_dof_loop():
    return compose([block_of(remus6dof_plant()), autopilot()], inplist=["psi_d", "d"])


def _random_points(n_states, n_inputs, seed):
    rng = np.random.default_rng(seed)
    for _ in range(25):
        x = rng.normal(scale=0.3, size=n_states)
        x[IDX["u"]] += 1.5
        x[IDX["theta"]] = rng.uniform(-1.4, 1.4)  # up to 80°: tan(theta) and 1/cos large
        yield float(rng.uniform(0, 10)), x, rng.normal(scale=0.1, size=n_inputs)


@pytest.mark.parametrize("build", [lambda: block_of(remus6dof_plant()), six_dof_loop],
                         ids=["plant", "plant+autopilot"])
def test_traced_6dof_code_is_the_numpy_equations_to_the_bit(build):
    block = build()
    functions = trace_block(block).functions()
    p = np.array([float(v) for v in block.params.values()])
    for t, x, u in _random_points(len(block.states), len(block.inputs), seed=11):
        dx, y = np.empty(len(block.states)), np.empty(len(block.outputs))
        functions["update"](t, x, u, p, dx)
        functions["output"](t, x, u, p, y)
        params = dict(block.params)
        np.testing.assert_array_equal(dx, np.asarray(block.update(t, x, list(u), params), float))
        np.testing.assert_array_equal(y, np.asarray(block.outputs_of(t, x, list(u), params),
                                                    float))


def test_the_plant_update_is_remus6dof_derivatives_without_the_checks():
    block = block_of(remus6dof_plant())
    assert block.check is not None
    x = np.zeros(12)
    x[[IDX["u"], IDX["theta"]]] = 1.5, np.radians(86.0)  # beyond the check's 85°
    dx = np.asarray(block.update(0.0, x, [0.0, 0.0, P.X_prop, 0.0], dict(block.params)))
    # theta' = (sin(phi) q + cos(phi) r) / cos(theta) = 0 and x' = u cos(theta) by hand
    assert dx[IDX["theta"]] == 0.0
    np.testing.assert_allclose(dx[IDX["x"]], 1.5 * np.cos(np.radians(86.0)), rtol=1e-15)
    with pytest.raises(ModelRangeError, match=r"pitch \|theta\| = 86.0° is beyond 85°"):
        block.check(0.0, x, [0.0, 0.0, P.X_prop, 0.0], dict(block.params))
    # inside the range, the update is remus6dof_derivatives (the same operations)
    x[IDX["theta"]], inputs = 0.1, [0.1, -0.05, P.X_prop, 0.5]
    np.testing.assert_array_equal(block.update(0.0, x, inputs, dict(block.params)),
                                  remus6dof_derivatives(x, inputs, dict(block.params)))


def test_mass_matrix_inverse_by_elimination_is_the_inverse():
    # The elimination's inverse times remus6dof_mass_matrix is the identity, with the CG
    # off every axis (all the off-diagonal couplings present), for numbers and a batch.
    p = P.replace(x_g=0.01, y_g=-0.02, z_g=0.03).as_dict()
    M = remus6dof_mass_matrix(p)
    inv = np.array([[0.0 if e is None else e for e in row] for row in _inverse_mass(p)])
    np.testing.assert_allclose(inv @ M, np.eye(6), rtol=0, atol=1e-14)
    batch = {**p, "m": np.array([30.48, 35.0]), "N_rdot": np.array([-4.88, -6.0])}
    inverse = _inverse_mass(batch)
    for k in range(2):
        one = {key: (v[k] if np.ndim(v) else v) for key, v in batch.items()}
        by_run = np.array([[0.0 if e is None else np.broadcast_to(e, (2,))[k] for e in row]
                           for row in inverse])
        np.testing.assert_allclose(by_run @ remus6dof_mass_matrix(one), np.eye(6), atol=1e-14)


def test_composite_check_on_batch_arrays_names_the_run_past_85_degrees():
    loop = six_dof_loop()
    assert loop.check is not None
    x = np.zeros((len(loop.states), 3))
    x[loop.states.index("remus6dof_u")] = 1.5
    x[loop.states.index("remus6dof_theta")] = [0.1, -0.2, np.radians(-87.0)]
    u = [np.zeros(3), np.zeros(3)]
    params = dict(loop.params)
    with pytest.raises(ModelRangeError, match=r"pitch \|theta\| = 87.0° is beyond 85°") as info:
        loop.check(np.array([1.0, 2.0, 3.0]), x, u, params)
    # the run past the limit is the third: its time and its state
    assert info.value.time == 3.0
    np.testing.assert_allclose(info.value.state["theta"], np.radians(-87.0), rtol=1e-15)
    x[loop.states.index("remus6dof_theta"), 2] = 0.3
    assert loop.check(1.0, x, u, params) is None
    # and the numpy batch engine raises it from the right-hand side
    x[loop.states.index("remus6dof_theta"), 1] = np.radians(88.0)
    rhs = batch_derivatives(loop, 3, lambda t: [0.0, 0.0], {})
    with pytest.raises(ModelRangeError, match=r"88.0° is beyond 85°.*\(at t = 0.5 s\)"):
        rhs(0.5, x.reshape(-1))


def test_composite_check_passes_the_plant_its_fin_commands():
    # A controller whose clip is wider than the fins: the check sees its output on the
    # plant's delta_r input, and refuses it as the plant's system does.
    wide = autopilot().with_params({"fin_max": 0.5})
    loop = compose([block_of(remus6dof_plant()), wide], inplist=["psi_d", "d"])
    x = np.zeros(len(loop.states))
    x[loop.states.index("remus6dof_u")] = 1.5
    params = dict(loop.params)
    loop.check(0.0, x, [0.05, 0.0], params)  # delta_r = -2 * 0.05 = -0.1 rad: inside
    with pytest.raises(ValueError, match=r"'delta_r' = 0.3 rad \(17.2°\) is outside the fin"):
        loop.check(0.0, x, [-0.15, 0.0], params)
    with pytest.raises(ValueError, match=r"'delta_r'.*outside the fin limit"):
        loop.nlsys().dynamics(0.0, x, [-0.15, 0.0])


@pytest.mark.skipif(not compiled_available(), reason="numba is not installed")
def test_compiled_6dof_loop_matches_solve_ivp_of_the_numpy_equations():
    from auv_control import compile_loop

    loop = six_dof_loop()
    kernel = compile_loop(loop)
    names = kernel.traced.params
    n_runs = 3
    values = np.tile([float(loop.params[k]) for k in names], (n_runs, 1))
    values[:, names.index("N_rr")] *= [0.9, 1.0, 1.1]
    x0 = np.zeros((n_runs, len(loop.states)))
    x0[:, loop.states.index("remus6dof_u")] = 1.5
    x0[:, loop.states.index("remus6dof_theta")] = [0.05, 0.0, -0.05]
    times = np.linspace(0.0, 8.0, 41)
    constant = np.zeros((n_runs, 2))
    constant[:, loop.inputs.index("psi_d")] = [0.3, -0.3, 0.5]
    constant[:, loop.inputs.index("d")] = 0.2
    zeros = np.zeros_like(constant)
    states, outputs, _, status, _ = kernel.run(times, x0, values, (constant, zeros, zeros),
                                               rtol=1e-9, atol=1e-11)
    assert np.all(status == 0)
    for i in range(n_runs):
        params = {k: values[i, j] for j, k in enumerate(names)}
        rhs = batch_derivatives(loop, 1, lambda t, i=i: list(constant[i]), params)
        ref = solve_ivp(rhs, (0.0, 8.0), x0[i], t_eval=times, method="RK45", rtol=1e-9,
                        atol=1e-11)
        np.testing.assert_allclose(states[i], ref.y, rtol=0, atol=1e-6)
        # the heading settles on psi_d: the loop flew, the fins clipped at the start
        psi = states[i, loop.states.index("remus6dof_psi")]
        assert abs(psi[-1] - constant[i, 0]) < 0.05
        delta_r = outputs[i, loop.outputs.index("delta_r")]
        assert np.max(np.abs(delta_r)) == 0.2
