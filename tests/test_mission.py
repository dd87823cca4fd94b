"""Missions: LOS against its closed form in a current, the built-in survey, the metrics, the CLI.

The survey of issue 21 (four 200 m legs at 15 m in a 0.3 m/s current across
them, ILOS in front of the finned ISMC, the sliding-mode depth and the speed
autopilots, sampled at 20 Hz) is flown once per test session and checked
against what the issue asks of it.
"""

import csv

import numpy as np
import pytest

from auv_control import (
    MissionResult,
    RemusParameters,
    closed_loop,
    design_sliding_gains,
    fly_mission,
    ilos_gain,
    los_guidance,
    mission_metrics,
    mission_monte_carlo,
    mission_parts,
    ocean_current,
    remus_steering_plant,
    rudder_actuator,
    simulate,
    smc_controller,
    survey_waypoints,
)
from auv_control.cli import main

U, DELTA = 1.5, 20.0
ACROSS = ocean_current(0.3, np.pi / 2)  # toward the east: across the survey's north-south legs


def _plane_loop(kappa, current=ACROSS):
    plant = remus_steering_plant(u0=U, current=current)
    gains = design_sliding_gains(u0=U, box=0.1)
    smc = smc_controller(RemusParameters.prestero(), u0=U, a1=0.3, beta=gains.beta,
                         eps=gains.eps)
    los = los_guidance([[0.0, 0.0], [5000.0, 0.0]], DELTA, integral_gain=kappa)
    return closed_loop(plant, [los, smc], actuator=rudder_actuator())


@pytest.mark.parametrize("speed", [0.2, 0.3, 0.5])
def test_los_on_the_steering_plane_leaves_the_closed_form_offset(speed):
    # A straight, steady run: v = r = 0 and the rudder at 0 (the relative-velocity model
    # feels no force from a constant current), psi = psi_d, so U sin(atan(y_e / Delta)) = V
    # holds the offset y_e = Delta V / sqrt(U^2 - V^2) (DESIGN §10).
    loop = _plane_loop(0.0, ocean_current(speed, np.pi / 2))
    resp = simulate(loop, np.arange(0.0, 300.0, 0.5))
    expected = DELTA * speed / np.sqrt(U**2 - speed**2)
    assert resp.outputs["y_e"][-1] == pytest.approx(expected, rel=0.05)
    assert resp.outputs["y_e"][-1] == pytest.approx(expected, rel=1e-6)  # in fact, exactly


def test_ilos_on_the_steering_plane_drives_the_offset_to_zero():
    loop = _plane_loop(ilos_gain(U))
    resp = simulate(loop, np.arange(0.0, 400.0, 0.5))
    offset = DELTA * 0.3 / np.sqrt(U**2 - 0.3**2)
    assert abs(resp.outputs["y_e"][-1]) < 1e-3 * offset
    # The integral holds what LOS left: kappa y_int = the closed-form offset.
    y_int = resp.states[loop.state_labels.index("los_y_int"), -1]
    assert ilos_gain(U) * y_int == pytest.approx(offset, rel=1e-3)


def test_ilos_gain_damps_the_linearised_cross_track_error_critically():
    # s^2 + (U / Delta) s + U kappa / Delta^2 with kappa = U / 4: a double root at -U/(2 Delta).
    kappa = ilos_gain(U)
    roots = np.roots([1.0, U / DELTA, U * kappa / DELTA**2])
    np.testing.assert_allclose(roots, [-U / (2 * DELTA)] * 2, rtol=1e-6)
    with pytest.raises(ValueError, match="speed must be > 0, got 0.0"):
        ilos_gain(0.0)


@pytest.fixture(scope="module")
def survey():
    return fly_mission(current=ACROSS)


def test_the_survey_is_flown_as_the_issue_asks(survey):
    metrics = survey.metrics()
    limit = survey.parts.plant.params["delta_max"]
    assert [c.name for c in survey.parts.controllers] == ["ilos", "ref", "ismc", "depth",
                                                          "speed"]
    assert metrics["cross_track_rms"] < 1.0
    assert metrics["depth_error_max"] < 0.5
    for fin in ("delta_r", "delta_s"):
        assert np.max(np.abs(survey.signals[fin])) <= limit + 1e-12
    # The whole path is flown: every leg in order, and the last waypoint reached.
    legs = np.unique(np.round(survey.signals["leg"]))
    np.testing.assert_array_equal(legs, np.arange(len(survey_waypoints()) - 1))
    assert np.isfinite(metrics["time_to_complete"])


