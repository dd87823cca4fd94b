"""The REMUS 100 study: the shaped reference, the step runs, the files and the command."""

import numpy as np
import pytest
from scipy.integrate import cumulative_trapezoid

from auv_control import heading_reference, remus_step, remus_study
from auv_control.cli.app import main
from auv_control.studies import remus as study


def test_heading_reference_is_a_trapezoid_in_rate():
    rate, accel = np.radians(5), np.radians(2)
    ref = heading_reference(np.radians(90), rate, accel)
    t = np.linspace(0, 40, 40001)
    psi, r, rdot = ref(t)
    # Ramp 2.5 s to 5°/s, cruise (90° - 2·6.25°·...)/5°/s, ramp down: arrives at
    # t = 90/5 + 5/2 = 20.5 s, then holds.
    assert np.max(r) == pytest.approx(rate) and np.max(np.abs(rdot)) == pytest.approx(accel)
    np.testing.assert_allclose(psi[t >= 20.5], np.radians(90), atol=1e-12)
    # psi is the integral of r (r is piecewise linear, its corners on the grid:
    # the trapezoidal rule is exact).
    np.testing.assert_allclose(psi, cumulative_trapezoid(r, t, initial=0.0), atol=1e-12)
    # A short step never reaches the rate: triangular, peak sqrt(step accel).
    psi, r, _ = heading_reference(-np.radians(2), rate, accel)(t)
    assert np.min(r) == pytest.approx(-np.sqrt(np.radians(2) * accel), rel=1e-3)
    assert psi[-1] == pytest.approx(-np.radians(2))
    with pytest.raises(ValueError, match="rate must be > 0"):
        heading_reference(1.0, rate=0.0)


def test_remus_step_metrics_and_limits():
    run = remus_step("ismc", np.radians(30), 2.5, duration=20.0, dt=0.1)
    assert run.labels == ("nominal", *study.CORNERS) and run.delta.shape == (5, 201)
    assert np.max(np.abs(run.delta)) <= run.max_angle
    m = run.metrics()["nominal"]
    assert m["final_error_deg"] < 0.1 and m["fraction_at_limit"] == 0.0
    # The fin rate is the actuator's lag toward the saturated command, 0.1 s.
    lag = (np.clip(run.delta_c, -run.max_angle, run.max_angle) - run.delta) / 0.1
    np.testing.assert_allclose(run.delta_rate, lag, atol=1e-12)
    assert m["peak_fin_rate_deg_s"] == pytest.approx(np.degrees(np.max(np.abs(lag[0]))))
    with pytest.raises(ValueError, match="controller must be one of"):
        remus_step("pid", 0.5, 1.5)


def test_remus_study_and_command_write_figures_metrics_report(tmp_path, monkeypatch, capsys):
    monkeypatch.setattr(study, "STEPS_DEG", (30.0,))
    monkeypatch.setattr(study, "SPEEDS", (2.5,))
    monkeypatch.setattr(study, "DURATION", 4.0)
    monkeypatch.setattr(study, "CORNERS", {})
    monkeypatch.setattr(study, "DPI", 40)
    result = remus_study(tmp_path / "a")
    names = sorted(p.name for p in result["files"])
    assert names == ["metrics.csv", "remus_shaped_2.5.png", "remus_step_2.5.png", "report.md"]
    assert len(result["metrics"]) == 4  # smc, ismc x shaped, step
    header = (tmp_path / "a" / "metrics.csv").read_text().splitlines()[0]
    assert header.endswith("peak_fin_deg,peak_fin_rate_deg_s,fraction_at_limit")
    # The command runs the same study (replaced here by a stub: one run is enough).
    calls = []
    monkeypatch.setattr("auv_control.studies.remus.remus_study",
                        lambda out, fmt, force: calls.append((out, fmt, force)) or result)
    assert main(["remus", "--out", str(tmp_path / "b"), "--format", "svg"]) == 0
    assert calls == [(str(tmp_path / "b"), "svg", False)]
    assert "report.md" in capsys.readouterr().out
