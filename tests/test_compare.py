"""The comparison: controllers through every helper, the chattering metric, the command."""

import importlib

import numpy as np
import pytest

from auv_control import (
    Block,
    SteeringParameters,
    chattering_rms,
    closed_loop,
    compare,
    compare_controllers,
    compare_markdown,
    compare_scenarios,
    loop_transfer,
    margins,
    monte_carlo,
    plot_compare,
    sampled_controller,
    simulate,
    simulate_batch,
    simulate_sampled,
    sta_controller,
    steering_plant,
    yaw_inertia,
)
from auv_control.cli import compare as cli_compare
from auv_control.cli.app import main

study = importlib.import_module("auv_control.studies.compare")  # the module, not the function

M = 8.35  # I_z - N_rdot of the paper preset, rounded (the tuning's checks)
M_EXACT = yaw_inertia(SteeringParameters.paper().as_dict())
L = 2.0 / M_EXACT  # the bound on |d/dt (d / M)| of 2 cos t [rad/s^3]


@pytest.fixture(scope="module")
def tuned():
    return compare_controllers()


def test_tuning_gives_the_same_first_moment_and_the_smcs_pole(tuned):
    # kp = M beta; M (s + 1)^2 (s + p) with M (1 + 2 p) = kp: p = (20 - 1) / 2 = 9.5.
    pid = tuned["pid"].params
    assert pid["kp"] == pytest.approx(M * 20.0)
    assert pid["ki"] == pytest.approx(M * 9.5)
    assert pid["kd"] == pytest.approx(M * 11.5 + (1.93 * 10.0 - 94.0))
    assert tuned["lqr"].params["lqr_kpsi"] == pytest.approx(M * 20.0, rel=1e-8)
    for name in ("pid", "lqr"):
        u = {"psi_d": 0.0, "v": 0.0, "r": 0.0, "psi": 1.0}
        system = tuned[name]
        x0 = np.zeros(system.nstates)
        assert system.output(0, x0, [u[k] for k in system.input_labels])[0] == pytest.approx(
            -M * 20.0)


@pytest.mark.parametrize("name", ["pid", "lqr"])
def test_baselines_run_through_every_helper(tuned, name):
    plant, controller = steering_plant(), tuned[name]
    loop = closed_loop(plant, controller)
    resp = simulate(loop, 3.0, x0=[0, 0, 1.0])
    m = margins(loop_transfer(plant, controller))
    assert m.closed_loop_stable and m.phase_margin > 45.0
    batch = simulate_batch(3.0, controller=controller, x0=[0, 0, 1.0])
    np.testing.assert_allclose(np.ravel(batch.outputs["psi"])[-1], resp.outputs["psi"][-1],
                               atol=1e-5)
    mc = monte_carlo(3, controller=controller, seed=0, duration=3.0, tail=1.0)
    assert mc.n_runs == 3 and not any(mc.diverged)
    # 1 rad off at rest every perturbed plant gets the same first moment, kp e1(0) = 167.
    np.testing.assert_allclose(mc.metrics["peak_moment"], M * 20.0, rtol=1e-6)
    # Sampled at 20 Hz (the paper preset's computer), held: the first held moment is the
    # same 167 N m, and the loop still settles.
    digital = sampled_controller(controller, 0.05)
    assert digital.dt == 0.05
    held = simulate_sampled(plant, controller, 8.0, period=0.05, x0=[0, 0, 1.0])
    assert held.samples.outputs["tau"][0] == pytest.approx(-M * 20.0, rel=1e-6)
    assert abs(float(held.outputs["psi"][-1])) < 0.02


def test_chattering_is_high_frequency_content_not_step_dependent():
    # A smooth 2 cos t minus its 0.1 s centred mean leaves (1 - sin(0.05)/0.05) 2 cos t:
    # RMS (1 - sin(0.05)/0.05) sqrt(2), whatever the sampling step; a +-1 switching at
    # 50 Hz (five periods per 0.1 s: mean 0) keeps RMS 1 at every step.
    smooth = (1 - np.sin(0.05) / 0.05) * np.sqrt(2.0)
    for dt in (2e-3, 1e-3, 5e-4):  # 10, 20, 40 samples per switching period
        t = np.arange(0.0, 20.0 + dt / 2, dt)
        # (the trapezoidal moving mean errs by O(dt^2): 0.3 % of this small residual at 2 ms)
        assert chattering_rms(t, 2 * np.cos(t)) == pytest.approx(smooth, rel=5e-3)
        square = np.sign(np.sin(2 * np.pi * 50 * t + 0.1))
        assert chattering_rms(t, square) == pytest.approx(1.0, rel=0.02)
    with pytest.raises(ValueError, match="window = 5.0 s is longer than the run"):
        chattering_rms(t[:100], t[:100], window=5.0)
    with pytest.raises(ValueError, match="time must be 1-D and strictly increasing"):
        chattering_rms(t[::-1], t)
    with pytest.raises(ValueError, match="time must be 1-D"):
        chattering_rms(np.ones((2, 3)), np.ones(3))
    with pytest.raises(ValueError, match=r"tau must have shape \(n_t,\) or \(N, n_t\)"):
        chattering_rms(t, t[:-1])