def test_the_survey_stays_within_its_numbers_beyond_the_band(survey):
    # Nothing hidden by the acquisition band: the largest error of the whole run is the
    # switch itself (the new leg's offset at the switching radius), and the depth error,
    # the roll and the speed stay within what a survey can use.
    metrics = survey.metrics()
    assert metrics["cross_track_max_all"] <= survey.parts.switch_radius + 0.5
    assert np.max(np.abs(np.degrees(survey.signals["phi"]))) < 15.0
    assert np.min(survey.signals["u"]) > 1.2


def _synthetic(y_e, leg, z, delta_r=None, commands=None):
    parts = mission_parts([[0, 0, 15], [100, 0, 15], [100, 50, 15]])
    n = len(y_e)
    time = np.arange(n, dtype=float)
    zeros = np.zeros(n)
    signals = {"y_e": np.asarray(y_e, float), "leg": np.asarray(leg, float), "z": np.asarray(z),
               "z_d": np.full(n, 15.0), "x": np.full(n, 100.0), "y": np.linspace(0, 50, n),
               "u": np.ones(n), "thrust": np.full(n, 2.0),
               "delta_r": zeros if delta_r is None else np.asarray(delta_r), "delta_s": zeros}
    if commands is not None:
        signals.update(delta_r_c=np.asarray(commands), delta_s_c=zeros)
    return MissionResult(time, signals, parts, 0.05, None)


def test_metrics_by_hand():
    # Leg 0: 3 m off until t = 2, then 0.5 m; leg 1: acquired at once, 0.1 m off. A dwell of
    # 1 s: leg 0 is in the band from t = 2 to its last time, 3; leg 1 from 4 to 6.
    y_e = [3.0, 3.0, 0.5, 0.5, 0.1, 0.1, 0.1]
    leg = [0, 0, 0, 0, 1, 1, 1]
    z = [15.0, 15.0, 15.2, 15.0, 14.9, 15.0, 15.0]
    limit = np.radians(13.6)
    m = mission_metrics(_synthetic(y_e, leg, z, delta_r=[0, limit, limit, 0, 0, 0, 0]),
                        dwell=1.0)
    counted = np.array([0.5, 0.5, 0.1, 0.1, 0.1])
    assert m["cross_track_rms"] == pytest.approx(np.sqrt(np.mean(counted**2)))
    assert m["cross_track_max"] == 0.5 and m["cross_track_max_all"] == 3.0
    assert m["acquisition_time_max"] == 2.0  # leg 0 from t = 0 to t = 2
    # Depth error from the first acquisition (t = 2) on: 0.2, 0, 0.1, 0, 0.
    assert m["depth_error_max"] == pytest.approx(0.2)
    assert m["depth_error_rms"] == pytest.approx(np.sqrt((0.04 + 0.01) / 5))
    assert m["rudder_time_at_limit"] == 2.0 and m["rudder_max"] == pytest.approx(13.6)
    assert m["thrust_work"] == pytest.approx(2.0 * 5.0)  # 2 N at 1 m/s until t = 5
    assert (m["legs_acquired"], m["legs_total"]) == (2, 2)
    # On the last leg (north 100, east 0 -> 50) within the switching radius of its end:
    # y = 50 * 6/6 at t = 6 is 0 m to go; y = 41.67 at t = 5 is 8.3 m < 10 m.
    assert m["time_to_complete"] == 5.0
    with pytest.raises(ValueError, match="acquisition must be > 0"):
        mission_metrics(_synthetic(y_e, leg, z), acquisition=0.0)
    with pytest.raises(ValueError, match="dwell must be >= 0"):
        mission_metrics(_synthetic(y_e, leg, z), dwell=-1.0)


def test_a_leg_in_the_band_for_less_than_the_dwell_is_not_acquired():
    # 5 m off for 99 s, in the band at the last second only: not acquired with the 5 s dwell,
    # so its whole time counts (one sample must not flip the verdict).
    y_e = [5.0] * 99 + [0.99]
    m = mission_metrics(_synthetic(y_e, [0] * 100, [15.0] * 100))
    assert m["acquisition_time_max"] == np.inf and m["legs_acquired"] == 0
    assert m["cross_track_rms"] == pytest.approx(np.sqrt((99 * 25 + 0.99**2) / 100))


