"""The 6-DOF REMUS 100 (Prestero 2001): coefficients, equations, trim, linearisation, and
the decoupled heading design flown on it."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    ModelRangeError,
    OperatingPointError,
    Remus6DOFParameters,
    SimulationError,
    remus6dof_derivatives,
    remus6dof_forces,
    remus6dof_heading_controller,
    remus6dof_heading_step,
    remus6dof_linearize,
    remus6dof_mass_matrix,
    remus6dof_plant,
    remus6dof_steering_matrices,
    remus6dof_trim,
    simulate_remus6dof,
)
from auv_control.vehicles.remus6dof import STATES
from auv_control.vehicles.remus6dof_parameters import FIELDS

P = Remus6DOFParameters.prestero()
IDX = {name: i for i, name in enumerate(STATES)}


def _neutral(**changes):
    """Prestero's vehicle made neutrally buoyant (B = W) and, by default, without prop torque."""
    return P.replace(B=P.m * P.g, **{"K_prop": 0.0, **changes})


# -- coefficients ----------------------------------------------------------------


def test_every_field_has_a_unit_and_a_source():
    assert tuple(FIELDS) == Remus6DOFParameters.fields()
    assert all(unit and source for _, unit, source in FIELDS.values())
    assert Remus6DOFParameters.units()["Y_vv"] == "kg/m"


def test_preset_is_table_b1_and_the_symmetric_option_obeys_the_hull_symmetry():
    # Table B.1 as four public transcriptions print it (module notes): the field-adjusted
    # sway and pitch cross-flow drag break two mirror relations of the hull, nothing else.
    assert (P.Y_vv, P.M_qq, P.K_pp, P.K_pdot, P.X_wq) == (-1310.0, -188.0, -0.13, -7.04e-2, -35.5)
    broken = [(a, b) for a, b, s in P.mirror_pairs() if getattr(P, a) != s * getattr(P, b)]
    assert broken == [("Y_vv", "Z_ww"), ("N_rr", "M_qq")]
    assert round(P.m * P.g, 1) == 299.0 and P.B == 306.0
    assert P.delta_max == pytest.approx(np.radians(13.6))  # Prestero Table 2.2
    # The symmetric option: Y_vv = Z_ww, M_qq = N_rr, and every mirror relation holds.
    sym = Remus6DOFParameters.prestero(cross_flow="symmetric")
    for a, b, sign in sym.mirror_pairs():
        assert getattr(sym, a) == sign * getattr(sym, b), (a, b)
    assert (sym.Y_vv, sym.M_qq) == (-131.0, -94.0)
    assert sym.replace(Y_vv=P.Y_vv, M_qq=P.M_qq) == P
    with pytest.raises(ValueError, match="cross_flow must be 'table' or 'symmetric', got 'sym'"):
        Remus6DOFParameters.prestero(cross_flow="sym")


def test_units_of_the_rate_product_terms():
    # A force from a product of two angular rates (X_qq q², Y_pq p q, Z_rp r p) needs
    # kg·m/rad² to give N = kg·m/s²; Prestero prints kg·m/rad (and kg/rad for Z_rp).
    units = Remus6DOFParameters.units()
    assert {units[k] for k in ("X_qq", "X_rr", "Y_pq", "Z_rp", "Y_rr", "Z_qq")} == {"kg·m/rad²"}
    assert {units[k] for k in ("K_pp", "M_qq", "N_rr", "M_rp", "N_pq")} == {"kg·m²/rad²"}


def test_munk_option_removes_the_munk_moments_and_stabilises_the_course():
    # Munk moments of a slender body: yaw (Y_vdot - X_udot) u v, pitch -(Z_wdot - X_udot) u w.
    q = Remus6DOFParameters.prestero(munk=False)
    assert q.N_uv == pytest.approx(P.N_uv - (P.Y_vdot - P.X_udot))
    assert q.M_uw == pytest.approx(P.M_uw + (P.Z_wdot - P.X_udot))
    assert q.N_uv == pytest.approx(-q.M_uw)  # the hull's mirror relation survives
    # The linear steering plane: one positive pole with the Munk moment, none without.
    assert np.max(np.linalg.eigvals(remus6dof_steering_matrices(P)[0]).real) > 0
    assert np.max(np.linalg.eigvals(remus6dof_steering_matrices(q)[0]).real) < 0
    with pytest.raises(TypeError, match="munk must be True or False"):
        Remus6DOFParameters.prestero(munk="no")


