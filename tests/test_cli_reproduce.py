"""`auv-control reproduce` end to end, reproduce() and the figures behind it."""

import csv
import dataclasses
import importlib
import json
import re

import numpy as np
import pytest

from auv_control import (
    figure_specs,
    get_scenario,
    paper_figure,
    plot_responses,
    predicted_error,
    reproduce,
    run_scenario,
    scenarios,
)
from auv_control.cli import main
from auv_control.plotting.responses import LINESTYLES
from auv_control.studies._reproduce_report import _setup_lines, _upper, _verdict
from auv_control.studies.metrics import METRIC_COLUMNS, METRIC_KEYS
from auv_control.studies.reproduce import (
    OVERSHOOT_FLOOR,
    SHORT_NAMES,
    TABLE_WIDTH,
    ReproduceResult,
    _run_all,
)

_simulation = importlib.import_module("auv_control.simulation.response")

# A subset that still draws six of the seven figures, in a few seconds.
SUBSET = ["nominal-smc", "constant-smc", "constant-ismc", "printed-law"]
OFFSET = 0.5 * 2.0 / (1.0 * 20.0 * (3.45 + 4.9))  # eps d / (a1 beta (I_z - N_rdot))


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    status = main(["reproduce", "--out", str(out), "--scenario", *SUBSET])
    return status, out


def one_line_error(capsys):
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.startswith("auv-control")
    return err


# --- end to end ---------------------------------------------------------------


def test_files_exist(written):
    status, out = written
    assert status == 0
    expected = {"fig2.png", "fig3.png", "fig4.png", "fig5.png", "fig7.png", "errata.png",
                "metrics.csv", "report.md"}
    assert expected <= {p.name for p in out.iterdir()}
    assert not (out / "fig6.png").exists()  # no cosine scenario was selected
    for name in expected - {"metrics.csv", "report.md"}:
        assert (out / name).read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    manifest = json.loads((out / ".auv-control-manifest.json").read_text())
    assert expected <= set(manifest)


def test_metrics_csv_parses_and_matches_closed_forms(written):
    _, out = written
    with open(out / "metrics.csv", newline="") as stream:
        rows = list(csv.DictReader(stream))
    assert [row["scenario"] for row in rows] == SUBSET
    assert list(rows[0]) == ["scenario", "controller", *(METRIC_COLUMNS[k] for k in METRIC_KEYS)]
    assert "settling_time_s" in rows[0] and "overshoot_pct" in rows[0]  # units in the header
    by_name = {row["scenario"]: {k: row[METRIC_COLUMNS.get(k, k)] for k in
                                 ("scenario", "controller", *METRIC_KEYS)} for row in rows}
    assert by_name["constant-ismc"]["controller"] == "ismc"
    # SMC offset under d = 2: the closed form; the ISMC removes it.
    np.testing.assert_allclose(
        float(by_name["constant-smc"]["steady_state_error_mean"]), OFFSET, rtol=1e-4)
    assert float(by_name["constant-ismc"]["steady_state_error_max"]) < 0.01 * OFFSET
    # Nominal SMC: e1 ~ e^{-a1 t} after a 0.025 s reaching phase.
    np.testing.assert_allclose(float(by_name["nominal-smc"]["settling_time"]), np.log(50),
                               atol=0.05)
    assert by_name["printed-law"]["settling_time"] == "nan"


def test_report_sets_claims_beside_numbers(written):
    _, out = written
    report = (out / "report.md").read_text()
    for name in ("fig2.png", "fig5.png", "errata.png"):
        assert f"]({name})" in report
    assert report.count("**The paper:**") == 6
    assert f"{OFFSET:.4g}" in report  # the measured and closed-form offset, 0.005988
    for name in SUBSET:
        assert f"| `{name}` |" in report


