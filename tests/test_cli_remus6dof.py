"""`auv-control remus6dof` end to end, the heading-step figure and the step's metrics."""

import csv

import numpy as np
import pytest

from auv_control import (
    Remus6DOFParameters,
    heading_step_metrics,
    plot_heading_step,
    remus6dof_heading_step,
    remus6dof_loop,
    remus6dof_plant,
    remus6dof_steering_matrices,
    remus6dof_trim,
)
from auv_control.cli import main
from auv_control.studies.remus6dof import BOX_GROUPS
from auv_control.vehicles.remus6dof import STATES

P = Remus6DOFParameters.prestero()
# Short and coarse: the command and the study must agree number for number, not settle.
SHORT = {"T": 3.0, "dt": 0.5, "box": 0.2}
ARGS = ["--horizon", "3", "--dt", "0.5", "--box", "0.2"]


@pytest.fixture(scope="module")
def study():
    return remus6dof_heading_step(np.radians(30.0), **SHORT)


@pytest.fixture(scope="module")
def written(tmp_path_factory):
    out = tmp_path_factory.mktemp("remus6dof")
    status = main(["remus6dof", "--step", "30", "-45", "--out", str(out), *ARGS])
    return status, out


def one_line_error(capsys):
    err = capsys.readouterr().err
    assert "Traceback" not in err
    assert err.count("\n") == 1 and err.startswith("auv-control")
    return err


# --- the command ----------------------------------------------------------------


def test_command_writes_a_figure_per_step_the_csv_and_the_report(written):
    status, out = written
    assert status == 0
    names = {p.name for p in out.iterdir()}
    assert {"heading_step_30deg.png", "heading_step_-45deg.png", "metrics.csv",
            "report.md"} <= names


def test_command_prints_one_line_per_file_written(tmp_path, capsys):
    assert main(["remus6dof", "--step", "10", "--out", str(tmp_path), "--format", "svg",
                 "--horizon", "2", "--dt", "0.5", "--box", "0"]) == 0
    lines = capsys.readouterr().out.splitlines()
    expected = ["heading_step_10deg.svg", "metrics.csv", "report.md"]
    assert lines == [f"wrote {tmp_path / name}" for name in expected]
    assert all((tmp_path / name).exists() for name in expected)


def _rows(out):
    with open(out / "metrics.csv", newline="") as stream:
        return list(csv.DictReader(stream))


def test_csv_header_gives_every_number_its_unit(written):
    _, out = written
    header = (out / "metrics.csv").read_text().splitlines()[0].split(",")
    assert header == [
        "step_deg", "run", "factor_lift", "factor_damping", "factor_rudder",
        "factor_cross-flow", "final_heading_deg", "plane_final_heading_deg",
        "heading_offset_deg", "heading_offset_closed_form_deg", "roll_min_deg",
        "roll_max_deg", "pitch_min_deg", "pitch_max_deg", "depth_excursion_m",
        "speed_min_m_per_s", "speed_max_m_per_s", "max_abs_rudder_deg",
    ]
    rows = _rows(out)
    # Per step the nominal run and the 2^4 corners of the four groups.
    assert [r["step_deg"] for r in rows] == ["30"] * 17 + ["-45"] * 17
    assert [r["run"] for r in rows[:3]] == ["nominal", "corner 0", "corner 1"]


def test_csv_numbers_are_the_studys(written, study):
    _, out = written
    rows = [r for r in _rows(out) if r["step_deg"] == "30"]
    nominal, corners = rows[0], rows[1:]
    six = study.six_dof
    assert float(nominal["final_heading_deg"]) == pytest.approx(
        np.degrees(six["psi"][-1]), rel=1e-5)
    assert float(nominal["max_abs_rudder_deg"]) == pytest.approx(
        np.degrees(np.max(np.abs(six["delta_r"]))), rel=1e-5)
    assert float(nominal["depth_excursion_m"]) == pytest.approx(
        np.max(np.abs(six["z"] - study.trim["z"])), rel=1e-5)
    k = 9
    assert [float(corners[k][f"factor_{g}"]) for g in study.groups] == pytest.approx(
        study.corners["factors"][k])
    assert float(corners[k]["roll_min_deg"]) == pytest.approx(
        np.degrees(study.corners["phi"][k].min()), rel=1e-5)
    assert corners[k]["max_abs_rudder_deg"] == "nan"  # the study keeps no corner fins


def test_report_numbers_come_from_the_run(written):
    _, out = written
    report = (out / "report.md").read_text()
    nominal = _rows(out)[0]
    assert "![30° step](heading_step_30deg.png)" in report
    assert f"| final heading | deg | {float(nominal['final_heading_deg']):.2f} |" in report
    assert "±20 % on 4 groups" in report and "16 corners" in report


@pytest.mark.parametrize(
    ("argv", "text"),
    [
        (["--box", "0.5"], "argument --box: must be a number with 0 <= value < 0.5, got 0.5"),
        (["--horizon", "0"], "argument --horizon: must be a number > 0, got 0"),
        (["--step", "200"], "argument --step: must be a number of degrees in [-180, 180]"),
    ],
)
def test_bad_values_exit_2_with_one_line(tmp_path, capsys, argv, text):
    with pytest.raises(SystemExit) as info:
        main(["remus6dof", "--out", str(tmp_path), *argv])
    assert info.value.code == 2
    assert text in one_line_error(capsys)
    assert not (tmp_path / "metrics.csv").exists()