def test_parameter_errors_name_the_field():
    with pytest.raises(ValueError, match="unknown name 'Yvv'.*did you mean 'Y_vv'"):
        P.replace(Yvv=-1.0)
    with pytest.raises(ValueError, match="I_xx must be > 0"):
        P.replace(I_xx=0.0)
    with pytest.raises(ValueError, match="X_uu must be < 0"):
        P.replace(X_uu=1.0)
    with pytest.raises(ValueError, match="not positive definite"):
        P.replace(Y_vdot=40.0)  # m - Y_vdot < 0
    with pytest.raises(TypeError, match="N_rr must be a real number"):
        P.replace(N_rr="big")
    with pytest.raises(TypeError, match="Remus6DOFParameters"):
        remus6dof_plant({"m": 30.0})


def test_mass_matrix_is_symmetric_where_prestero_is_and_batches():
    M = remus6dof_mass_matrix(P.as_dict())
    # Rigid body about the CB with z_g: the -m z_g coupling of sway and roll.
    assert M[1, 3] == M[3, 1] == pytest.approx(-P.m * P.z_g)
    assert M[0, 4] == M[4, 0] == pytest.approx(P.m * P.z_g)
    assert M[5, 5] == pytest.approx(P.I_zz - P.N_rdot)
    batch = remus6dof_mass_matrix({**P.as_dict(), "m": np.array([30.0, 31.0])})
    assert batch.shape == (2, 6, 6)
    np.testing.assert_allclose(batch[1], remus6dof_mass_matrix(P.replace(m=31.0).as_dict()))


# -- equations -------------------------------------------------------------------


def test_surge_equation_balances_where_thrust_equals_axial_drag():
    # Straight and level with zero fins, the surge equation is X_uu u|u| + X_prop = 0:
    # u = sqrt(-X_prop / X_uu) = sqrt(3.86 / 1.62) = 1.5436 m/s.
    u0 = np.sqrt(-P.X_prop / P.X_uu)
    assert u0 == pytest.approx(1.5436, abs=1e-4)
    x = np.zeros(12)
    x[IDX["u"]] = u0
    # ... and 10 % faster it decelerates at (X_uu 1.21 u0² + X_prop) / (m - X_udot)
    # (z_g = 0 and B = W: no surge-pitch inertia coupling, no other force).
    x[IDX["u"]] = 1.1 * u0
    dx = remus6dof_derivatives(x, [0.0, 0.0, P.X_prop, 0.0], _neutral(z_g=0.0).as_dict())
    assert dx[0] == pytest.approx(-0.21 * P.X_prop / (P.m - P.X_udot), rel=1e-12)


def test_surge_from_rest_is_the_tanh_of_the_quadratic_drag():
    # (m - X_udot) u' = X_prop + X_uu u² from u = 0 (straight, level, B = W, z_g = 0) has
    # the solution u(t) = u0 tanh(t / tau), u0 = sqrt(-X_prop / X_uu),
    # tau = (m - X_udot) / (-X_uu u0) = 31.41 / (1.62 * 1.5436) = 12.56 s.
    params = _neutral(z_g=0.0)
    u0 = np.sqrt(-P.X_prop / P.X_uu)
    tau = (P.m - P.X_udot) / (-P.X_uu * u0)
    assert tau == pytest.approx(12.56, abs=0.01)
    t = np.linspace(0.0, 20.0, 21)
    run = simulate_remus6dof(remus6dof_plant(params), t, inputs={"thrust": P.X_prop},
                             rtol=1e-9, atol=1e-12)
    np.testing.assert_allclose(run.outputs[IDX["u"]], u0 * np.tanh(t / tau), atol=1e-7)
    np.testing.assert_allclose(run.outputs[IDX["x"]], u0 * tau * np.log(np.cosh(t / tau)),
                               atol=1e-6)  # x = integral of u


def test_hydrostatics_are_fossens_restoring_forces():
    # Fossen (1994) eq. 2.155, with the sign of a force on the right-hand side (-g(eta)),
    # derived by hand from W at r_g and B at r_b along the earth's z in body axes,
    # k = (-sin theta, cos theta sin phi, cos theta cos phi):
    #   X = -(W - B) s_t,  Y = (W - B) c_t s_f,  Z = (W - B) c_t c_f,
    #   K = (y_g W - y_b B) c_t c_f - (z_g W - z_b B) c_t s_f,
    #   M = -(z_g W - z_b B) s_t - (x_g W - x_b B) c_t c_f,
    #   N = (x_g W - x_b B) c_t s_f + (y_g W - y_b B) s_t.
    offsets = dict(x_g=0.01, y_g=-0.005, z_g=0.02, x_b=-0.004, y_b=0.003, z_b=-0.002)
    params = P.replace(**offsets)
    W, B = P.m * P.g, P.B
    xg, yg, zg, xb, yb, zb = offsets.values()
    for phi, theta in ((0.3, 0.0), (0.0, -0.4), (0.5, 0.7), (-1.0, 0.2)):
        x = np.zeros(12)
        x[IDX["phi"]], x[IDX["theta"]] = phi, theta
        F = remus6dof_forces(x, [0.0, 0.0, 0.0, 0.0], params.as_dict())
        sf, cf, st, ct_ = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
        expected = [
            -(W - B) * st, (W - B) * ct_ * sf, (W - B) * ct_ * cf,
            (yg * W - yb * B) * ct_ * cf - (zg * W - zb * B) * ct_ * sf,
            -(zg * W - zb * B) * st - (xg * W - xb * B) * ct_ * cf,
            (xg * W - xb * B) * ct_ * sf + (yg * W - yb * B) * st,
        ]
        np.testing.assert_allclose(F, expected, rtol=1e-12, atol=1e-12)


