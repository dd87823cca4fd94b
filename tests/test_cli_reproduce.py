"""`auv-control reproduce` end to end, reproduce() and the figures behind it."""

import csv
import dataclasses
import json

import numpy as np
import pytest

from auv_control import (
    get_scenario,
    paper_figure,
    plot_responses,
    predicted_error,
    reproduce,
    run_scenario,
    scenarios,
)
from auv_control._cli import main
from auv_control._metrics import METRIC_KEYS
from auv_control._reproduce import _run_all

# A subset that still draws six of the seven figures, in a few seconds.
SUBSET = ["nominal-smc", "constant-smc", "constant-ismc", "printed-law"]
OFFSET = 0.5 * 2.0 / (1.0 * 20.0 * (3.45 + 4.9))  # eps d / (a1 beta (I_z - N_rdot))


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("results")
    status = main(["reproduce", "--out", str(out), "--jobs", "1", "--scenario", *SUBSET])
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
    assert list(rows[0]) == ["scenario", "controller", *METRIC_KEYS]
    by_name = {row["scenario"]: row for row in rows}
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


def test_stdout_has_table_and_destination(written, capsys):
    _, out = written
    status = main(["reproduce", "--out", str(out), "--jobs", "1", "--scenario", "printed-law"])
    assert status == 0  # rewriting our own files needs no --force
    text = capsys.readouterr().out
    assert "settling_time [s]" in text and "printed-law" in text
    assert f"to {out}" in text


def test_svg_format(tmp_path):
    status = main(["reproduce", "--out", str(tmp_path), "--format", "svg", "--jobs", "1",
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
    args = ["reproduce", "--out", str(tmp_path), "--jobs", "1", "--scenario", "printed-law"]
    assert main(args) == 2
    err = one_line_error(capsys)
    assert "errata.png" in err and "use --force" in err
    assert foreign.read_bytes() == b"someone else's picture"
    assert not (tmp_path / "metrics.csv").exists()  # refused before any work
    assert main([*args, "--force"]) == 0
    assert foreign.read_bytes()[:4] == b"\x89PNG"


def test_bad_jobs(tmp_path, capsys):
    assert main(["reproduce", "--out", str(tmp_path), "--jobs", "0"]) == 2
    assert "jobs must be a positive int" in one_line_error(capsys)


# --- reproduce() -------------------------------------------------------------------


def test_parallel_equals_serial():
    runs = [dataclasses.replace(get_scenario(n), duration=3.0, dt=0.1)
            for n in ("printed-law", "constant-smc")]
    serial = _run_all(runs, jobs=1)
    parallel = _run_all(runs, jobs=2)  # two spawned processes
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
    assert lines[0].split()[:3] == ["scenario", "controller", "settling_time"]
    assert lines[1].split()[:3] == ["printed-law", "smc", "nan"]


@pytest.mark.parametrize(
    ("kwargs", "error", "match"),
    [
        ({"fmt": "jpg"}, ValueError, r"fmt must be one of 'png', 'pdf', 'svg', got 'jpg'"),
        ({"scenarios": "nominal-smc"}, TypeError, r"scenarios must be None or a sequence"),
        ({"scenarios": []}, ValueError, r"scenarios must name at least one"),
        ({"scenarios": ["cosine"]}, ValueError, r"unknown scenario 'cosine'"),
        ({"force": "yes"}, TypeError, r"force must be True or False, got 'yes'"),
        ({"out": 3}, TypeError, r"out must be a folder path"),
        ({"jobs": 1.5}, ValueError, r"jobs must be a positive int"),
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
    assert "reference ψd" in [t.get_text() for t in heading.get_legend().get_texts()]
    offset_deg = np.degrees(predicted_error(get_scenario("constant-smc"))[0])
    levels = [line.get_ydata()[0] for line in zoom.get_lines()
              if len(set(np.ravel(line.get_ydata()))) == 1]
    np.testing.assert_allclose(min(levels, key=lambda y: abs(y - offset_deg)), offset_deg)
    low, high = zoom.get_ylim()
    assert low < 0 < offset_deg < high < 10 * offset_deg  # zoomed to the offset's scale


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