def test_report_prints_overshoot_noise_as_zero(written):
    _, out = written
    with open(out / "metrics.csv", newline="") as stream:
        raw = {row["scenario"]: float(row["overshoot_pct"]) for row in csv.DictReader(stream)}
    assert 0 < raw["constant-ismc"]  # a real overshoot, about 14 %
    assert raw["nominal-smc"] < OVERSHOOT_FLOOR  # at most integration noise, kept in the csv
    report = (out / "report.md").read_text()
    assert "`nominal-smc` (SMC): settles (2 %) at" in report
    line = next(x for x in report.splitlines() if x.startswith("- `nominal-smc`"))
    assert "overshoot 0 %" in line and "e-0" not in line.split("overshoot")[1].split(",")[0]
    assert f"overshoots below {OVERSHOOT_FLOOR:g} % of |e1(0)|" in report  # said once, up top
    row = next(x for x in report.splitlines() if x.startswith("| `nominal-smc` |"))
    assert row.split(" | ")[3] == "0"


def test_report_set_up_is_read_from_the_code(written, monkeypatch):
    _, out = written
    report = (out / "report.md").read_text()
    solver = _simulation.DEFAULT_SOLVER
    assert f"{solver['method']} with rtol {solver['rtol']}" in report
    monkeypatch.setitem(_simulation.DEFAULT_SOLVER, "rtol", 3e-5)
    assert "rtol 3e-05" in " ".join(_setup_lines(SUBSET))
    assert "1024 corners" in report and "`N_r = -94.0`" in report
    assert "a2 = 0.25 1/s² (= a1²/4: a critically damped ISMC surface)" in report
    assert "- Law: the corrected law, the one" in report
    assert _setup_lines(["printed-law"])[1].startswith(
        "- Law: the law as printed is the `printed-law` scenario")


def test_report_bounds_are_rounded_up(written):
    _, out = written
    report = (out / "report.md").read_text()
    with open(out / "metrics.csv", newline="") as stream:
        rows = {row["scenario"]: row for row in csv.DictReader(stream)}
    measured = float(rows["constant-smc"]["steady_state_error_mean_rad"])
    bound = re.search(r"a relative difference of at most ([0-9.e+-]+)\.", report)
    assert float(bound.group(1)) >= abs(measured / OFFSET - 1)
    assert "below 0.27" not in report and "stay below" not in report


@pytest.mark.parametrize(
    ("value", "digits", "text"),
    [
        (0.27477, 3, "0.275"),  # the ISMC's 0.2748 deg: never 'below 0.27'
        (0.27441, 3, "0.275"),  # to nearest it would be 0.274, below the value
        (4.321444563317122e-05, 4, "4.322e-05"),
        (0.25, 2, "0.25"),  # exact values stay
        (1999.1, 2, "2e+03"),
        (0.0, 4, "0"),
        (float("nan"), 4, "nan"),
    ],
)
def test_upper_rounds_towards_plus_infinity(value, digits, text):
    assert _upper(value, digits) == text
    if value == value:
        assert float(text) >= value


def test_upper_is_never_below_the_value():
    rng = np.random.default_rng(1)
    for value in 10.0 ** rng.uniform(-12, 6, 500):
        for digits in (2, 3, 4):
            assert float(_upper(value, digits)) >= value


def fake(**changes):
    """Metrics of a well-behaved run; `changes` replace some."""
    return {"settling_time": 4.0, "overshoot": 0.0, "steady_state_error_mean": 0.0,
            "steady_state_error_max": 1e-9, "reaching_time": 0.025, "peak_moment": 199.0,
            "control_energy": 6000.0, "chattering": 7.7} | changes


def test_fig6_verdict_bounds_the_largest_error_upwards():
    deg = 0.27441  # to nearest, 3 digits: 0.274 (false as a bound); upwards: 0.275
    m = {"cosine-smc": fake(steady_state_error_max=0.004233),
         "cosine-ismc": fake(steady_state_error_max=np.radians(deg))}
    text = _verdict("fig6", m, {})
    assert text.startswith("Not reproduced as worded: neither controller removes")
    assert "The error is at most 0.275 deg." in text and "0.274 deg" not in text
    m["cosine-ismc"] = fake(steady_state_error_max=1e-7)  # had the ISMC removed it
    assert _verdict("fig6", m, {}).startswith("Reproduced: the ISMC removes d1 = 2 cos t.")


