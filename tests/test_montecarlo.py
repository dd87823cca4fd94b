"""Monte Carlo study: samplers, reproducibility, convergence, executors, CLI, rejections."""

import concurrent.futures
import csv
import dataclasses
import importlib
import io
import json

import numpy as np
import pytest

from auv_control import (
    SimulationError,
    SteeringParameters,
    closed_loop,
    get_scenario,
    response_metrics,
    run_scenario,
    simulate,
    smc_controller,
    steering_plant,
    yaw_inertia,
)
from auv_control.cli import montecarlo as _cmd_montecarlo
from auv_control.controllers import sliding_mode as _controllers
from auv_control.plotting.montecarlo import _prefixed, plot_envelope, plot_histograms
from auv_control.simulation import batch as _batch
from auv_control.studies import montecarlo as _montecarlo
from auv_control.studies._montecarlo_setup import DEFAULT_SETUP
from auv_control.studies.montecarlo import (
    UNCERTAIN,
    MonteCarloResult,
    _sample_factors,
    monte_carlo,
)

# Fetched with importlib, as the tests patch attributes of these modules.
_cli = importlib.import_module("auv_control.cli.app")
_scenarios = importlib.import_module("auv_control.studies.scenario")

P = SteeringParameters.paper()
#: A short study (keeps tests quick): duration >= 2 * tail.
SHORT = {"duration": 6.0, "tail": 3.0}


@pytest.fixture(scope="module")
def study():
    """300 runs uniform in the +-20 % box, SMC, the paper's nominal case (20 s)."""
    return monte_carlo(300, box=0.2, seed=7, chunk_size=100)


# --- samplers ---------------------------------------------------------------

def test_uniform_fills_the_box_and_stays_inside():
    f = _sample_factors(4000, 10, 0.2, "uniform", seed=1)
    assert f.shape == (4000, 10)
    assert np.all((f >= 0.8) & (f <= 1.2))
    # 4000 draws: each coefficient gets within 1 % of the box's width of both ends.
    np.testing.assert_array_less(f.min(axis=0), 0.8 + 0.004)
    np.testing.assert_array_less(1.2 - 0.004, f.max(axis=0))


def test_corners_are_exactly_plus_minus_box_and_distinct():
    every = _sample_factors(2**4, 4, 0.25, "corners", seed=0)
    assert set(np.unique(every)) == {0.75, 1.25}
    assert len({tuple(row) for row in every}) == 16
    some = _sample_factors(100, 10, 0.2, "corners", seed=0)
    assert set(np.unique(some)) == {1 - 0.2, 1 + 0.2}  # exactly, as floats
    assert len({tuple(row) for row in some}) == 100


def test_lhs_has_one_sample_per_stratum():
    n, box = 50, 0.2
    f = _sample_factors(n, 10, box, "lhs", seed=2)
    strata = np.floor((f - (1 - box)) / (2 * box) * n).astype(int)
    for column in strata.T:
        np.testing.assert_array_equal(np.sort(column), np.arange(n))


def test_monte_carlo_corners_default_is_every_corner():
    mc = monte_carlo(None, sampler="corners", coefficients=("N_r", "I_z", "Y_v"),
                     seed=0, **SHORT)
    assert mc.n_runs == 8 and mc.factors.shape == (8, 3)
    np.testing.assert_allclose(mc.params["N_r"] / P.N_r, mc.factors[:, 0], rtol=1e-15)
    np.testing.assert_array_equal(mc.params["m"], P.m)  # not uncertain here


def test_same_seed_same_runs_other_seed_other_runs():
    a = monte_carlo(12, seed=5, **SHORT)
    b = monte_carlo(12, seed=5, **SHORT)
    c = monte_carlo(12, seed=6, **SHORT)
    np.testing.assert_array_equal(a.factors, b.factors)
    for key in a.metrics:
        np.testing.assert_array_equal(a.metrics[key], b.metrics[key])
    assert not np.allclose(a.factors, c.factors)
    assert monte_carlo(2, **SHORT).settings["seed"] >= 0  # fresh entropy, recorded


# --- the study --------------------------------------------------------------

def test_every_run_converges_in_the_20_percent_box(study):
    assert study.n_runs == 300 and study.coefficients == UNCERTAIN
    assert study.summary["fraction_converged"] == 1.0 and study.converged.all()
    assert np.all(study.final_error <= study.summary["threshold"])
    # The box is what was asked: each coefficient = nominal * factor in [0.8, 1.2].
    for j, name in enumerate(study.coefficients):
        np.testing.assert_allclose(study.params[name], getattr(P, name) * study.factors[:, j])
    assert np.all((study.factors >= 0.8) & (study.factors <= 1.2))