@pytest.fixture(scope="module")
def sta_run(tuned):
    # The super-twisting's continuous case stands in sampled (10 ms here, to keep the test
    # short; 1 ms by default), beside the implicit and explicit laws at 20 and 50 ms.
    return compare({"sta": tuned["sta"]}, scenarios=["nominal", "d = 5 N·m", "d = 2 cos t"],
                   T=20.0, window=2 * np.pi, periods=(0.02, 0.05), fast_period=0.01)


@pytest.fixture(scope="module")
def smc_run(tuned):
    return compare({"smc": tuned["smc"]}, scenarios=["nominal", "d = 5 N·m"], T=15.0,
                   window=3.0)


def test_steady_metrics_do_not_depend_on_the_run_length(tuned):
    # The window is two periods of 2 cos t: a loop settled into its periodic steady
    # state (e^-a1t of the start is below 2e-6 rad after 13.4 s) scores the same over
    # 26 s and 32 s runs (the old metrics, total variation and energy over the whole
    # run, scored SMC 1.037 vs 1.130 over 20 s vs 30 s).
    runs = [compare({"smc": tuned["smc"]}, scenarios=["d = 2 cos t"], T=T, periods=())
            for T in (26.0, 32.0)]
    assert list(runs[0].cases) == ["smc"] and runs[0].settings["discretizations"] == ()
    for key in ("chattering", "rms_moment", "control_energy", "steady_state_error_max"):
        a, b = (r.metrics["smc"][key][0] for r in runs)
        assert a == pytest.approx(b, rel=2e-3), key
    # Inside its layer the SMC is linear: tau is smooth, so its chattering is the
    # smooth signal's ~4e-4 of its amplitude, far below the moment's RMS.
    assert runs[0].metrics["smc"]["chattering"][0] < 1e-3 * runs[0].metrics["smc"]["rms_moment"][0]
    # ... and its steady error is its linear response's amplitude 2 |G(j)| (the guide's).
    assert runs[0].metrics["smc"]["steady_state_error_max"][0] == pytest.approx(4.233e-3,
                                                                                rel=5e-3)


def test_scenarios_are_the_issues():
    names = [s["name"] for s in compare_scenarios()]
    assert names == ["nominal", "box -20 %", "box +20 %", "worst corner", "mirror corner",
                     "d = 5 N·m", "d = 2 cos t", "noise", "|tau| <= 50 N·m"]


def test_cases_continuous_and_sampled(tuned):
    # Continuous first, then each period and discretisation; the PID has no implicit form.
    result = compare({k: tuned[k] for k in ("smc", "pid")},
                     scenarios=["nominal", "d = 5 N·m", "|tau| <= 50 N·m"], T=10.0,
                     window=2.0, periods=(0.05,))
    assert list(result.cases) == ["smc", "pid", "smc explicit 50 ms", "pid explicit 50 ms",
                                  "smc implicit 50 ms"]
    assert result.settings["omitted"] == ["pid"]
    assert result.cases["smc implicit 50 ms"] == {
        "controller": "smc", "discretization": "implicit", "period": 0.05, "group": "sampled"}
    smc = result.metrics["smc"]
    j = result.scenarios.index("|tau| <= 50 N·m")
    for label in result.cases:
        assert result.metrics[label]["peak_moment"][j] <= 50.0 * (1 + 1e-12), label
        assert not any(result.metrics[label]["diverged"]), label
    assert smc["peak_moment"][j] == pytest.approx(50.0)
    nominal = result.scenarios.index("nominal")
    assert smc["peak_moment"][nominal] > 167.0  # M beta plus the cancellation
    for label in ("pid", "pid explicit 50 ms"):  # the same first moment, held or not
        assert result.metrics[label]["peak_moment"][nominal] == pytest.approx(167.0, rel=1e-6)
    # A constant moment d leaves the SMC at eps d / (a1 beta M); the PID's integral removes
    # it (still on its way at 10 s: its error at the end is a fraction of the SMC's).
    k = result.scenarios.index("d = 5 N·m")
    assert smc["steady_state_error_max"][k] == pytest.approx(0.5 * 5 / (20 * M), rel=0.05)
    assert abs(result.psi["pid"][-1, k]) < 0.2 * smc["steady_state_error_max"][k]
    text = compare_markdown(result)
    assert "| controller | run as | nominal | d = 5 N·m | |tau| <= 50 N·m |" in text
    assert "| smc | continuous |" in text and "| smc | implicit, 50 ms |" in text
    assert "| pid | explicit, 50 ms |" in text and "| pid | implicit" not in text
    assert "pid: no implicit form" in text and "## chattering [N·m]" in text