def test_fig4_verdict_says_which_run_is_slowest():
    m = {"nominal-smc": fake(settling_time=3.944), "perturbed+20": fake(settling_time=4.133),
         "perturbed-20": fake(settling_time=3.75), "worst-corner": fake(settling_time=4.374)}
    text = _verdict("fig4", m, {})
    assert "it is also the slowest of the perturbed runs" in text
    # |3.75 / 3.944 - 1| = 4.92 %: bounded upwards to 2 digits, 5 %, not 4.9 %.
    assert "change the settling time by at most 5 %: scaling every coefficient" in text
    m["perturbed+20"] = fake(settling_time=5.0)
    text = _verdict("fig4", m, {})
    assert "is also the slowest" not in text
    assert "not the slowest: perturbed+20 takes 5 s" in text
    m["perturbed-20"] = fake(settling_time=3.75, steady_state_error_max=0.01)
    assert _verdict("fig4", m, {}).startswith("Not reproduced for `perturbed-20`")


def test_fig5_and_fig7_verdicts_follow_the_numbers():
    offset = OFFSET
    m = {"constant-smc": fake(steady_state_error_mean=offset, steady_state_error_max=offset),
         "constant-ismc": fake(steady_state_error_max=4e-5)}
    assert _verdict("fig5", m, {}).startswith("Reproduced for the ISMC")
    m["constant-ismc"] = fake(steady_state_error_max=offset)
    assert _verdict("fig5", m, {}).startswith("Not reproduced: the ISMC leaves an error")
    m = {n: fake() for n in ("nominal-ismc", "constant-ismc", "cosine-ismc", "combined-ismc")}
    assert _verdict("fig7", m, {}).startswith("Reproduced: the ISMC holds psi_d")
    m["combined-ismc"] = fake(steady_state_error_max=0.004717)
    text = _verdict("fig7", m, {})
    assert text.startswith("Partly reproduced")
    assert "at most 0.004717 rad (0.271 deg) remains in `combined-ismc`" in text


def test_stdout_has_table_and_destination(written, capsys):
    _, out = written
    status = main(["reproduce", "--out", str(out), "--scenario", "printed-law"])
    assert status == 0  # rewriting our own files needs no --force
    text = capsys.readouterr().out
    assert "settling_time_s" in text and "printed-law" in text
    assert f"to {out}" in text
    assert max(map(len, text.splitlines())) <= TABLE_WIDTH


def test_svg_format(tmp_path):
    status = main(["reproduce", "--out", str(tmp_path), "--format", "svg", "--workers", "1",
                   "--scenario", "printed-law"])
    assert status == 0
    assert b"<svg" in (tmp_path / "errata.svg").read_bytes()[:1000]


def test_list(tmp_path, capsys):
    assert main(["reproduce", "--list", "--out", str(tmp_path / "never")]) == 0
    text = capsys.readouterr().out
    for name in scenarios():
        assert name in text
    assert not (tmp_path / "never").exists()


# --- bad arguments: exit 2, one line, no traceback ------------------------------


def test_unknown_scenario(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path), "--scenario", "nominal-smv"]) == 2
    err = one_line_error(capsys)
    assert "unknown scenario 'nominal-smv' (did you mean 'nominal-smc'?)" in err


def test_bad_format(tmp_path, capsys):
    with pytest.raises(SystemExit) as exc:
        main(["reproduce", "--out", str(tmp_path), "--format", "jpg"])
    assert exc.value.code == 2
    err = one_line_error(capsys)
    assert "invalid choice: 'jpg'" in err


def test_out_is_a_file(tmp_path, capsys):
    target = tmp_path / "file.txt"
    target.write_text("mine")
    assert main(["reproduce", "--out", str(target), "--scenario", "printed-law"]) == 2
    assert "exists and is not a folder" in one_line_error(capsys)
    assert target.read_text() == "mine"


def test_foreign_file_needs_force(tmp_path, capsys):
    foreign = tmp_path / "errata.png"
    foreign.write_bytes(b"someone else's picture")
    args = ["reproduce", "--out", str(tmp_path), "--scenario", "printed-law"]
    assert main(args) == 2
    err = one_line_error(capsys)
    assert "errata.png" in err and "use --force" in err
    assert foreign.read_bytes() == b"someone else's picture"
    assert not (tmp_path / "metrics.csv").exists()  # refused before any work
    assert main([*args, "--force"]) == 0
    assert foreign.read_bytes()[:4] == b"\x89PNG"