def test_worst_case_is_reported_with_its_parameters_and_reproduces(study):
    worst = study.summary["worst_settling_time"]
    i = worst["run"]
    assert worst["value"] == np.max(study.metrics["settling_time"])
    assert worst["factors"] == {c: study.factors[i, j] for j, c in enumerate(UNCERTAIN)}
    # Re-run the reported worst plant through the python-control loop, on the
    # study's output grid (metrics are interpolated between samples).
    plant = SteeringParameters(**worst["params"])
    loop = closed_loop(steering_plant(plant), smc_controller())
    times = _scenarios.Scenario("grid", duration=20.0, dt=study.settings["dt"]).times()
    resp = simulate(loop, times, x0=[0, 0, 1.0])
    again = response_metrics(resp, eps=0.5)
    assert again["settling_time"] == pytest.approx(worst["value"], abs=1e-4)
    ss = study.summary["worst_steady_state_error"]
    assert ss["value"] == np.max(study.metrics["steady_state_error_max"])


def test_constant_disturbance_offset_is_the_closed_form_in_every_run():
    # At rest the SMC's offset is eps d / (a1 beta J_model), whatever the plant.
    mc = monte_carlo(40, seed=3, scenario={"d": 2.0, "gains": {"a1": 2.0, "beta": 20.0,
                                                               "eps": 0.5}})
    expected = 0.5 * 2.0 / (2.0 * 20.0 * yaw_inertia(P.as_dict()))
    np.testing.assert_allclose(mc.final_error, expected, rtol=1e-4)
    assert mc.summary["fraction_converged"] == 1.0


def test_envelope_merged_over_chunks_equals_the_direct_statistics(study):
    env, psi = study.envelope, study.psi
    assert psi.shape == (300, 201)
    np.testing.assert_allclose(env["time"], np.linspace(0, 20, 201))
    np.testing.assert_array_equal(env["min"], psi.min(axis=0))
    np.testing.assert_array_equal(env["max"], psi.max(axis=0))
    np.testing.assert_allclose(env["mean"], psi.mean(axis=0), rtol=1e-12, atol=1e-15)
    np.testing.assert_allclose(env["std"], psi.std(axis=0), rtol=1e-9, atol=1e-15)
    np.testing.assert_allclose(env["percentiles"][50.0], np.median(psi, axis=0))
    np.testing.assert_allclose(psi[:, 0], 1.0)


def test_without_kept_headings_the_envelope_has_no_percentiles():
    mc = monte_carlo(6, seed=0, **SHORT, keep_psi=False, chunk_size=4)
    assert mc.psi is None and "percentiles" not in mc.envelope
    assert plot_envelope(mc).axes[0].get_legend() is not None


def test_csv_has_a_row_per_run_with_the_numbers(study):
    rows = list(csv.DictReader(io.StringIO(study.to_csv())))
    assert len(rows) == 300
    np.testing.assert_allclose([float(r["settling_time_s"]) for r in rows],
                               study.metrics["settling_time"])
    np.testing.assert_allclose([float(r["factor_N_r"]) for r in rows], study.factors[:, -1])
    assert rows[0]["converged"] == "1" and float(rows[0]["u0"]) == 10.0


def test_plots_have_units_and_legends(study):
    fig = plot_envelope(study)
    ax, ax_err = fig.axes
    assert ax_err.get_xlabel() == "time t [s]" and ax.get_ylabel() == "heading ψ [deg]"
    assert ax_err.get_ylabel() == "|ψ - ψ_d| [deg]" and ax_err.get_yscale() == "log"
    labels = [t.get_text() for t in ax.get_legend().get_texts()]
    assert labels[:4] == ["min - max", "5 - 95 %", "25 - 75 %", "median"] and len(labels) == 6
    fig = plot_histograms(study, bins=20)
    assert [a.get_xlabel() for a in fig.axes][0] == "2 % settling time [s]"
    # An SI prefix keeps the steady-state error's tick labels readable.
    worst = study.summary["worst_steady_state_error"]["value"]
    prefix = {0: "", 1: "m", 2: "µ", 3: "n"}[min(3, int(np.ceil(-np.log10(worst) / 3)))]
    assert fig.axes[2].get_xlabel() == f"steady-state error max |e1| [{prefix}rad]"


def test_progress_is_reported_per_chunk():
    calls = []
    monte_carlo(7, seed=0, **SHORT, chunk_size=3, progress=lambda *a: calls.append(a))
    assert calls == [(3, 7), (6, 7), (7, 7)]


# --- review findings -------------------------------------------------------

J = yaw_inertia(P.as_dict())  # the nominal model's yaw inertia, 8.35 kg m^2