def test_implicit_smc_holds_the_widened_boundary_layer(smc_run):
    # A constant d = 5 N·m: the continuous and explicit SMC hold S = eps d / (beta M), the
    # implicit law (the layer eps + T beta) S = (eps + T beta) d / (beta M), at every period;
    # e1 = S / a1 (closed forms of the nominal model; the plant's damping is cancelled).
    k = smc_run.scenarios.index("d = 5 N·m")
    error = {label: m["steady_state_error_max"][k] for label, m in smc_run.metrics.items()}
    assert error["smc"] == pytest.approx(0.5 * 5 / (20 * M_EXACT), rel=0.01)
    for period in (0.02, 0.05):
        assert error[f"smc explicit {period * 1e3:g} ms"] == pytest.approx(error["smc"],
                                                                           rel=0.01)
    for period in (0.02, 0.05, 0.1):
        bound = (0.5 + period * 20) * 5 / (20 * M_EXACT)
        assert error[f"smc implicit {period * 1e3:g} ms"] == pytest.approx(bound, rel=0.01)
    # Numerical chattering: beta T / eps = 4 > 2 at 100 ms, the explicit law alternates
    # (tens of N m) and is biased off the heading; the implicit one computes its moment.
    nominal = smc_run.scenarios.index("nominal")
    explicit, implicit = smc_run.metrics["smc explicit 100 ms"], smc_run.metrics[
        "smc implicit 100 ms"]
    assert explicit["chattering"][nominal] > 10.0
    assert explicit["steady_state_error_max"][nominal] > 0.05
    assert implicit["chattering"][nominal] < 1e-4
    assert implicit["steady_state_error_max"][nominal] < 1e-5


def test_sta_without_disturbance_has_no_steady_error(sta_run):
    # The fixed-step RK4 of 2 ms used to hold the super-twisting 5.2e-5 rad off at -1.47 N m
    # with no disturbance at all (a solver artefact). Sampled, implicit, it slides: the
    # error decays as exp(-a1 t) with no floor (from 14 s to 19 s by e^-5), below 1e-6 rad
    # by 18 s, and the moment goes to zero; explicit, it sits on a floor of its chattering.
    assert sta_run.cases["sta implicit 10 ms"]["group"] == "continuous"
    assert "sta" not in sta_run.cases  # the switching law has no continuous run
    t = sta_run.time
    i, k, end = np.searchsorted(t, 14.0), np.searchsorted(t, 19.0), t >= 18.0
    for label in ("sta implicit 10 ms", "sta implicit 20 ms", "sta implicit 50 ms"):
        psi = sta_run.psi[label][:, 0]
        assert psi[k] / psi[i] == pytest.approx(np.exp(-5.0), rel=0.05), label
        assert np.max(np.abs(psi[end])) < 1e-6, label
        assert np.max(np.abs(sta_run.tau[label][end, 0])) < 1e-4, label
        # the steady metric is the exp(-a1 t) tail at the window's start, 20 - 2 pi s
        assert sta_run.metrics[label]["steady_state_error_max"][0] < 2 * np.exp(
            -(20.0 - 2 * np.pi)), label
    for label in ("sta explicit 20 ms", "sta explicit 50 ms"):
        psi = sta_run.psi[label][:, 0]
        assert abs(psi[k] / psi[i]) > 0.5 and abs(psi[k]) > 1e-4, label
    text = compare_markdown(sta_run)
    assert "| sta | implicit, 10 ms (for continuous) |" in text
    assert "its continuous case is the law sampled at 10 ms, implicit" in text