@pytest.mark.parametrize("flag", ["--workers", "--jobs"])
def test_bad_workers_name_the_flag(tmp_path, capsys, flag):
    with pytest.raises(SystemExit) as info:
        main(["reproduce", "--out", str(tmp_path), flag, "0"])
    assert info.value.code == 2
    assert f"argument {flag}: must be an int >= 1, got 0" in one_line_error(capsys)


def test_workers_is_the_flag_and_jobs_a_hidden_alias(capsys):
    from auv_control.cli.app import build_parser

    for argv, workers in ((["--workers", "3"], 3), (["--jobs", "2"], 2), ([], 1)):
        assert build_parser().parse_args(["reproduce", *argv]).workers == workers
    with pytest.raises(SystemExit):
        main(["reproduce", "--help"])
    text = capsys.readouterr().out
    assert "--workers N" in text and "--jobs" not in text


# --- reproduce() -------------------------------------------------------------------


def test_parallel_equals_serial():
    runs = [dataclasses.replace(get_scenario(n), duration=3.0, dt=0.1)
            for n in ("printed-law", "constant-smc")]
    serial = _run_all(runs, workers=1)
    parallel = _run_all(runs, workers=2)  # two spawned processes
    assert list(parallel) == ["printed-law", "constant-smc"]
    for name, resp in serial.items():
        np.testing.assert_allclose(parallel[name].outputs, resp.outputs, err_msg=name)


def test_only_figures_of_selected_scenarios(tmp_path):
    result = reproduce(tmp_path, scenarios=["printed-law"])
    assert {p.name for p in result.files} == {"errata.png", "metrics.csv", "report.md"}


def test_result_table(tmp_path):
    result = reproduce(tmp_path, scenarios=["printed-law", "printed-law"])
    assert list(result.metrics) == ["printed-law"]  # duplicates run once
    lines = result.table().splitlines()
    assert lines[0].split()[:3] == ["scenario", "ctrl", "settle"]
    assert lines[1].split()[:2] == ["[s]", "[%]"]
    assert lines[2].split()[:3] == ["printed-law", "smc", "nan"]
    assert "settle = settling_time_s" in result.table()  # the column of metrics.csv


def test_table_fits_100_columns_even_with_the_widest_numbers():
    widest = {k: 1.2345678e-11 for k in SHORT_NAMES} | {"control_energy": 6.8521e05}
    metrics = {"combined-ismc": widest, "printed-law": dict(widest, overshoot=0.5)}  # [%]
    result = ReproduceResult(None, {}, None, None, metrics,
                             {"combined-ismc": "ismc", "printed-law": "smc"}, 1.0)
    lines = result.table().splitlines()
    assert max(map(len, lines)) <= TABLE_WIDTH
    assert lines[2].split()[2:5] == ["1.23e-11", "0", "1.23e-11"]  # overshoot noise: 0
    assert lines[3].split()[3] == "0.5"
    key = " ".join(lines[4:])
    for name, (short, _) in SHORT_NAMES.items():  # every column named as in metrics.csv
        assert f"{short} = {METRIC_COLUMNS[name]}" in key


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"fmt": "jpg"}, ValueError, r"fmt must be one of 'png', 'pdf', 'svg', got 'jpg'"),
        ({"scenarios": "nominal-smc"}, TypeError, r"scenarios must be None or a sequence"),
        ({"scenarios": []}, ValueError, r"scenarios must name at least one"),
        ({"scenarios": ["cosine"]}, ValueError, r"unknown scenario 'cosine'"),
        ({"force": "yes"}, TypeError, r"force must be True or False, got 'yes'"),
        ({"out": 3}, TypeError, r"out must be a folder path"),
        ({"workers": 1.5}, TypeError, r"workers must be an int, got 1.5"),
        ({"workers": "2"}, TypeError, r"workers must be an int, got '2'"),
        ({"workers": True}, TypeError, r"workers must be an int, got True"),
        ({"workers": 0}, ValueError, r"workers must be >= 1, got 0"),
    ],
)
def test_reproduce_rejections(tmp_path, kwargs, error, match):
    with pytest.raises(error, match=match):
        reproduce(**({"out": tmp_path} | kwargs))
    assert not any(tmp_path.iterdir())


# --- figures -------------------------------------------------------------------------


@pytest.fixture(scope="module")
def short_runs():
    names = ("constant-smc", "constant-ismc")
    return {n: run_scenario(dataclasses.replace(get_scenario(n), duration=12.0, dt=0.2))
            for n in names}