def test_a_run_from_rest_with_a_small_offset_has_converged():
    # Disturbance rejection from rest: e1(0) = 0, so the 2 % band is 0 and no
    # settling time exists; the offset eps d / (a1 beta J) = 0.005988 rad is
    # below the 0.01 rad threshold, so every run has converged.
    mc = monte_carlo(6, seed=2, scenario={"x0": (0.0, 0.0, 0.0), "d": 2.0}, duration=10.0)
    offset = 0.5 * 2.0 / (1.0 * 20.0 * J)
    np.testing.assert_allclose(mc.final_error, offset, rtol=1e-3)
    assert np.all(np.isnan(mc.metrics["settling_time"]))
    assert mc.converged.all() and mc.summary["fraction_converged"] == 1.0
    # A larger disturbance leaves an offset above the threshold: not converged.
    mc = monte_carlo(2, seed=2, scenario={"x0": (0.0, 0.0, 0.0), "d": 4.0}, duration=10.0)
    assert 2 * offset > 0.01 and not mc.converged.any()


def test_the_steady_state_window_is_the_tail_argument():
    # 6 s with a 1 s window [5, 6] s: the error exp(-t) has dropped below
    # 0.01 rad by t = ln(100) = 4.6 s, so the nominal plant converges (the old
    # fixed 5 s window [1, 6] s took in the transient and said 0 %).
    mc = monte_carlo(3, box=1e-9, seed=0, duration=6.0, tail=1.0)
    assert mc.summary["fraction_converged"] == 1.0 and mc.settings["tail"] == 1.0
    assert np.all(mc.metrics["steady_state_error_max"] < np.exp(-(5.0 - 0.1)))
    # The same run, window [3, 6] s: max |e1| there is about e1(3) > 0.01.
    mc = monte_carlo(3, box=1e-9, seed=0, duration=6.0, tail=3.0)
    assert not mc.converged.any()
    assert np.all(mc.metrics["steady_state_error_max"] > np.exp(-3.0))


def test_partial_gains_keep_the_other_defaults():
    # a1 = 2 with the default beta = 20, eps = 0.5: the offset eps d / (a1 beta J).
    mc = monte_carlo(2, seed=0, scenario={"gains": {"a1": 2.0}, "d": 2.0}, duration=10.0)
    np.testing.assert_allclose(mc.final_error, 0.5 * 2.0 / (2.0 * 20.0 * J), rtol=1e-3)


def test_a_cosine_disturbance_defaults_to_one_rad_per_second():
    assert DEFAULT_SETUP["d_frequency"] == 1.0
    # From rest on the nominal plant the error is d_A cos t filtered by
    # 1 / (J (s + beta/eps)(s + a1)): amplitude 2 / (J |j + 40| |j + 1|).
    amplitude = 2.0 / (J * abs(1j + 40.0) * abs(1j + 1.0))
    mc = monte_carlo(2, box=1e-9, seed=0, scenario={"x0": (0.0, 0.0, 0.0), "d_amplitude": 2.0},
                     duration=20.0, tail=7.0)  # the window holds a whole period 2 pi
    np.testing.assert_allclose(mc.metrics["steady_state_error_max"], amplitude, rtol=1e-3)


def test_metrics_equal_those_of_the_reproduction_run():
    scenario = dataclasses.replace(get_scenario("nominal-smc"), duration=10.0)
    reference = response_metrics(run_scenario(scenario))
    mc = monte_carlo(1, box=1e-12, seed=0, scenario=scenario)
    assert mc.settings["dt"] == scenario.dt and mc.settings["duration"] == 10.0
    for key, value in reference.items():
        # Same grid, same solver and tolerances: equal to far below rtol = 1e-7.
        np.testing.assert_allclose(mc.metrics[key][0], value, rtol=1e-8, atol=1e-12,
                                   err_msg=key)
    # The peak moment is at the reaching phase, resolved by the 2 ms start grid:
    # close to the saturated value J beta = 167 N m plus the cancelled damping.
    assert reference["peak_moment"] > J * 20.0


def test_constants_are_defined_once():
    assert _montecarlo.UNCERTAIN is _scenarios.UNCERTAIN
    assert _montecarlo.CONTROLLERS is _batch.CONTROLLERS
    # The command line's copy (its parser imports no study): the same names.
    assert _cmd_montecarlo.SLIDING_MODE_CONTROLLERS == tuple(_batch.CONTROLLERS)
    assert _scenarios.CONTROLLERS is _batch.CONTROLLERS is _controllers.CONTROLLERS


def test_si_prefix_down_to_nano():
    values, unit = _prefixed(np.array([2e-10, 5e-10]), "rad")
    assert unit == "nrad"
    np.testing.assert_allclose(values, [0.2, 0.5])
    assert _prefixed(np.array([2e-5]), "rad")[1] == "µrad"
    assert _prefixed(np.array([0.02]), "%")[1] == "%"