def _rx(a):
    return np.array([[1, 0, 0], [0, np.cos(a), -np.sin(a)], [0, np.sin(a), np.cos(a)]])


def _ry(a):
    return np.array([[np.cos(a), 0, np.sin(a)], [0, 1, 0], [-np.sin(a), 0, np.cos(a)]])


def _rz(a):
    return np.array([[np.cos(a), -np.sin(a), 0], [np.sin(a), np.cos(a), 0], [0, 0, 1]])


def test_zyx_kinematics():
    # Position: eta1' = Rz(psi) Ry(theta) Rx(phi) nu1, composed here from the elementary
    # rotations (Fossen 1994, eq. 2.13-2.15).
    # Attitude: checked through the inverse relation the body rates obey (Fossen 1994,
    # eq. 2.25): p = phi' - psi' s_t, q = theta' c_f + psi' c_t s_f,
    # r = -theta' s_f + psi' c_t c_f.
    p = P.as_dict()  # eta' = J(eta) nu does not depend on the forces
    rng = np.random.default_rng(4)
    for _ in range(3):
        x = np.zeros(12)
        x[:6] = rng.normal(0.0, 0.5, 6)
        phi, theta, psi = rng.uniform(-1.2, 1.2, 3)
        x[[IDX["phi"], IDX["theta"], IDX["psi"]]] = phi, theta, psi
        dx = remus6dof_derivatives(x, [0.0, 0.0, 0.0, 0.0], p)
        R = _rz(psi) @ _ry(theta) @ _rx(phi)
        np.testing.assert_allclose(dx[6:9], R @ x[:3], rtol=1e-12, atol=1e-12)
        dphi, dtheta, dpsi = dx[9:12]
        sf, cf, st, ct_ = np.sin(phi), np.cos(phi), np.sin(theta), np.cos(theta)
        np.testing.assert_allclose(
            [dphi - dpsi * st, dtheta * cf + dpsi * ct_ * sf, -dtheta * sf + dpsi * ct_ * cf],
            x[3:6], rtol=1e-12, atol=1e-12)
    # One case by hand: heading 90° (east), pitched up 30°, u = 2: east at 2 cos 30°, up 1.
    x = np.zeros(12)
    x[[IDX["u"], IDX["theta"], IDX["psi"]]] = 2.0, np.radians(30), np.pi / 2
    dx = remus6dof_derivatives(x, [0.0, 0.0, 0.0, 0.0], p)
    np.testing.assert_allclose(dx[6:9], [0.0, 2.0 * np.cos(np.radians(30)), -1.0], atol=1e-12)


def test_batch_derivatives_equal_the_runs_one_by_one():
    rng = np.random.default_rng(1)
    x = rng.normal(0, 0.1, (12, 3))
    x[0] += 1.5
    inputs = [np.array([0.1, -0.1, 0.0]), 0.05, 3.86, np.array([0.0, 1.0, -1.0])]
    p = {**P.as_dict(), "N_uv": np.array([-24.0, -20.0, -28.0]),
         "z_g": np.array([0.02, 0.0, 0.03])}
    batch = remus6dof_derivatives(x, inputs, p)
    for k in range(3):
        one = {key: (v[k] if np.ndim(v) else v) for key, v in p.items()}
        u_k = [np.ravel(u)[k] if np.ndim(u) else u for u in inputs]
        np.testing.assert_allclose(batch[:, k], remus6dof_derivatives(x[:, k], u_k, one),
                                   rtol=1e-12, atol=1e-14)