def test_paper_figure_draws_closed_form_offset(short_runs):
    fig = paper_figure("fig5", short_runs)
    heading, zoom = fig.axes
    assert heading.get_ylabel() == "heading ψ [deg]"
    assert zoom.get_xlabel() == "time t [s]"
    # One legend below the panels, each entry once.
    legend, = fig.legends
    texts = [t.get_text() for t in legend.get_texts()]
    assert texts == ["SMC, d₁ = 2 N·m", "ISMC, d₁ = 2 N·m", r"reference $\psi_d$",
                     "SMC, d₁ = 2 N·m: closed-form offset"]
    assert heading.get_legend() is None and zoom.get_legend() is None
    # The closed form's legend entry looks like its line: SMC's colour, dashed.
    entry = legend.legend_handles[3]
    line, = [x for x in zoom.get_lines() if x.get_label() == texts[3]]
    smc, = [x for x in heading.get_lines() if x.get_label() == "SMC, d₁ = 2 N·m"]
    assert entry.get_color() == line.get_color() == smc.get_color()
    assert entry.get_linestyle() == line.get_linestyle() == "--"
    offset_deg = np.degrees(predicted_error(get_scenario("constant-smc"))[0])
    levels = [line.get_ydata()[0] for line in zoom.get_lines()
              if len(set(np.ravel(line.get_ydata()))) == 1]
    np.testing.assert_allclose(min(levels, key=lambda y: abs(y - offset_deg)), offset_deg)
    low, high = zoom.get_ylim()
    assert low < 0 < offset_deg < high < 10 * offset_deg  # zoomed to the offset's scale


def test_errata_figure_symlog_moment_and_law_labels(short_runs):
    runs = {n: run_scenario(dataclasses.replace(get_scenario(n), duration=2.0, dt=0.1))
            for n in ("nominal-smc", "printed-law")}
    fig = paper_figure("errata", runs)
    assert fig.get_suptitle().startswith("Errata: ")
    heading, moment = fig.axes
    assert moment.get_yscale() == "symlog"
    assert moment.yaxis.get_transform().linthresh == 200.0
    texts = [t.get_text() for t in fig.legends[0].get_texts()]
    assert texts == ["corrected law", "law (14) as printed", r"reference $\psi_d$"]
    low, high = moment.get_ylim()
    peak = np.max(np.abs(runs["printed-law"].outputs["tau"]))
    assert low <= -peak and high >= peak > 3000  # the spike is drawn, not clipped


def test_coinciding_responses_are_named_on_the_panel(short_runs):
    smc = short_runs["constant-smc"]
    shifted = short_runs["constant-ismc"]
    # The same run twice coincides; the ISMC's heading differs from the SMC's by far more
    # than 1 % of the panel (its overshoot).
    fig = plot_responses({"a": smc, "b": smc, "c": shifted}, ("psi", "tau"))
    heading, moment = fig.axes
    assert heading.get_title() == "a and b coincide"
    assert moment.get_title() == "a and b coincide"
    fig = plot_responses({"a": smc, "c": shifted}, ("psi",))
    assert fig.axes[0].get_title() == ""
    # Four responses get four different line styles (the fourth a custom dash pattern,
    # which matplotlib reports as '--').
    assert len(set(LINESTYLES)) == 4
    fig = plot_responses({k: smc for k in "abcd"}, ("psi",))
    styles = [line.get_linestyle() for line in fig.axes[0].get_lines()[:4]]
    assert styles[:3] == ["-", "--", "-."]
    assert fig.axes[0].get_title() == "a, b, c and d coincide"