def test_diverging_runs_are_marked_and_the_study_goes_on():
    # The law with only the sign mended diverges (at about 0.08 s) in every run.
    mc = monte_carlo(2, seed=0, scenario={"law": "sign-fixed"}, duration=10.0)
    assert mc.diverged.all() and not mc.converged.any() and mc.summary["diverged"] == 2
    assert np.all(np.isnan(mc.final_error))
    assert all(np.all(np.isnan(v)) for v in mc.metrics.values())
    assert np.all(np.isnan(mc.envelope["mean"])) and "percentiles" not in mc.envelope
    assert plot_envelope(mc).axes[0].get_title().endswith("2 diverged")
    assert plot_histograms(mc).get_suptitle().endswith("2 diverged")


def test_one_diverging_run_leaves_the_rest_of_its_chunk(monkeypatch):
    # Make the runs with the heaviest vehicles "diverge" and check the bookkeeping.
    real = _montecarlo.simulate_batch
    calls = []

    def flaky(*args, params, **kwargs):
        calls.append(len(params["m"]))
        if np.any(params["m"] > 1.1 * P.m):
            raise SimulationError("diverged", 0.1, {"psi": 1e9})
        return real(*args, params=params, **kwargs)

    monkeypatch.setattr(_montecarlo, "simulate_batch", flaky)
    mc = monte_carlo(10, seed=4, **SHORT, chunk_size=5)
    heavy = mc.params["m"] > 1.1 * P.m
    assert 0 < heavy.sum() < 10
    np.testing.assert_array_equal(mc.diverged, heavy)
    assert mc.summary["diverged"] == heavy.sum()
    assert np.all(np.isnan(mc.metrics["settling_time"][heavy]))
    assert not mc.converged[heavy].any()
    # The others have their metrics, each as if simulated on its own chunk.
    monkeypatch.setattr(_montecarlo, "simulate_batch", real)
    clean = monte_carlo(10, seed=4, **SHORT, chunk_size=1)
    np.testing.assert_allclose(mc.metrics["settling_time"][~heavy],
                               clean.metrics["settling_time"][~heavy], rtol=1e-6)
    np.testing.assert_allclose(mc.final_error[~heavy], clean.final_error[~heavy], rtol=1e-4)
    # The envelope covers the runs that did not diverge.
    np.testing.assert_array_equal(mc.envelope["max"], np.max(mc.psi[~heavy], axis=0))
    assert mc.summary["worst_settling_time"]["run"] in np.flatnonzero(heavy)
    rows = list(csv.DictReader(io.StringIO(mc.to_csv())))
    assert [int(r["diverged"]) for r in rows] == heavy.astype(int).tolist()
    # The plotted worst run is the slowest that has a heading.
    labels = [t.get_text() for t in plot_envelope(mc).axes[0].get_legend().get_texts()]
    slowest = int(np.nanargmax(np.where(heavy, np.nan, mc.metrics["settling_time"])))
    assert f"slowest to settle (run {slowest}, " in " ".join(labels)


# --- executors --------------------------------------------------------------

def _assert_same(a, b):
    np.testing.assert_array_equal(a.factors, b.factors)
    for key in a.metrics:
        np.testing.assert_array_equal(a.metrics[key], b.metrics[key])
    np.testing.assert_array_equal(a.psi, b.psi)
    assert repr(a.summary) == repr(b.summary)


#: An ISMC that settles in about 3 s (double pole at -2), run for 10 s.
FAST_ISMC = {"duration": 10.0, "gains": {"a1": 4.0, "beta": 20.0, "eps": 0.5}, "a2": 4.0,
             "controller": "ismc"}


@pytest.fixture(scope="module")
def serial():
    mc = monte_carlo(24, seed=11, scenario=FAST_ISMC, chunk_size=8)
    assert mc.settings["controller"] == "ismc" and mc.summary["fraction_converged"] == 1.0
    return mc


@pytest.mark.parametrize("pool", [concurrent.futures.ThreadPoolExecutor,
                                  concurrent.futures.ProcessPoolExecutor])
def test_executor_gives_the_serial_results(serial, pool):
    with pool(max_workers=2) as executor:
        mc = monte_carlo(24, seed=11, scenario=FAST_ISMC, chunk_size=8,
                         executor=executor)
    _assert_same(mc, serial)


def test_workers_give_the_serial_results(serial):
    mc = monte_carlo(24, seed=11, scenario=FAST_ISMC, chunk_size=8, workers=2)
    _assert_same(mc, serial)