def test_steering_plane_is_the_6dof_restricted_to_the_plane():
    # Without roll coupling (z_g = 0) and neutral, the 6-DOF sway and yaw accelerations at
    # u = u0, w = p = q = phi = theta = 0 are the plane's, quadratic terms included.
    from auv_control import remus6dof_steering_plane

    params = _neutral(z_g=0.0)
    u0 = 1.4
    plane = remus6dof_steering_plane(params, u0)
    for v, r, dr in ((0.1, -0.2, 0.1), (-0.3, 0.4, -0.2)):
        x = np.zeros(12)
        x[[IDX["u"], IDX["v"], IDX["r"], IDX["psi"]]] = u0, v, r, 0.3
        full = remus6dof_derivatives(x, [dr, 0.0, -P.X_uu * u0**2, 1.0], params.as_dict())
        np.testing.assert_allclose(plane.dynamics(0, [v, r, 0.3], [dr, 1.0]),
                                   full[[IDX["v"], IDX["r"], IDX["psi"]]], rtol=1e-12)


def test_range_and_input_errors():
    p = P.as_dict()
    x = np.zeros(12)
    x[0] = 1.5
    with pytest.raises(ValueError, match=r"'delta_r' = 0.3 rad \(17.2°\) is outside the fin lim"):
        remus6dof_derivatives(x, [0.3, 0.0, 3.86, 0.0], p)
    with pytest.raises(ValueError, match=r"'delta_s'.*outside the fin limit.*\(13.6°\)"):
        remus6dof_derivatives(x, [0.0, -0.24, 3.86, 0.0], p)
    # NaN compares false with the limit: the finiteness check catches it first.
    with pytest.raises(ValueError, match=r"input 'delta_r' = nan is not finite.*\[rad\]"):
        remus6dof_derivatives(x, [np.nan, 0.0, 3.86, 0.0], p)
    with pytest.raises(ValueError, match=r"input 'thrust' = nan is not finite.*\[N\]"):
        remus6dof_derivatives(x, [0.0, 0.0, np.nan, 0.0], p, t=2.0)
    with pytest.raises(ValueError, match=r"input 'd' = .*inf.* is not finite.*\[N·m\]"):
        remus6dof_forces(x, [0.0, 0.0, 3.86, np.array([0.0, np.inf])], p)
    with pytest.raises(ValueError, match=r"x must have shape \(12,\) or \(12, N\).*\(11,\)"):
        remus6dof_derivatives(x[:11], [0.0, 0.0, 3.86, 0.0], p)
    with pytest.raises(ValueError, match=r"x must have shape.*got shape \(3, 12\)"):
        remus6dof_forces(np.zeros((3, 12)), [0.0, 0.0, 3.86, 0.0], p)
    entries = r"inputs must have 4 entries, \(delta_r, delta_s, thrust, d\); got 3"
    with pytest.raises(ValueError, match=entries):
        remus6dof_derivatives(x, [0.0, 0.0, 3.86], p)
    bad = x.copy()
    bad[IDX["w"]] = np.nan
    with pytest.raises(ModelRangeError, match="state 'w' is not finite"):
        remus6dof_derivatives(bad, [0.0, 0.0, 3.86, 0.0], p)
    bad = x.copy()
    bad[IDX["theta"]] = np.radians(-86.0)
    with pytest.raises(ModelRangeError, match=r"pitch \|theta\| = 86.0° .*singularity"):
        remus6dof_derivatives(bad, [0.0, 0.0, 3.86, 0.0], p)


def test_a_run_past_85_degrees_of_pitch_raises_simulation_error():
    with pytest.raises(SimulationError, match="pitch .* beyond 85°.*left the model's range"):
        simulate_remus6dof(remus6dof_plant(), 1.0, x0={"u": 1.5, "theta": 1.45, "q": 1.0},
                           inputs={"thrust": 3.86})
    # The plain simulators say the same: the model's range error becomes a SimulationError.
    from auv_control import simulate
    with pytest.raises(SimulationError, match="pitch .* left the model's range") as info:
        simulate(remus6dof_plant(), 1.0, x0={"u": 1.5, "theta": 1.45, "q": 1.0},
                 inputs={"thrust": 3.86})
    assert info.value.time > 0.0 and abs(info.value.state["theta"]) > np.radians(85.0)


# -- trim and linearisation ------------------------------------------------------


def test_neutral_trim_is_the_closed_form():
    # B = W: the surge equation alone sets u = sqrt(-X_prop / X_uu), and the propeller's
    # roll torque is held by the restoring moment: -z_g W sin(phi) + K_prop = 0.
    params = _neutral(K_prop=P.K_prop)
    plant = remus6dof_plant(params)
    op = remus6dof_trim(plant)
    assert op.result.success
    s = dict(zip(STATES, op.states, strict=True))
    assert s["u"] == pytest.approx(np.sqrt(-P.X_prop / P.X_uu), rel=1e-9)
    assert s["phi"] == pytest.approx(np.arcsin(P.K_prop / (P.z_g * P.m * P.g)), rel=1e-9)
    np.testing.assert_allclose([s[k] for k in "vwpqr"] + [s["theta"]], 0.0, atol=1e-10)
    np.testing.assert_allclose(op.inputs, [0.0, 0.0, P.X_prop, 0.0], atol=1e-10)