def test_inset_magnifies_the_window_and_log_panel_draws_the_band(short_runs):
    fig = plot_responses(short_runs, ("e1-log", "s"), insets={"s": (0.0, 0.5)}, band=0.02)
    log_panel, s_panel = fig.axes
    assert log_panel.get_yscale() == "log"
    first = short_runs["constant-smc"]
    band = [line.get_ydata()[0] for line in log_panel.get_lines()
            if line.get_label().startswith("settling band")]
    np.testing.assert_allclose(band, [0.02 * np.degrees(abs(first.outputs["e1"][0]))])
    inset, = s_panel.child_axes
    assert inset.get_xlim() == (0.0, 0.5)
    drawn = [np.asarray(line.get_xdata()) for line in inset.get_lines()]
    assert max(x.max() for x in drawn if x.size > 2) <= 0.5  # the responses, cut to the window
    with pytest.raises(ValueError, match=r"insets has panel 'tau' .* not drawn"):
        plot_responses(short_runs, ("psi",), insets={"tau": (0.0, 1.0)})
    with pytest.raises(ValueError, match=r"insets\['psi'\] must have 0 <= t0 < t1"):
        plot_responses(short_runs, ("psi",), insets={"psi": (1.0, 1.0)})
    with pytest.raises(ValueError, match=r"band must be < 1"):
        plot_responses(short_runs, ("e1-log",), band=2.0)


def test_paper_figures_3_and_4_magnify_what_is_too_fast_or_too_close(short_runs):
    specs = figure_specs()
    assert dict(specs["fig3"].insets) == {"s": (0.0, 0.15)}  # reaching in 0.025 s
    assert "e1-log" in specs["fig4"].panels
    low, high = dict(specs["fig4"].insets)["e1-log"]
    assert low < 3.75 and 4.374 < high  # the perturbed runs' settling times


def test_plot_responses_symlog_rejections(short_runs):
    with pytest.raises(ValueError, match=r"symlog has panel 'tua' \(did you mean 'tau'\?\)"):
        plot_responses(short_runs, ("psi", "tau"), symlog={"tua": 200.0})
    with pytest.raises(ValueError, match=r"symlog\['tau'\] must be > 0"):
        plot_responses(short_runs, ("psi", "tau"), symlog={"tau": 0.0})
    with pytest.raises(TypeError, match=r"symlog must be a mapping"):
        plot_responses(short_runs, ("psi", "tau"), symlog=200.0)


def test_plot_responses_panels(short_runs):
    fig = plot_responses(short_runs, ("e1", "r", "tau", "s"), title="t")
    assert [ax.get_ylabel() for ax in fig.axes] == [
        "heading error e₁ [deg]", "yaw-rate error ė₁ = r [deg/s]", "yaw moment τ [N·m]",
        "sliding variable S [rad/s]"]
    assert fig.get_suptitle() == "t"


@pytest.mark.parametrize(
    ("args", "kwargs", "error", "match"),
    [
        (({},), {}, TypeError, r"responses must be a non-empty mapping"),
        (({"a": 1},), {}, TypeError, r"responses\['a'\] must be a control.TimeResponseData"),
        (("runs", "psi"), {}, TypeError, r"panels must be a non-empty sequence"),
        (("runs", ("psy",)), {}, ValueError, r"panel must be one of .* got 'psy' "
         r"\(did you mean 'psi'\?\)"),
        (("runs",), {"bounds": {"SMC": (0.0, 0.0)}}, ValueError, r"bounds has label 'SMC'"),
        (("runs",), {"zoom_from": -1.0}, ValueError, r"zoom_from must be >= 0"),
    ],
)
def test_plot_responses_rejections(short_runs, args, kwargs, error, match):
    args = tuple(short_runs if a == "runs" else a for a in args)
    with pytest.raises(error, match=match):
        plot_responses(*args, **kwargs)


def test_plot_responses_missing_signal():
    from auv_control import simulate, steering_plant

    plant_only = simulate(steering_plant(), np.linspace(0, 1, 11), x0=[0, 0, 1.0])
    with pytest.raises(ValueError, match=r"responses\['plant'\] has no output 'tau'"):
        plot_responses({"plant": plant_only}, ("tau",))


def test_paper_figure_rejections(short_runs):
    with pytest.raises(ValueError, match=r"figure must be one of .* got 'fig8' "
                       r"\(did you mean 'fig7'\?\)"):
        paper_figure("fig8")
    with pytest.raises(ValueError, match=r"responses holds none of the scenarios of 'fig2'"):
        paper_figure("fig2", short_runs, run_missing=False)
    with pytest.raises(TypeError, match=r"run_missing must be True or False"):
        paper_figure("fig5", short_runs, run_missing=1)
    with pytest.raises(TypeError, match=r"responses must be a mapping, got list"):
        paper_figure("fig5", [1])