@pytest.mark.parametrize(
    ("argv", "text"),
    [
        # 30 and 30.0 would write the same figure.
        (["--step", "30", "30.0"], "argument --step: 30 given more than once"),
        (["--horizon", "1", "--dt", "5"], "argument --dt: must be at most --horizon (1 s), got 5"),
    ],
)
def test_inconsistent_options_exit_2_with_one_line(tmp_path, capsys, argv, text):
    assert main(["remus6dof", "--out", str(tmp_path), *argv]) == 2
    assert text in one_line_error(capsys)
    assert not (tmp_path / "metrics.csv").exists()


def test_a_foreign_file_is_refused_before_any_work(tmp_path, capsys):
    (tmp_path / "metrics.csv").write_text("mine\n")
    assert main(["remus6dof", "--out", str(tmp_path), "--box", "0"]) == 2
    assert "use --force" in one_line_error(capsys)
    assert (tmp_path / "metrics.csv").read_text() == "mine\n"


# --- the metrics ------------------------------------------------------------------


def test_closed_form_offset_is_the_loops_equilibrium_at_every_kind_of_corner(study):
    # The closed form says the loop comes to rest at the run's own straight trim with
    # the heading off by e_ss: there the law's rdot_d = -(beta/eps) a1 e_ss equals
    # B_r delta_r* + A_rv v* of the controller's nominal linear model, so the rudder it
    # commands is the trim's. Check that every derivative but x', y' vanishes there.
    m = heading_step_metrics(study)
    offsets = m["heading_offset_closed_form"]
    trim_u = study.trim["u"]
    loop = remus6dof_loop(P, u0=trim_u)
    g = loop.params
    plant = remus6dof_plant(P)
    A, B = remus6dof_steering_matrices(P, trim_u)
    # The nominal run, and the corners of the largest positive and negative offsets.
    for k in (0, int(np.argmax(offsets)), int(np.argmin(offsets))):
        row = study.corners["factors"][k - 1] if k else np.ones(len(study.groups))
        scaled = {name: getattr(P, name) * f
                  for f, group in zip(row, study.groups, strict=True)
                  for name in BOX_GROUPS[group]}
        op = remus6dof_trim(plant, params=scaled)
        delta_r, delta_s = op.inputs[:2]
        e_ss = -g["eps"] / (g["beta"] * g["a1"]) * (
            B[1, 0] * delta_r + A[1, 0] * op.states[STATES.index("v")])
        assert np.degrees(e_ss) == pytest.approx(offsets[k])
        x = np.array(op.states, dtype=float)
        x[STATES.index("psi")] = study.step + e_ss
        z_int = (g["k_theta"] * x[STATES.index("theta")] - delta_s) / g["ki_z"]
        given = {"psi_d": study.step, "z_d": 0.0, "thrust": P.X_prop, "d": 0.0}
        dx = loop.dynamics(0.0, np.append(x, z_int), [given[u] for u in loop.input_labels],
                           params=scaled)
        assert np.max(np.abs(np.delete(dx, [STATES.index("x"), STATES.index("y")]))) < 1e-9
    assert offsets.max() > 1.0 and offsets.min() < -1.0  # the box moves it both ways


def test_metrics_refuse_what_is_not_a_step():
    with pytest.raises(TypeError, match="result must be a HeadingStepResult"):
        heading_step_metrics({"psi": [0.0]})
    with pytest.raises(TypeError, match="heading must be a dict of gains"):
        heading_step_metrics(remus6dof_heading_step(0.1, T=0.5, dt=0.5, box=0.0), heading=1)


# --- the figure -------------------------------------------------------------------


def test_figure_has_a_column_per_step_and_units_on_every_axis(study):
    fig = plot_heading_step([study, study])
    axes = np.array(fig.axes).reshape(6, 2)
    assert [ax.get_ylabel() for ax in axes[:, 0]] == [
        "heading ψ [deg]", "roll φ [deg]", "pitch θ [deg]", "depth z [cm] (down +)",
        "speed u [m/s]", "rudder δr [deg]",
    ]
    assert all(ax.get_xlabel() == "time [s]" for ax in axes[-1])
    assert axes[0, 0].get_title() == "30° heading step"
    labels = [t.get_text() for t in axes[0, 0].get_legend().get_texts()]
    assert labels == ["6-DOF, box corners (16)", "6-DOF, nominal",
                      "steering plane (prediction)", "commanded ψ_d"]
    # The nominal heading line is the study's, in degrees.
    line = axes[0, 0].get_lines()[0]
    np.testing.assert_allclose(line.get_ydata(), np.degrees(study.six_dof["psi"]))


def test_figure_refuses_what_is_not_a_step():
    with pytest.raises(TypeError, match="results must be a HeadingStepResult"):
        plot_heading_step([])
    with pytest.raises(TypeError, match="got int"):
        plot_heading_step(3)