def test_default_chunks_depend_on_n_alone_so_workers_cannot_change_a_number():
    # 4001 runs: ceil(4001 / 2000) = 3 chunks as even as can be (1334, 1333, 1334
    # runs); the layout is the same on one, two or three workers, hence every bit.
    kwargs = {"seed": 5, "coefficients": ("N_r", "I_z"), **SHORT}
    one = monte_carlo(4001, **kwargs)
    assert one.settings["chunk_size"] == 1334
    for workers in (2, 3):
        _assert_same(monte_carlo(4001, workers=workers, **kwargs), one)


def test_dask_distributed_executor_gives_the_serial_results(serial):
    distributed = pytest.importorskip("distributed")
    with distributed.Client(n_workers=2, threads_per_worker=1, processes=False,
                            dashboard_address=None) as client:
        mc = monte_carlo(24, seed=11, scenario=FAST_ISMC, chunk_size=8,
                         executor=client.get_executor())
    _assert_same(mc, serial)


# --- rejections -------------------------------------------------------------

@pytest.mark.parametrize(
    ("args", "kwargs", "error", "match"),
    [
        ((0,), {}, ValueError, "n must be >= 1"),
        ((2.5,), {}, TypeError, "n must be an int"),
        ((None,), {}, TypeError, "n must be an int"),
        ((4,), {"box": 0.0}, ValueError, "box must be > 0"),
        ((4,), {"box": 1.0}, ValueError, "box must be < 1"),
        ((4,), {"box": "0.2"}, TypeError, "box must be a real number"),
        ((4,), {"sampler": "sobol"}, ValueError, "sampler must be one of 'uniform'"),
        ((4,), {"sampler": "corner"}, ValueError, "did you mean 'corners'"),
        ((2000,), {"sampler": "corners"}, ValueError, "exceeds the 1024 corners"),
        ((4,), {"controller": "pid"}, ValueError, "controller must be one of"),
        ((4,), {"seed": -1}, ValueError, "seed must be >= 0"),
        ((4,), {"seed": 1.5}, TypeError, "seed must be a non-negative int"),
        ((4,), {"coefficients": "N_r"}, TypeError, "coefficients must be a sequence"),
        ((4,), {"coefficients": ()}, ValueError, "at least one coefficient"),
        ((4,), {"coefficients": ("N_rr",)}, ValueError, "did you mean 'N_r'"),
        ((4,), {"coefficients": ("N_r", "N_r")}, ValueError, "has a name twice"),
        ((4,), {"model": {}}, TypeError, "model must be a SteeringParameters"),
        ((4,), {"duration": 5.0}, ValueError,
         r"duration must be at least twice tail .*duration = 5.0 s, tail = 5.0 s"),
        ((4,), {"duration": 8.0, "tail": 4.5}, ValueError,
         r"duration must be at least twice tail .*duration = 8.0 s, tail = 4.5 s"),
        ((4,), {"tail": 0.0}, ValueError, "tail must be > 0"),
        ((4,), {"tail": "5"}, TypeError, "tail must be a real number"),
        ((4,), {"scenario": {"gains": {"betta": 1.0}}}, ValueError,
         r"scenario\['gains'\] has unknown name 'betta' \(did you mean 'beta'\?\)"),
        ((4,), {"scenario": {"gains": {"beta": 0.0}}}, ValueError, "beta must be > 0"),
        ((4,), {"scenario": {"gains": 2.0}}, TypeError, r"scenario\['gains'\] must be a dict"),
        ((4,), {"scenario": {"a2": -1.0, "controller": "ismc"}}, ValueError,
         "a2 must be >= 0"),
        ((4,), {"scenario": {"dt": 0.0}}, ValueError, "dt must be > 0"),
        ((4,), {"scenario": {"name": 3}}, TypeError, r"scenario\['name'\] must be a non-empty"),
        ((4,), {"duration": -1.0}, ValueError, "duration must be > 0"),
        ((4,), {"threshold": 0.0}, ValueError, "threshold must be > 0"),
        ((4,), {"chunk_size": 0}, ValueError, "chunk_size must be >= 1"),
        ((4,), {"grid": 1}, ValueError, "grid must be >= 2"),
        ((4,), {"keep_psi": 1}, TypeError, "keep_psi must be True, False or None"),
        ((4,), {"progress": "yes"}, TypeError, "progress must be a callable"),
        ((4,), {"workers": 0}, ValueError, "workers must be >= 1"),
        ((4,), {"workers": 2, "executor": concurrent.futures.ThreadPoolExecutor()},
         ValueError, "executor or workers, not both"),
        ((4,), {"executor": object()}, TypeError, "executor must be a concurrent.futures"),
        ((4,), {"scenario": {"psi0": 1.0}}, ValueError, "scenario has unknown name 'psi0'"),
        ((4,), {"scenario": {"gains": {"a1": 1.0, "beta": 20.0, "eps": -1.0}}}, ValueError,
         "eps must be >= 0"),
    ],
)
def test_rejections(args, kwargs, error, match):
    with pytest.raises(error, match=match):
        monte_carlo(*args, **kwargs)