def test_prestero_trim_holds_depth_with_the_stern_planes():
    plant = remus6dof_plant()
    op = remus6dof_trim(plant, z=5.0, psi=0.4)
    s = dict(zip(STATES, op.states, strict=True))
    dx = plant.dynamics(0.0, op.states, op.inputs)
    np.testing.assert_allclose(np.delete(dx, [IDX["x"], IDX["y"]]), 0.0, atol=1e-8)
    assert (s["z"], s["psi"]) == (5.0, 0.4)
    # 7 N of buoyancy held by the stern planes within their limit; the surge equation
    # with the buoyancy's axial part: X_uu u² + X_prop - (W - B) sin(theta) = 0 (q = 0).
    assert -P.delta_max < op.inputs[1] < 0
    W = P.m * P.g
    assert s["u"] == pytest.approx(
        np.sqrt((P.X_prop - (W - P.B) * np.sin(s["theta"])) / -P.X_uu), rel=1e-9)


def test_trim_errors():
    plant = remus6dof_plant()
    with pytest.raises(ValueError, match=r"params has unknown name 'Nrr' "
                                         r"\(did you mean 'N_rr'\?\); accepted: B, I_xx"):
        remus6dof_trim(plant, params={"Nrr": 1.0})
    with pytest.raises(ValueError, match="thrust must be > 0"):
        remus6dof_trim(plant, thrust=-1.0)
    with pytest.raises(TypeError, match="6-DOF REMUS plant"):
        remus6dof_trim(ct.rss(2, 1, 1))
    # Roll at trim (p = q = r = 0): -z_g W cos(theta) sin(phi) + (K_prop / X_prop) T = 0 has
    # a solution only for T <= z_g W X_prop / |K_prop| = 0.0196 * 299.0 * 3.86 / 0.543 = 41.7 N.
    bound = P.z_g * P.m * P.g * P.X_prop / abs(P.K_prop)
    assert bound == pytest.approx(41.66, abs=0.01)
    assert remus6dof_trim(plant, thrust=0.99 * bound).result.success
    with pytest.raises(OperatingPointError, match=r"roll torque .* exceeds .* no heel holds it; "
                                                  r"a trim needs thrust <= 41.66 N"):
        remus6dof_trim(plant, thrust=1.01 * bound)
    # Without the Munk moment nothing but the stern planes holds the 7 N of buoyancy, and
    # they would need more than their limit (the search itself may go beyond it).
    with pytest.raises(OperatingPointError, match=r"beyond the fin limit ±13.6°") as info:
        remus6dof_trim(remus6dof_plant(Remus6DOFParameters.prestero(munk=False)))
    needed = float(str(info.value).split("delta_s = ")[1].split("°")[0])
    assert abs(needed) > 13.6


# python-control's linearize differences forward with eps = 1e-6. At v = 0 the quotient of
# v|v| is exactly eps (likewise r|r|, p|p|), so the linearisation carries a known bias
# M^-1 (Y_vv, ..., N_vv) eps in the v column (Y_rr/N_rr in r, K_pp in p): added to the
# closed forms below, which then hold to rounding.
EPS = 1e-6


def _block(lin, rows, cols):
    idx = lambda names: [lin.state_labels.index(n) for n in names]  # noqa: E731
    return lin.A[np.ix_(idx(rows), idx(cols))]


