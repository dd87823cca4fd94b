"""``auv-control remus6dof``: heading steps on the 6-DOF REMUS against the steering plane."""

import argparse
import io
import math

import numpy as np

from .common import Progress, UsageError, _number, add_output_arguments, box_below, positive

__all__: list[str] = []

DEFAULT_OUT = "auv_control_remus6dof"
DEFAULT_STEPS = (30.0, 90.0)

#: The keys of ``studies.remus6dof.BOX_GROUPS``, as the parser counts them (see ``common``).
BOX_GROUP_NAMES = ("lift", "damping", "rudder", "cross-flow")


def _degrees(text):
    """argparse type: a finite heading step in degrees, at most 180 in size."""
    value = _number(float, text)
    if not (math.isfinite(value) and abs(value) <= 180):
        raise argparse.ArgumentTypeError(f"must be a number of degrees in [-180, 180], got {text}")
    return value


def register(subparsers):
    """Add the ``remus6dof`` command to the ``auv-control`` parser."""
    parser = subparsers.add_parser(
        "remus6dof",
        help="heading steps on the 6-DOF REMUS 100 against the steering plane's prediction",
        description="Fly the interim sliding-mode rudder autopilot and the depth PID on "
        "Prestero's 6-DOF REMUS 100 from its straight, level trim, for each heading step, "
        "beside the same autopilot on the steering plane (the prediction) and the "
        f"{2 ** len(BOX_GROUP_NAMES)} corners of a box over {len(BOX_GROUP_NAMES)} groups of "
        "steering coefficients (the controller keeps the nominal model). Writes one figure "
        "per step, metrics.csv (one row per run: the nominal vehicle, then the corners) "
        "and report.md; prints one line per file.",
    )
    parser.add_argument(
        "--step", metavar="DEG", type=_degrees, nargs="+", dest="steps",
        default=list(DEFAULT_STEPS),
        help="heading steps [deg] from the trim heading 0 (default: 30 90)",
    )
    parser.add_argument("--horizon", metavar="SECONDS", type=positive, default=60.0,
                        help="simulated time of each step [s] (default 60)")
    parser.add_argument("--dt", metavar="SECONDS", type=positive, default=0.1,
                        help="spacing of the output times [s], at most the horizon (default 0.1)")
    parser.add_argument("--box", type=box_below(0.5), default=0.2,
                        help="relative half-width of the box, 0 <= box < 0.5; 0 runs no "
                        "corners (default 0.2)")
    add_output_arguments(parser, DEFAULT_OUT)
    parser.set_defaults(func=run)
    return parser


def _label(step):
    """``'30'``, ``'-22.5'``: a step in degrees as it goes into a file name."""
    return f"{step:g}"


def _column(key, unit):
    return f"{key}_{unit.replace('/', '_per_')}"


def _csv(metrics):
    """metrics.csv: one row per (step, run), every number's unit in its header."""
    from ..studies.remus6dof_metrics import HEADING_STEP_UNITS

    buffer = io.StringIO()
    factor_keys = [key for key in next(iter(metrics.values())) if key.startswith("factor_")]
    header = ["step_deg", "run", *factor_keys,
              *(_column(key, unit) for key, unit in HEADING_STEP_UNITS.items())]
    buffer.write(",".join(header) + "\n")
    for step, table in metrics.items():
        for i in range(len(table["final_heading"])):
            run = "nominal" if i == 0 else f"corner {i - 1}"
            cells = [_label(step), run]
            cells += [f"{table[key][i]:g}" for key in factor_keys]
            cells += [f"{table[key][i]:.6g}" for key in HEADING_STEP_UNITS]
            buffer.write(",".join(cells) + "\n")
    return buffer.getvalue()


def _range(values, digits):
    finite = values[np.isfinite(values)]
    return f"{finite.min():.{digits}f} to {finite.max():.{digits}f}"