def test_implicit_sta_leaves_the_closed_form_error(sta_run):
    # Implicit, the super-twisting holds S_{k+1} = 0 as its nominal model predicts it, and
    # the disturbance moves S by T d / M over a sample: S = T d / M, e1 = S / (s + a1).
    # So d = 5 N m leaves e1 = T d / (M a1), and 2 cos t the amplitude T (2 / M) / |j + a1|.
    k, c = sta_run.scenarios.index("d = 5 N·m"), sta_run.scenarios.index("d = 2 cos t")
    for period in (0.01, 0.02, 0.05):
        m = sta_run.metrics[f"sta implicit {period * 1e3:g} ms"]
        assert m["steady_state_error_max"][k] == pytest.approx(period * 5 / M_EXACT, rel=0.02)
        assert m["steady_state_error_max"][c] == pytest.approx(
            period * L / abs(1j + 1.0), rel=0.2)
        # chatter-free: the held moment is a smooth function's staircase, below 0.05 N m
        assert m["chattering"][c] < 0.05
    # Explicit, z' = -k2 sgn S and k1 |S|^(1/2) are switched at the samples: the moment
    # chatters by tens of N m (k1 = 20, the SMC's first move).
    for period in (0.02, 0.05):
        assert sta_run.metrics[f"sta explicit {period * 1e3:g} ms"]["chattering"][c] > 10.0


def test_noise_is_read_at_the_samples(tuned):
    # The PID at rest reads kp (psi + n_psi) + kd (r + n_r) at every sample; the noise is an
    # independent draw at each sample (periods of whole 10 ms), so the held moment's RMS is
    # sigma sqrt(kp^2 + kd^2) with sigma = 1e-3.
    p = tuned["pid"].params
    result = compare({"pid": tuned["pid"]}, scenarios=["noise"], T=16.0, window=3.0,
                     periods=(0.02,))
    expected = 1e-3 * np.hypot(p["kp"], p["kd"])
    assert result.metrics["pid explicit 20 ms"]["rms_moment"][0] == pytest.approx(expected,
                                                                                   rel=0.1)
    held = result.tau["pid explicit 20 ms"][:, 0]
    steps = np.flatnonzero(np.diff(held))  # the moment changes at the samples only
    assert np.allclose(np.remainder(result.time[steps + 1] + 1e-9, 0.02), 0.0, atol=1e-6)
    # the same noise whatever the scenarios chosen (one realisation per seed)
    again = compare({"pid": tuned["pid"]}, scenarios=["nominal", "noise"], T=16.0,
                    window=3.0, periods=(0.02,))
    np.testing.assert_allclose(again.tau["pid explicit 20 ms"][:, 1], held, atol=1e-9)


def test_compare_rejects_bad_arguments(tuned):
    one = {"smc": tuned["smc"]}
    with pytest.raises(TypeError, match=r"periods must be a sequence .* got 0.05"):
        compare(one, periods=0.05)
    with pytest.raises(ValueError, match=r"periods\[1\] must be > 0"):
        compare(one, periods=(0.05, -1.0))
    with pytest.raises(ValueError, match="periods repeats 0.05 s"):
        compare(one, periods=(0.05, 0.05))
    with pytest.raises(ValueError, match=r"periods\[0\] = 40.0 s must be shorter than T"):
        compare(one, periods=(40.0,))
    with pytest.raises(TypeError,
                       match=r"discretizations must be a sequence .* give \('implicit',\)"):
        compare(one, discretizations="implicit")
    with pytest.raises(ValueError, match=r"discretizations\[0\] must be one of 'explicit', "
                       r"'implicit', got 'backward'"):
        compare(one, discretizations=("backward",))
    with pytest.raises(ValueError, match=r"scenarios\[0\] must be one of .*'nominal'"):
        compare(one, scenarios=["nomnal"])
    with pytest.raises(TypeError, match="scenarios must be a sequence of scenario names"):
        compare(one, scenarios="nominal")
    with pytest.raises(ValueError, match="fast_period must be > 0"):
        compare(one, fast_period=0.0)
    with pytest.raises(ValueError, match="window = 40.0 s must be shorter than T = 30.0 s"):
        compare(one, window=40.0)
    with pytest.raises(ValueError, match=r"controllers\['p'\] 'p' has no output 'tau'"):
        compare({"p": Block("p", ["psi"], ["u"], output=lambda t, x, u, p: [u[0]])})