def test_plot_rejections(study):
    with pytest.raises(TypeError, match="result must be a MonteCarloResult"):
        plot_envelope({})
    with pytest.raises(TypeError, match="result must be a MonteCarloResult"):
        plot_histograms(None)
    with pytest.raises(ValueError, match="bins must be >= 1"):
        plot_histograms(study, bins=0)
    with pytest.raises(TypeError, match="reference must be a real number"):
        plot_envelope(study, reference="0")


# --- command line -----------------------------------------------------------

@pytest.fixture
def cli(monkeypatch):
    # Only this command, so that the test does not depend on the others.
    monkeypatch.setattr(_cli, "_commands", lambda: (_cmd_montecarlo,))
    return _cli.main


def test_cli_end_to_end(cli, tmp_path, capsys):
    out = tmp_path / "mc"
    status = cli(["montecarlo", "-n", "30", "--seed", "4", "--chunk-size", "10",
                  "--sampler", "lhs", "--out", str(out), "--format", "svg"])
    assert status == 0
    captured = capsys.readouterr()
    assert "30 of 30 runs converged" in captured.out
    assert captured.err.count("montecarlo: ") == 3 and "30/30 runs" in captured.err
    names = {"runs.csv", "summary.json", "summary.md", "envelope.svg", "histograms.svg"}
    assert names <= {p.name for p in out.iterdir()}
    rows = list(csv.DictReader(io.StringIO((out / "runs.csv").read_text())))
    assert len(rows) == 30
    summary = json.loads((out / "summary.json").read_text())
    assert summary["settings"]["sampler"] == "lhs" and summary["summary"]["converged"] == 30
    worst = summary["summary"]["worst_settling_time"]
    assert float(rows[worst["run"]]["settling_time_s"]) == pytest.approx(worst["value"])
    markdown = (out / "summary.md").read_text()
    assert "Worst settling time" in markdown and "max |e1| over the last 5 s" in markdown
    assert "diverged (integration failed or ran away; counted, not in the statistics): 0" \
        in markdown
    assert summary["summary"]["diverged"] == 0 and summary["settings"]["tail"] == 5.0
    # A file that auv-control did not write is kept, unless --force.
    (out / "runs.csv").write_text("mine")
    capsys.readouterr()
    assert cli(["montecarlo", "-n", "5", "--out", str(out)]) == 2
    assert "runs.csv" in capsys.readouterr().err and (out / "runs.csv").read_text() == "mine"
    assert cli(["montecarlo", "-n", "5", "--out", str(out), "--force"]) == 0


def test_no_run_settled_is_said_not_given_a_run():
    # 2 s is shorter than ln(50)/a1 = 3.9 s: no run reaches the 2 % band.
    mc = monte_carlo(4, seed=0, duration=2.0, tail=1.0)
    assert np.all(np.isnan(mc.metrics["settling_time"])) and not mc.diverged.any()
    assert _cmd_montecarlo._worst_text(mc, "worst_settling_time", ".3f") == "none settled"
    assert "none settled" in _cmd_montecarlo._markdown(mc)
    labels = [t.get_text() for t in plot_envelope(mc).axes[0].get_legend().get_texts()]
    assert f"run {mc.summary['worst_settling_time']['run']} (none settled)" in labels
    # One run that never settled among settled ones is named as such, with the count.
    settled = monte_carlo(4, seed=0, **SHORT)
    times = settled.metrics["settling_time"].copy()
    times[2] = np.nan
    summary = dict(settled.summary, worst_settling_time=dict(
        settled.summary["worst_settling_time"], run=2, value=float("nan")))
    one = dataclasses.replace(settled, metrics=dict(settled.metrics, settling_time=times),
                              summary=summary)
    assert (_cmd_montecarlo._worst_text(one, "worst_settling_time", ".3f")
            == "run 2 never settled (1 of 4 runs did not settle)")
    worst = settled.summary["worst_settling_time"]
    assert (_cmd_montecarlo._worst_text(settled, "worst_settling_time", ".3f")
            == f"{worst['value']:.3f} s (run {worst['run']})")