def _markdown(args, metrics, figures, gains):
    from ..studies.remus6dof import BOX_GROUPS

    corners = args.box > 0
    lines = [
        "# Heading steps on the 6-DOF REMUS 100",
        "",
        "Prestero's 6-DOF REMUS 100 from its straight, level trim under the interim "
        "sliding-mode rudder autopilot "
        f"(a1 = {gains['a1']:g} 1/s, beta = {gains['beta']:g} rad/s², "
        f"eps = {gains['eps']:g} rad/s) and the constant-depth stern-plane PID, against the "
        "same autopilot on the steering plane at the trim's speed (the prediction).",
        "",
        f"- steps: {', '.join(_label(s) + '°' for s in args.steps)}; horizon {args.horizon:g} s, "
        f"output every {args.dt:g} s",
    ]
    if corners:
        groups = "; ".join(f"{g} ({', '.join(names)})" for g, names in BOX_GROUPS.items())
        lines.append(f"- box: ±{100 * args.box:g} % on {len(BOX_GROUPS)} groups scaled "
                     f"together: {groups}; {2 ** len(BOX_GROUPS)} corners, started from the "
                     "nominal trim; the controller keeps the "
                     "nominal model")
    else:
        lines.append("- box: none (--box 0)")
    lines += [
        "- closed form of the heading offset: e_ss = -(eps / (beta a1)) (B_r delta_r* + "
        "A_rv v*), with the steering plane's linear model (A_rv, B_r) at the nominal trim "
        "and the sway v* and rudder delta_r* of the run's own straight, level trim",
        "- numbers per run: metrics.csv",
        "",
    ]
    rows = [
        ("final heading", "final_heading", "deg", 2),
        ("steering plane's final heading", "plane_final_heading", "deg", 2),
        ("heading offset, 6-DOF - plane", "heading_offset", "deg", 3),
        ("heading offset, closed form", "heading_offset_closed_form", "deg", 3),
        ("roll min", "roll_min", "deg", 2),
        ("roll max", "roll_max", "deg", 2),
        ("pitch min", "pitch_min", "deg", 2),
        ("pitch max", "pitch_max", "deg", 2),
        ("depth excursion max abs(z - z_trim)", "depth_excursion", "cm", 2),
        ("speed min", "speed_min", "m/s", 4),
        ("speed max", "speed_max", "m/s", 4),
        ("largest abs(rudder)", "max_abs_rudder", "deg", 2),
    ]
    for step, table in metrics.items():
        scale = {"depth_excursion": 100.0}
        lines += [f"## {_label(step)}° step", "", f"![{_label(step)}° step]({figures[step]})", ""]
        lines += ["| quantity | unit | nominal |" + (" box corners |" if corners else ""),
                  "|---|---|---|" + ("---|" if corners else "")]
        for title, key, unit, digits in rows:
            values = table[key] * scale.get(key, 1.0)
            cells = [title, unit, f"{values[0]:.{digits}f}"]
            if corners:
                cells.append(_range(values[1:], digits) if np.isfinite(values[1:]).any()
                             else "not kept")
            lines.append("| " + " | ".join(cells) + " |")
        worst = np.max(np.abs(table["heading_offset"] - table["heading_offset_closed_form"]))
        lines += ["", f"The 6-DOF heading ends {table['heading_offset'][0]:.3f}° off the "
                  f"plane's; the closed form gives {table['heading_offset_closed_form'][0]:.3f}°. "
                  f"Over {'the nominal run and the corners' if corners else 'the run'} the "
                  f"closed form is within {worst:.3f}° of the measured offset.", ""]
    return "\n".join(lines)


def run(args):
    """Run ``remus6dof`` with parsed arguments; return the exit status."""
    import matplotlib.pyplot as plt

    from ..controllers.remus6dof_autopilot import remus6dof_heading_controller
    from ..plotting.remus6dof import plot_heading_step
    from ..studies.output import OutputDir
    from ..studies.remus6dof import remus6dof_heading_step
    from ..studies.remus6dof_metrics import heading_step_metrics

    steps = list(args.steps)
    labels = [_label(s) for s in steps]
    repeated = sorted({label for label in labels if labels.count(label) > 1}, key=labels.index)
    if repeated:
        raise UsageError(f"argument --step: {', '.join(repeated)} given more than once")
    if args.dt > args.horizon:
        raise UsageError(f"argument --dt: must be at most --horizon ({args.horizon:g} s), "
                         f"got {args.dt:g}")
    out = OutputDir(args.out, force=args.force, command="remus6dof")
    figures = {step: f"heading_step_{_label(step)}deg.{args.format}" for step in steps}
    names = [*figures.values(), "metrics.csv", "report.md"]
    out.check(names)  # refuse foreign files before any work

    progress = Progress("remus6dof", "steps") if len(steps) > 1 else None
    metrics, written = {}, []
    for done, step in enumerate(steps, start=1):
        result = remus6dof_heading_step(np.radians(step), T=args.horizon, dt=args.dt,
                                        box=args.box)
        metrics[step] = heading_step_metrics(result)
        fig = plot_heading_step(result)
        try:
            written.append(out.save_figure(figures[step], fig, dpi=120))
        finally:
            plt.close(fig)
        if progress is not None:
            progress(done, len(steps))
    gains = remus6dof_heading_controller().params
    written.append(out.write_text("metrics.csv", _csv(metrics)))
    written.append(out.write_text("report.md", _markdown(args, metrics, figures, gains)))
    out.prune()  # the files of an earlier run that this one did not write again
    for path in written:
        print(f"wrote {path}")
    return 0