def test_time_at_the_limit_is_the_command_beyond_it():
    limit = np.radians(13.6)
    commands = [0.0, 2 * limit, limit, 0.5 * limit, 0.0, 0.0, 0.0]
    fins = [0.0, 0.99 * limit, 0.999 * limit, 0.6 * limit, 0.0, 0.0, 0.0]  # a lag: never there
    m = mission_metrics(_synthetic([0.1] * 7, [0] * 7, [15.0] * 7, delta_r=fins,
                                   commands=commands))
    assert m["rudder_time_at_limit"] == 2.0 and m["stern_time_at_limit"] == 0.0


def test_a_leg_never_acquired_counts_whole():
    m = mission_metrics(_synthetic([2.0, 2.0, 3.0], [0, 0, 0], [15.0] * 3))
    assert m["acquisition_time_max"] == np.inf
    assert m["cross_track_rms"] == pytest.approx(np.sqrt((4 + 4 + 9) / 3))


@pytest.mark.parametrize("kwargs, error, match", [
    ({"guidance": "pure"}, ValueError, "guidance must be one of 'los', 'ilos', 'alos'"),
    ({"heading": "lqr"}, ValueError, "heading must be one of 'smc', 'ismc', 'pid'"),
    ({"depth": "mpc"}, ValueError, "depth must be one of 'smc', 'pid'"),
    ({"current": 0.3}, TypeError, "current must be an OceanCurrent"),
    ({"lookahead": -1.0}, ValueError, "lookahead must be > 0"),
    ({"waypoints": [[0, 0], [1, 1]]}, ValueError,
     r"waypoints must have shape \(n, 3\) with n >= 2"),
    ({"waypoints": [[0, 0, -5], [100, 0, 5]]}, ValueError,
     r"depths >= 0 m \(below the surface\); waypoints\[0\]"),
    ({"waypoints": "path.csv"}, TypeError, r"waypoints must be an array of numbers"),
])
def test_mission_parts_errors(kwargs, error, match):
    with pytest.raises(error, match=match):
        mission_parts(**kwargs)


def test_every_guidance_and_autopilot_flies_a_short_leg():
    points = [[0.0, 0.0, 15.0], [120.0, 0.0, 15.0]]
    for guidance, heading, depth in (("los", "smc", "pid"), ("alos", "pid", "smc")):
        res = fly_mission(points, current=ACROSS, guidance=guidance, heading=heading,
                          depth=depth, T=40.0)
        assert np.max(np.abs(res.signals["z"] - 15.0)) < 0.5, (guidance, heading, depth)
        assert np.max(np.abs(res.signals["y_e"])) < 5.0, (guidance, heading, depth)


def test_a_varying_current_is_fed_to_the_plant_and_a_dive_is_flown():
    points = [[0.0, 0.0, 10.0], [150.0, 0.0, 14.0]]  # a 4 m dive along the leg
    still = fly_mission(points, T=30.0, guidance="los")
    varying = ocean_current(0.3, np.pi / 2, time_constant=20.0, sigma=0.1, seed=3)
    moved = fly_mission(points, T=30.0, guidance="los", current=varying)
    # The plant's V_c input is the current's own seeded series: the vehicle drifts east.
    assert moved.response.inputs[moved.response.input_labels.index("V_c")] == pytest.approx(
        varying.speed_series(moved.time))
    assert np.max(np.abs(moved.signals["y"] - still.signals["y"])) > 1.0
    # The LOS depth reference follows the path down the leg (10 m + 4 m x along / 150 m).
    along = np.clip(moved.signals["x"] / 150.0, 0.0, 1.0)
    np.testing.assert_allclose(moved.signals["z_d"], 10.0 + 4.0 * along, atol=1e-9)
    with pytest.raises(ValueError, match="mission_monte_carlo draws constant currents"):
        mission_monte_carlo(2, points, current=varying)