def test_sta_has_the_same_first_moment_and_holds_every_scenario(tuned):
    # k1 = beta / sqrt(S0) at S0 = a1 e1(0) = 1: tau(0) = M (-k1 sqrt(1)) = -M beta.
    sta = tuned["sta"]
    k1, k2 = sta.params["k1"], sta.params["k2"]
    assert k1 == pytest.approx(20.0)
    assert k2 == pytest.approx(1.1 * 2.0 / M)
    assert sta.output(0, [0.0], [0.0, 0.0, 0.0, 1.0])[0] == pytest.approx(-M * 20.0)
    T = 0.01
    result = compare({"sta": sta}, T=3.0, window=1.0, periods=(), fast_period=T)
    label = "sta implicit 10 ms"
    assert not any(result.metrics[label]["diverged"])
    # Implicit, the first move is the one that reaches S_1 as predicted: with w = S0 = 1,
    # sqrt(S_1) = q, q^2 + T k1 q = 1 - T^2 k2, and tau(0) = M (-T k2 - k1 q) at rest.
    q = 0.5 * (np.sqrt((T * k1) ** 2 + 4 * (1 - T**2 * k2)) - T * k1)
    nominal = result.scenarios.index("nominal")
    assert result.metrics[label]["peak_moment"][nominal] == pytest.approx(
        M_EXACT * (T * k2 + k1 * q), rel=1e-6)


def test_plot_compare_draws_the_chosen_cases(sta_run):
    fig = plot_compare(sta_run, "d = 2 cos t")  # the continuous cases by default
    assert [line.get_label() for line in fig.axes[0].get_lines()] == ["sta implicit 10 ms"]
    fig = plot_compare(sta_run, "d = 2 cos t", cases=["sta explicit 20 ms", "sta implicit 20 ms"])
    styles = [line.get_linestyle() for line in fig.axes[1].get_lines()]
    assert styles == ["--", "-"]  # explicit dashed
    with pytest.raises(ValueError, match="cases must be labels of the result's cases"):
        plot_compare(sta_run, cases=["smc"])
    with pytest.raises(TypeError, match="cases must be a sequence of case labels"):
        plot_compare(sta_run, cases="sta implicit 20 ms")


def test_command_copies_the_studys_defaults():
    assert cli_compare.DEFAULT_PERIODS == study.DEFAULT_PERIODS
    assert cli_compare.DISCRETIZATIONS == study.DISCRETIZATIONS
    assert cli_compare.CONTROLLER_NAMES == tuple(compare_controllers())


def test_command_rejects_bad_arguments(tmp_path, capsys):
    assert main(["compare", "--controllers", "smc,foo", "--out", str(tmp_path)]) == 2
    assert "--controllers must be" in capsys.readouterr().err
    assert main(["compare", "--duration", "12", "--out", str(tmp_path)]) == 2
    assert "--duration must exceed the 4 pi s final window" in capsys.readouterr().err
    assert main(["compare", "--periods", "0.05,x", "--out", str(tmp_path)]) == 2
    assert "--periods must be 'none' or a comma-separated list" in capsys.readouterr().err
    assert main(["compare", "--discretization", "implicit,euler", "--out", str(tmp_path)]) == 2
    assert "--discretization must be a comma-separated list" in capsys.readouterr().err
    assert main(["compare", "--dt", "0.002", "--out", str(tmp_path)]) == 2
    assert "--dt is gone" in capsys.readouterr().err


def test_command_writes_the_report(tmp_path, capsys):
    out = tmp_path / "cmp"
    argv = ["compare", "--controllers", "smc", "--duration", "13", "--periods", "0.1",
            "--discretization", "implicit", "--out", str(out)]
    assert main(argv) == 0
    assert "wrote compare.md, metrics.csv" in capsys.readouterr().out
    assert {p.name for p in out.iterdir()} >= {"compare.md", "metrics.csv", "nominal.png",
                                               "disturbance.png", "noise.png",
                                               "sampled_100ms.png"}
    rows = (out / "metrics.csv").read_text().splitlines()
    assert rows[0] == "case,controller,discretization,period,scenario,metric,value,unit"
    assert len(rows) == 1 + 2 * 9 * 7  # two cases, nine scenarios, seven metrics
    assert rows[-1].startswith("smc implicit 100 ms,smc,implicit,0.1,|tau| <= 50 N·m,")
    text = (out / "compare.md").read_text()
    assert "| smc | continuous |" in text and "| smc | implicit, 100 ms |" in text


def test_a_case_label_given_twice_is_refused():
    # The super-twisting's continuous stand-in is its implicit law at fast_period: a
    # sampled case at the same period would overwrite it in the tables
    with pytest.raises(ValueError, match=r"the case 'sta implicit 1 ms' comes twice"):
        compare({"sta": sta_controller()}, periods=(0.001,), fast_period=0.001)