def test_sway_yaw_block_is_the_steering_plane_closed_form_when_roll_decouples():
    # z_g = 0 (no sway-roll inertia coupling, no roll restoring), neutral: the trim is
    # straight with phi = theta = 0 and v = 0, and the sway-yaw block of the 12-state
    # linearisation is M_s^-1 [[Y_uv u, (Y_ur - m) u], [N_uv u, (N_ur - m x_g) u]].
    # By hand at u0 = sqrt(3.86 / 1.62) = 1.5436 m/s, x_g = 0:
    #   M_s = [[m - Y_vdot, -Y_rdot], [-N_vdot, I_zz - N_rdot]] = [[65.98, -1.93], [-1.93, 8.33]],
    #   det = 65.98 * 8.33 - 1.93² = 545.889, M_s^-1 = [[8.33, 1.93], [1.93, 65.98]] / det;
    #   D = u0 [[-28.6, 5.22 - 30.48], [-24.0, -2.00]] = [[-44.147, -38.991], [-37.046, -3.087]];
    #   A = M_s^-1 D = [[-0.8046, -0.6059], [-4.6338, -0.5110]];
    #   trace -1.3156, det -2.3965: eigenvalues (-1.3156 ± 3.3640) / 2 = +1.0242, -2.3398;
    #   B_r = (1.93 * 9.64 + 65.98 * (-6.15)) u0² / det = -1.6899 (1/s² per rad).
    params = _neutral(z_g=0.0)
    lin = remus6dof_linearize(remus6dof_plant(params))
    A, B = remus6dof_steering_matrices(params)
    np.testing.assert_allclose(A, [[-0.8046, -0.6059], [-4.6338, -0.5110]], atol=6e-5)
    np.testing.assert_allclose(np.sort(np.linalg.eigvals(A).real), [-2.3398, 1.0242], atol=6e-5)
    assert B[1, 0] == pytest.approx(-1.6899, abs=6e-5)
    Ms = np.array([[65.98, -1.93], [-1.93, 8.33]])
    bias = np.linalg.solve(Ms, [[P.Y_vv, P.Y_rr], [P.N_vv, P.N_rr]]) * EPS
    np.testing.assert_allclose(_block(lin, "vr", "vr"), A + bias, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(lin[["v", "r"], ["delta_r", "d"]].D, 0.0)
    np.testing.assert_allclose(lin.B[[IDX["v"], IDX["r"]]][:, [0, 3]], B, rtol=1e-6, atol=1e-9)


def test_roll_couples_in_through_z_g():
    # With Prestero's z_g (neutral, no prop torque, so phi = 0 at trim) the lateral
    # block (v, p, r; phi) is M3^-1 [D3 | restoring] with
    # M3 = [[m - Y_vdot, -m z_g, -Y_rdot], [-m z_g, I_xx - K_pdot, 0], [-N_vdot, 0, I_zz - N_rdot]]
    # D3 = [[Y_uv u, 0, (Y_ur - m) u], [0, 0, m z_g u], [N_uv u, 0, N_ur u]] and the roll
    # restoring -z_g W in K. The sway-yaw entries then differ from the plane's.
    params = _neutral()
    lin = remus6dof_linearize(remus6dof_plant(params))
    u, m, mz = np.sqrt(-P.X_prop / P.X_uu), P.m, P.m * P.z_g
    M3 = np.array([[m - P.Y_vdot, -mz, -P.Y_rdot], [-mz, P.I_xx - P.K_pdot, 0.0],
                   [-P.N_vdot, 0.0, P.I_zz - P.N_rdot]])
    D = np.array([[P.Y_uv * u, 0.0, (P.Y_ur - m) * u, 0.0],
                  [0.0, 0.0, mz * u, -P.z_g * m * P.g],
                  [P.N_uv * u, 0.0, P.N_ur * u, 0.0]])
    quadratic = np.array([[P.Y_vv, 0.0, P.Y_rr, 0.0], [0.0, P.K_pp, 0.0, 0.0],
                          [P.N_vv, 0.0, P.N_rr, 0.0]])
    expected = np.linalg.solve(M3, D + EPS * quadratic)
    np.testing.assert_allclose(_block(lin, ["v", "p", "r"], ["v", "p", "r", "phi"]), expected,
                               rtol=1e-6, atol=1e-9)
    # The roll mode: K_pp p|p| has no slope at p = 0, so only K_pdot (through M3) changes
    # its linear poles; doubling K_pp leaves them where they are.
    lin2 = remus6dof_linearize(remus6dof_plant(params.replace(K_pp=2 * P.K_pp)))
    np.testing.assert_allclose(np.sort_complex(np.linalg.eigvals(lin2.A)),
                               np.sort_complex(np.linalg.eigvals(lin.A)), atol=1e-5)
    A, _ = remus6dof_steering_matrices(params, u)
    assert not np.allclose(_block(lin, "vr", "vr"), A, rtol=1e-3)


def test_at_the_rolled_trim_the_cross_flow_slope_enters_the_sway_yaw_block():
    # Prestero's trim heels the vehicle (phi* = -5.3°) and leaves a small sway v* > 0, where
    # Y_vv v|v| has the slope 2 Y_vv |v*| (with -1310, about 40 % of Y_uv u*): most of the
    # difference between the 12-state sway-sway entry and the plane's closed form at v0 = 0.
    plant = remus6dof_plant()
    op = remus6dof_trim(plant)
    s = dict(zip(STATES, op.states, strict=True))
    lin = remus6dof_linearize(plant)
    a6 = _block(lin, "vr", "vr")
    a0, _ = remus6dof_steering_matrices(P, s["u"])
    av, _ = remus6dof_steering_matrices(P, s["u"], s["v"])
    Ms = np.array([[P.m - P.Y_vdot, -P.Y_rdot], [-P.N_vdot, P.I_zz - P.N_rdot]])
    np.testing.assert_allclose(av - a0, np.linalg.solve(Ms, [[2 * P.Y_vv * abs(s["v"]), 0.0],
                                                             [2 * P.N_vv * abs(s["v"]), 0.0]]))
    assert 0.3 < (2 * P.Y_vv * abs(s["v"])) / (P.Y_uv * s["u"]) < 0.5
    assert abs(a6[0, 0] - av[0, 0]) < 0.2 * abs(a6[0, 0] - a0[0, 0])


# -- the decoupled design on the 6-DOF vehicle -----------------------------------


def test_heading_law_is_the_smc_through_the_linear_plane():
    u0 = 1.4767
    ctrl = remus6dof_heading_controller(P, u0, a1=0.2, beta=0.2, eps=0.2)
    A, B = remus6dof_steering_matrices(P, u0)
    v, r, psi, psi_d = 0.01, 0.02, 0.1, 0.0
    s = 0.2 * (psi - psi_d) + r  # inside the layer: |s| < eps
    rdot = -0.2 * r - 0.2 * s / 0.2
    delta, s_out, _ = ctrl.output(0, [], [psi_d, v, r, psi])
    assert s_out == pytest.approx(s)
    assert delta == pytest.approx((rdot - A[1, 0] * v - A[1, 1] * r) / B[1, 0])
    # Outside the layer the law asks for +beta (S < 0); with beta = 2 rad/s² that is
    # more than the rudder gives, and the command stops at the limit.
    assert ctrl.output(0, [], [np.pi, 0, 0, 0])[0] == pytest.approx(0.2 / B[1, 0])
    strong = remus6dof_heading_controller(P, u0, a1=0.2, beta=2.0, eps=0.2)
    assert strong.output(0, [], [np.pi, 0, 0, 0])[0] == pytest.approx(-P.delta_max)


def _offset(trim, A, B, a1=0.2, beta=0.2, eps=0.2):
    """e_ss = -(eps / (beta a1)) (B_r delta_r* + A_rv v*) (docs: the tolerance)."""
    return -eps / (beta * a1) * (B[1, 0] * trim["delta_r"] + A[1, 0] * trim["v"])


@pytest.mark.parametrize("deg", [30, 90])
def test_heading_step_on_6dof_matches_the_plane_up_to_the_roll_trim_offset(deg):
    # The rudder that keeps the rolled (phi* = -5.3°) 6-DOF trim straight is not the one
    # the plane's linear model expects with the trim's sway v*: at steady state the law
    # leaves rdot_d = B_r delta_r* + A_rv v* = -(beta / eps) a1 e_ss; the plane has none.
    # The difference of the two loops is the closed loop's response to that constant
    # term; on the linear plane its poles are -a1 and -beta/eps (real), so it rises
    # without overshoot to e_ss: |psi_6dof - psi_plane| <= |e_ss|, plus 0.05° for what the
    # linear argument leaves out (cross-flow terms, roll; the docs give the measured part).
    step = np.radians(deg)
    res = remus6dof_heading_step(step, T=50.0, dt=0.5, box=0.0)
    trim, six, plane = res.trim, res.six_dof, res.plane
    A, B = remus6dof_steering_matrices(P, trim["u"])
    e_ss = _offset(trim, A, B)
    assert 0 < e_ss < np.radians(1.0)
    tol = np.radians(0.05)
    # The plane settles on the command: from inside the boundary layer (30°) the error
    # decays as 1.25 e^{-0.2 t} - 0.25 e^{-t}, 0.002° at 50 s; the 90° step starts at the
    # layer's edge (|S| > eps) and arrives later.
    assert plane["psi"][-1] == pytest.approx(step, abs=np.radians(0.1))
    assert six["psi"][-1] - plane["psi"][-1] == pytest.approx(e_ss, abs=np.radians(0.01))
    assert np.max(np.abs(six["psi"] - plane["psi"])) < e_ss + tol
    # Acceptance bounds for "roll, pitch, depth and speed stay near the trim" (the docs):
    # the roll within 1.5 times the quasi-static heel of the turn, u* max|r| / g (the roll
    # moment m z_g u r against the restoring z_g W phi; the margin is the ringing of the
    # lightly damped roll mode, kicked by the rudder's sway force through -m z_g).
    heel = trim["u"] * np.max(np.abs(six["r"])) / P.g
    assert np.max(np.abs(six["phi"] - trim["phi"])) < 1.5 * heel
    assert np.max(np.abs(six["theta"] - trim["theta"])) < np.radians(0.5)
    assert np.max(np.abs(six["z"] - trim["z"])) < 0.02
    assert np.min(six["u"]) > 0.95 * trim["u"]
    assert np.max(np.abs(six["delta_r"])) < P.delta_max


def test_box_corners_run_as_one_batch_and_settle_on_their_own_trim_offsets():
    from auv_control import remus6dof_loop, trim_start
    from auv_control.studies.remus6dof import BOX_GROUPS

    step = np.radians(30.0)
    res = remus6dof_heading_step(step, T=40.0, dt=2.0, box=0.2)
    factors = res.corners["factors"]
    assert factors.shape == (16, 4) and set(np.unique(factors)) == {0.8, 1.2}
    trim = res.trim
    A, B = remus6dof_steering_matrices(P, trim["u"])  # the controller's nominal model
    for k, row in enumerate(factors):
        scaled = {name: getattr(P, name) * row[j]
                  for j, group in enumerate(res.groups) for name in BOX_GROUPS[group]}
        # Each corner's own trim sets its offset through the nominal law (as above); its
        # steering plane settles on the command, so their difference is that offset.
        plant = remus6dof_plant(P.replace(**scaled))
        op = remus6dof_trim(plant)
        own = dict(zip(STATES, op.states, strict=True), delta_r=op.inputs[0])
        diff = res.corners["psi"][k, -1] - res.corners["psi_plane"][k, -1]
        assert diff == pytest.approx(_offset(own, A, B), abs=np.radians(0.03)), row
    # One corner run alone through python-control equals its column of the batch.
    k = 6
    scaled = {name: getattr(P, name) * factors[k, j]
              for j, group in enumerate(res.groups) for name in BOX_GROUPS[group]}
    loop = remus6dof_loop(P, u0=trim["u"])
    x0 = trim_start(loop, inputs={"thrust": P.X_prop}).states  # the study's start
    t = res.time[:4]
    one = simulate_remus6dof(loop, t, x0=x0, params=scaled,
                             inputs={"psi_d": step, "z_d": 0.0, "thrust": P.X_prop})
    for key in ("psi", "phi", "theta", "z", "u"):
        np.testing.assert_allclose(res.corners[key][k, :4], one.outputs[key], atol=2e-6)


def test_chapter_8_turn_matches_prestero():
    # Prestero's chapter 8 manoeuvre (Figs. 8-1 to 8-3): rudder +4° at 10-40 s, -4° at
    # 40-70 s, neutrally buoyant, from a straight run at 1.54 m/s. His figures: yaw rate
    # -9.5°/s at 14 s, -9.0°/s mean over 25-38 s, +9.3°/s over 50-68 s, speed 1.38-1.40 m/s
    # in the turns (values read off his plots, whose grid is coarse: two public readings of
    # the 50-68 s mean differ by 0.3°/s, 9.3 against 9.0). Tolerances: 0.5°/s, and 0.03 m/s
    # around the middle of his 1.38-1.40 range; his exact initial state is not known.
    # The symmetric cross-flow set (Y_vv = -131, M_qq = -94) fails them by far: +6.4°/s at
    # 14 s (the wrong sign), 1.12 m/s.
    from scipy.integrate import solve_ivp

    def turn(params):
        p = params.replace(B=params.m * params.g).as_dict()
        rudder = np.radians(4.0)

        def rhs(t, x):
            delta = 0.0 if t < 10 else (rudder if t < 40 else -rudder)
            return remus6dof_derivatives(x, (delta, 0.0, p["X_prop"], 0.0), p)

        x0 = np.zeros(12)
        x0[0] = np.sqrt(-p["X_prop"] / p["X_uu"])
        t = np.arange(0.0, 68.01, 0.5)
        sol = solve_ivp(rhs, (0.0, 68.0), x0, t_eval=t, rtol=1e-6, atol=1e-8, max_step=0.1)
        r, u = np.degrees(sol.y[IDX["r"]]), sol.y[IDX["u"]]
        first, second = (t >= 25) & (t <= 38), (t >= 50) & (t <= 68)
        return r[t == 14.0][0], r[first].mean(), r[second].mean(), u[first].mean()

    r14, r1, r2, u1 = turn(P)
    np.testing.assert_allclose([r14, r1, r2], [-9.5, -9.0, 9.3], atol=0.5)
    assert u1 == pytest.approx(1.39, abs=0.03)
    r14, r1, r2, u1 = turn(Remus6DOFParameters.prestero(cross_flow="symmetric"))
    assert r14 > 0 and abs(u1 - 1.39) > 0.2