@pytest.mark.parametrize(
    ("argv", "text"),
    [
        (["-n", "0"], "argument -n: must be an int >= 1, got 0"),
        (["-n", "1.5"], "argument -n: must be an int, got '1.5'"),
        (["--box", "1.5"], "argument --box: must be a number with 0 < value < 1, got 1.5"),
        (["--seed", "-3"], "argument --seed: must be an int >= 0, got -3"),
        (["--workers", "0"], "argument --workers: must be an int >= 1, got 0"),
        (["--chunk-size", "0"], "argument --chunk-size: must be an int >= 1, got 0"),
        (["--tail", "0"], "argument --tail: must be a number > 0, got 0"),
        (["--tail", "nan"], "argument --tail: must be a number > 0, got nan"),
    ],
)
def test_cli_bad_values_name_the_flag_exit_2_in_one_line(cli, tmp_path, capsys, argv, text):
    with pytest.raises(SystemExit) as info:
        cli(["montecarlo", "--out", str(tmp_path), *argv])
    assert info.value.code == 2
    err = capsys.readouterr().err
    assert text in err and err.count("\n") == 1 and "Traceback" not in err
    assert not any(tmp_path.iterdir())  # refused before the work


def test_cli_a_tail_too_long_for_the_horizon_exit_2(cli, tmp_path, capsys):
    assert cli(["montecarlo", "--out", str(tmp_path), "--tail", "10.5"]) == 2
    err = capsys.readouterr().err
    assert "duration must be at least twice tail" in err and err.count("\n") == 1


@pytest.mark.parametrize(
    "argv", [["--sampler", "sobol"], ["--controller", "pid"], ["-n", "x"], ["--format", "jpg"]]
)
def test_cli_bad_choices_exit_2(cli, capsys, argv):
    with pytest.raises(SystemExit) as info:
        cli(["montecarlo", *argv])
    assert info.value.code == 2
    assert capsys.readouterr().err.count("\n") == 1


def test_result_type():
    assert isinstance(monte_carlo(1, seed=0, **SHORT), MonteCarloResult)


def test_named_scenario_sets_the_disturbance_and_controller(cli, tmp_path, capsys):
    scenario = get_scenario("constant-smc")
    assert cli(["montecarlo", "-n", "10", "--scenario", "constant-smc",
                "--out", str(tmp_path)]) == 0
    rows = list(csv.DictReader(io.StringIO((tmp_path / "runs.csv").read_text())))
    # Offset at rest eps d / (a1 beta J_model), the same for every plant in the box.
    expected = scenario.eps * scenario.d_constant / (
        scenario.a1 * scenario.beta * yaw_inertia(scenario.model.as_dict()))
    np.testing.assert_allclose([float(r["final_error_rad"]) for r in rows], expected, rtol=1e-4)
    summary = json.loads((tmp_path / "summary.json").read_text())
    assert summary["settings"]["scenario"] == "constant-smc"
    assert summary["settings"]["duration"] == scenario.duration
    assert cli(["montecarlo", "-n", "2", "--scenario", "constant-smk",
                "--out", str(tmp_path)]) == 2
    assert "did you mean 'constant-smc'" in capsys.readouterr().err


def test_a_run_away_run_is_counted_not_averaged(monkeypatch):
    # With N_r = +50 a plant's yaw is unstable (the controller cancels its nominal -94);
    # the solver may even "succeed" with finite states near 1e17. simulate_batch calls
    # that a divergence (its bound), and the study counts the run, leaving it out of the
    # metrics and the envelope, while the others go on.
    real = _montecarlo.simulate_batch

    def unstable_when_heavy(*args, params, **kwargs):
        heavy = params["m"] > 1.1 * P.m
        params = dict(params) | {"N_r": np.where(heavy, 50.0, params["N_r"])}
        return real(*args, params=params, **kwargs)

    monkeypatch.setattr(_montecarlo, "simulate_batch", unstable_when_heavy)
    mc = monte_carlo(6, seed=4, **SHORT, chunk_size=6)
    heavy = mc.params["m"] > 1.1 * P.m
    assert 0 < heavy.sum() < 6
    np.testing.assert_array_equal(mc.diverged, heavy)
    assert mc.summary["diverged"] == heavy.sum() and not mc.converged[heavy].any()
    assert all(np.all(np.isnan(v[heavy])) for v in mc.metrics.values())
    assert np.all(np.isfinite(mc.metrics["settling_time"][~heavy]))
    assert np.all(np.isnan(mc.psi[heavy]))
    # The envelope is that of the others alone: |psi| <= psi(0) = 1 rad.
    np.testing.assert_array_equal(mc.envelope["max"], np.max(mc.psi[~heavy], axis=0))
    assert np.all(np.abs(mc.envelope["mean"]) <= 1.0)