def test_the_depth_pid_starts_at_its_trim_in_a_vertical_current():
    points = [[0.0, 0.0, 15.0], [120.0, 0.0, 15.0]]
    res = fly_mission(points, T=20.0, depth="pid", current=ocean_current(0.0, 0.0, 0.1))
    assert np.max(np.abs(res.signals["z"] - 15.0)) < 0.05  # a trim start: nothing to settle


def test_monte_carlo_is_seeded_and_draws_the_current():
    points = [[0.0, 0.0, 15.0], [80.0, 0.0, 15.0]]
    first = mission_monte_carlo(3, points, current=ACROSS, T=10.0, seed=4)
    again = mission_monte_carlo(3, points, current=ACROSS, T=10.0, seed=4)
    for one, other in zip(first, again, strict=True):  # NaN (not completed) equals itself
        assert one.keys() == other.keys()
        np.testing.assert_array_equal(list(one.values()), list(other.values()))
    speeds = [run["current_speed"] for run in first]
    assert all(0.0 <= s <= 0.3 for s in speeds) and len(set(speeds)) == 3
    # Batches of 2 give the runs of one batch of 3, to the solver's tolerance (rtol 1e-7):
    # a numpy batch integrates its runs as one state, so its steps depend on the batch.
    chunked = mission_monte_carlo(3, points, current=ACROSS, T=10.0, seed=4, chunk=2)
    for one, other in zip(first, chunked, strict=True):
        np.testing.assert_allclose(list(one.values()), list(other.values()), rtol=1e-6)
    # Without the box, a run is fly_mission in that run's current.
    run = mission_monte_carlo(1, points, current=ACROSS, T=10.0, seed=4, box=0.0)[0]
    alone = fly_mission(points, T=10.0, current=ocean_current(run["current_speed"],
                                                              run["current_direction"]))
    for key, value in alone.metrics().items():
        assert run[key] == pytest.approx(value, rel=1e-6, abs=1e-9, nan_ok=True), key
    with pytest.raises(ValueError, match="n_runs must be >= 1, got 0"):
        mission_monte_carlo(0, points)
    with pytest.raises(ValueError, match="chunk must be >= 1, got 0"):
        mission_monte_carlo(2, points, chunk=0)


def test_command_writes_the_figures_metrics_and_report(tmp_path, capsys):
    waypoints = tmp_path / "path.csv"
    waypoints.write_text("north,east,depth\n0,0,15\n100,0,15\n100,40,15\n")
    out = tmp_path / "out"
    status = main(["mission", "--waypoints", str(waypoints), "--current", "0.3", "90",
                   "--horizon", "30", "--out", str(out)])
    assert status == 0
    names = {p.name for p in out.iterdir()}
    assert {"mission_plan.png", "mission_signals.png", "metrics.csv", "report.md"} <= names
    with (out / "metrics.csv").open() as file:
        rows = list(csv.DictReader(file))
    assert [r["run"] for r in rows] == ["nominal"] and "cross_track_rms_m" in rows[0]
    assert "0.3 m/s toward 90°" in (out / "report.md").read_text()
    printed = capsys.readouterr()
    assert printed.out.count("wrote ") == 4 and "mission: 1/1 runs" in printed.err


def test_command_monte_carlo_adds_its_runs_to_the_nominal(tmp_path, capsys):
    out = tmp_path / "mc"
    assert main(["mission", "--runs", "2", "--horizon", "10", "--current", "0.2", "0",
                 "--out", str(out)]) == 0
    with (out / "metrics.csv").open() as file:
        rows = list(csv.DictReader(file))
    assert [r["run"] for r in rows] == ["nominal", "run 0", "run 1"]
    report = (out / "report.md").read_text()
    assert "| time to complete | s | nan | n/a | n/a | n/a |" in report  # 20 s: not complete
    assert "mission: 3/3 runs" in capsys.readouterr().err


@pytest.mark.parametrize("argv, match", [
    (["--current", "0.3"], "give SPEED DIRECTION"),
    (["--current", "-1", "0"], "SPEED must be >= 0"),
    (["--current", "0.3", "abc"], "argument --current: must be a number, got 'abc'"),
    (["--waypoints", "missing.csv"], "missing.csv"),
])
def test_command_errors(tmp_path, capsys, argv, match):
    assert main(["mission", *argv, "--out", str(tmp_path / "o")]) == 2
    err = capsys.readouterr().err
    assert match in err and err.count("\n") == 1