def test_a_disturbance_far_beyond_the_authority_diverges_every_run():
    # d = 1e4 N m >> beta J = 167 N m on the nominal plant: the yaw rate runs away and
    # tau, which cancels the growing v r term, passes the divergence bound of simulate.
    loop = closed_loop(steering_plant(), smc_controller())
    with pytest.raises(SimulationError, match="diverged"):
        simulate(loop, SHORT["duration"], x0=[0, 0, 1.0], d=1e4)
    mc = monte_carlo(2, box=1e-9, seed=0, scenario={"d": 1e4}, **SHORT)
    assert mc.diverged.all() and mc.summary["diverged"] == 2
    assert mc.summary["converged"] == 0 and np.all(np.isnan(mc.final_error))


# --- convergence, each condition on its own (item 20 of issue 15) -------------------


def _offset_disturbance(offset, a1=1.0, beta=20.0, eps=0.5):
    """The constant d [N m] whose steady offset eps d / (a1 beta J) is `offset` [rad]."""
    return offset * a1 * beta * J / eps


def test_convergence_threshold_is_exact_on_either_side():
    # From rest the error rises to the offset eps d / (a1 beta J) and stays: 5 % under the
    # threshold converges, 5 % over does not (a threshold loosened by 10 % would say yes).
    for factor, expected in ((0.95, True), (1.05, False)):
        d = _offset_disturbance(factor * 0.01)
        mc = monte_carlo(2, box=1e-9, seed=0, scenario={"x0": (0.0, 0.0, 0.0), "d": d},
                         duration=10.0, tail=3.0, threshold=0.01)
        np.testing.assert_allclose(mc.final_error, factor * 0.01, rtol=1e-4)
        assert mc.converged.tolist() == [expected] * 2, factor
        # The window's max bounds the final error (why one test covers both).
        assert np.all(mc.final_error <= mc.metrics["steady_state_error_max"])


def test_a_run_that_never_settles_has_not_converged_however_small_its_error():
    # psi(0) = 0.3 rad: the 2 % band is 0.006 rad. A constant d holding the offset at
    # 0.008 rad keeps |e1| outside the band for ever (no settling time), yet the final and
    # steady-state errors are below the 0.01 rad threshold: not converged. The same with
    # no disturbance settles and converges.
    settle = {"x0": (0.0, 0.0, 0.3)}
    offset = settle | {"d": _offset_disturbance(0.008)}
    for scenario, expected in ((offset, False), (settle, True)):
        mc = monte_carlo(2, box=1e-9, seed=0, scenario=scenario, duration=10.0, tail=3.0)
        assert np.all(mc.metrics["steady_state_error_max"] < 0.01)
        assert np.isfinite(mc.metrics["settling_time"]).tolist() == [expected] * 2
        assert mc.converged.tolist() == [expected] * 2
        assert mc.summary["fraction_converged"] == float(expected)


def test_a_reference_over_time_is_each_runs_simulate():
    # A heading reference that turns by 0.3 rad with a 2 s time constant: as a callable and
    # as its values at the output times, both interpolated as simulate does. Each run's
    # final error equals simulate's on that run's plant, and the figure draws the reference.
    import matplotlib.pyplot as plt

    def turn(t):
        return 0.3 * (1.0 - np.exp(-t / 2.0))

    mc = monte_carlo(3, seed=4, duration=10.0, scenario={"psi_d": turn}, engine="numpy")
    times = np.asarray(mc.settings["reference_time"])
    np.testing.assert_allclose(mc.settings["psi_d"], turn(times), rtol=1e-15)
    table = monte_carlo(3, seed=4, duration=10.0, scenario={"psi_d": turn(times)},
                        engine="numpy")
    np.testing.assert_array_equal(table.final_error, mc.final_error)
    loop = closed_loop(steering_plant(), smc_controller())
    for i in range(3):
        plant = {name: float(mc.params[name][i]) for name in mc.coefficients}
        one = simulate(loop, times, x0=[0.0, 0.0, 1.0], psi_d=turn(times), params=plant)
        assert mc.final_error[i] == pytest.approx(abs(one.outputs["e1"][-1]), abs=1e-7)
    fig = plot_envelope(mc)
    try:
        line = [ln for ln in fig.axes[0].lines if ln.get_label() == "reference ψ_d"][0]
        t = mc.envelope["time"]
        np.testing.assert_allclose(line.get_ydata(), np.degrees(np.interp(t, times, turn(times))))
    finally:
        plt.close(fig)


@pytest.mark.parametrize(("psi_d", "error", "match"), [
    ([0.0, 1.0], ValueError, r"scenario\['psi_d'\] over time must have one value per output"),
    (lambda t: [t, t], TypeError, r"scenario\['psi_d'\] as a callable must return one number"),
    ("north", TypeError, r"psi_d must be a real number"),
])
def test_a_reference_over_time_that_does_not_fit_is_refused(psi_d, error, match):
    with pytest.raises(error, match=match):
        monte_carlo(2, seed=0, duration=10.0, scenario={"psi_d": psi_d})
