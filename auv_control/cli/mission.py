"""``auv-control mission``: waypoints flown by the 6-DOF REMUS 100 under its autopilots."""

import argparse
import io
import math

from .common import (
    Progress,
    UsageError,
    _number,
    add_output_arguments,
    box_below,
    count,
    positive,
    seed,
)

__all__: list[str] = []

DEFAULT_OUT = "auv_control_mission"

#: The choices of the mission study (``studies.mission.GUIDANCE``, ``HEADING``, ``DEPTH``).
GUIDANCE = ("los", "ilos", "alos")
HEADING = ("smc", "ismc", "pid")
DEPTH = ("smc", "pid")

FIGURES = ("mission_plan", "mission_signals")

#: The box the heading gains are designed for (``mission_parts``' default ``design_box``).
DESIGN_BOX = 0.08


def _current(values):
    """``--current SPEED DIRECTION [VERTICAL]``: m/s, degrees (toward, from north), m/s."""
    try:
        numbers = [_number(float, v) for v in values]
    except argparse.ArgumentTypeError as err:
        raise UsageError(f"argument --current: {err}") from None
    if len(numbers) not in (2, 3) or not all(math.isfinite(v) for v in numbers):
        raise UsageError(f"argument --current: give SPEED DIRECTION [VERTICAL] (finite "
                         f"numbers), got {' '.join(values)}")
    if numbers[0] < 0:
        raise UsageError(f"argument --current: SPEED must be >= 0 m/s, got {values[0]}")
    return numbers


def register(subparsers):
    """Add the ``mission`` command to the ``auv-control`` parser."""
    parser = subparsers.add_parser(
        "mission",
        help="fly waypoints on the 6-DOF REMUS 100: guidance, heading, depth and speed "
        "autopilots, an ocean current",
        description="Fly Prestero's 6-DOF REMUS 100 along waypoints (a CSV file of north, "
        "east, depth [m], or the built-in survey: four 200 m legs 50 m apart at 15 m) with "
        "line-of-sight guidance in front of the finned sliding-mode heading autopilot, a "
        "depth autopilot and the speed PI, the autopilot sampled as a vehicle computer runs "
        "it. Writes the plan view, the signals, metrics.csv and report.md.",
    )
    parser.add_argument("--waypoints", metavar="FILE",
                        help="CSV of waypoints: north, east, depth [m] per line (a header "
                        "line is allowed); default the built-in survey")
    parser.add_argument("--current", metavar="X", nargs="+", default=None,
                        help="ocean current: SPEED [m/s] DIRECTION [deg, toward, clockwise "
                        "from north] and optionally VERTICAL [m/s, down +] (default none)")
    parser.add_argument("--guidance", choices=GUIDANCE, default="ilos",
                        help="line of sight, integral LOS or 3-D adaptive LOS (default ilos)")
    parser.add_argument("--heading", choices=HEADING, default="ismc",
                        help="finned heading autopilot: sliding mode, integral sliding mode "
                        "or PID (default ismc)")
    parser.add_argument("--depth", choices=DEPTH, default="smc",
                        help="depth autopilot: sliding mode or successive-loop PID "
                        "(default smc)")
    parser.add_argument("--rate", metavar="HZ", type=positive, default=20.0,
                        help="the autopilot's sampling rate [Hz] (default 20)")
    parser.add_argument("--horizon", metavar="SECONDS", type=positive, default=None,
                        help="simulated time [s] (default: the path at the trim speed, "
                        "plus 60 s)")
    parser.add_argument("--runs", metavar="N", type=count, default=1,
                        help="1 (default) flies the nominal vehicle; N > 1 adds a Monte Carlo "
                        "of N runs over the --box and currents of up to the --current's "
                        "speed in any direction")
    parser.add_argument("--box", type=box_below(1), default=0.2,
                        help="relative half-width of the coefficients' box of the Monte "
                        "Carlo, 0 <= box < 1 (default 0.2)")
    parser.add_argument("--seed", type=seed, default=0, help="Monte Carlo seed (default 0)")
    add_output_arguments(parser, DEFAULT_OUT)
    parser.set_defaults(func=run)
    return parser


def _csv(rows, units):
    buffer = io.StringIO()
    keys = list(units)
    buffer.write(",".join(["run", *(f"{k}_{units[k]}" for k in keys)]) + "\n")
    for name, metrics in rows:
        buffer.write(",".join([name, *(f"{metrics[k]:.6g}" for k in keys)]) + "\n")
    return buffer.getvalue()


def _report(args, result, metrics, units, figures, batch):
    parts = result.parts
    current = parts.current
    lines = [
        "# Mission on the 6-DOF REMUS 100",
        "",
        f"- waypoints: {args.waypoints or 'the built-in survey'} ({len(parts.waypoints)} "
        "points, north, east, depth [m])",
        f"- guidance {args.guidance.upper()} (look-ahead {parts.lookahead:g} m, switching "
        f"radius {parts.switch_radius:g} m); heading {args.heading.upper()} "
        + ", ".join(f"{k} = {v:.4g}" for k, v in parts.gains.items())
        + f"; depth {args.depth.upper()}; speed PI at u_d = {parts.u_trim:.3f} m/s",
        f"- autopilot sampled at {args.rate:g} Hz; the vehicle starts at the first waypoint "
        "at the loop's trim",
        "- current: " + ("none" if current is None else
                         f"{current.speed:g} m/s toward {math.degrees(current.direction):g}° "
                         f"(vertical {current.vertical:g} m/s)"),
        "",
        f"![plan view]({figures[0]})",
        "",
        f"![signals]({figures[1]})",
        "",
        "| quantity | unit | nominal |" + (" Monte Carlo min | median | max |" if batch else ""),
        "|---|---|---|" + ("---|---|---|" if batch else ""),
    ]
    import numpy as np

    for key, unit in units.items():
        cells = [key.replace("_", " "), unit, f"{metrics[key]:.4g}"]
        if batch:
            values = np.array([m[key] for m in batch])
            finite = values[np.isfinite(values)]  # a run that did not complete has NaN
            cells += ([f"{f(finite):.4g}" for f in (np.min, np.median, np.max)] if finite.size
                      else ["n/a"] * 3)
        lines.append("| " + " | ".join(cells) + " |")
    if batch:
        done = sum(np.isfinite(m["time_to_complete"]) for m in batch)
        short = sum(m["legs_acquired"] < m["legs_total"] for m in batch)
        lines += ["", f"Monte Carlo: {done} of {len(batch)} runs completed the path; "
                  f"{short} of {len(batch)} left a leg unacquired. The columns min, median "
                  "and max are over the runs where the number is finite (a run that did "
                  "not complete has no time to complete; a leg never acquired makes the "
                  "acquisition time infinite). The heading gains are designed for a "
                  f"±{100 * DESIGN_BOX:g} % box and flown on the ±{100 * args.box:g} % one."]
    lines += ["", "Definitions: the module notes of `auv_control.studies.mission_metrics`; "
              "one row per run in metrics.csv.", ""]
    return "\n".join(lines)


def run(args):
    """Run ``mission`` with parsed arguments; return the exit status."""
    import matplotlib.pyplot as plt

    from ..controllers.guidance import read_waypoints
    from ..studies.mission import fly_mission, mission_monte_carlo
    from ..studies.mission_metrics import MISSION_UNITS
    from ..studies.output import OutputDir
    from ..vehicles.current import ocean_current

    current = None
    if args.current is not None:
        speed, direction, *vertical = _current(args.current)
        current = ocean_current(speed, math.radians(direction), *vertical)
    waypoints = None
    if args.waypoints is not None:
        try:
            waypoints = read_waypoints(args.waypoints)
        except OSError as err:
            raise UsageError(f"argument --waypoints: cannot read {args.waypoints}: "
                             f"{err.strerror}") from None
        if waypoints.shape[1] != 3:
            raise UsageError(f"argument --waypoints: {args.waypoints} has "
                             f"{waypoints.shape[1]} columns; a mission needs north, east, "
                             "depth [m] on each line")
    out = OutputDir(args.out, force=args.force, command="mission")
    figures = [f"{name}.{args.format}" for name in FIGURES]
    out.check([*figures, "metrics.csv", "report.md"])

    options = {"guidance": args.guidance, "heading": args.heading, "depth": args.depth}
    progress = Progress("mission", "runs")
    total = 1 if args.runs == 1 else args.runs + 1  # the nominal run, then the Monte Carlo
    result = fly_mission(waypoints, current=current, period=1.0 / args.rate, T=args.horizon,
                         **options)
    progress(1, total)
    metrics = result.metrics()
    rows = [("nominal", metrics)]
    batch = []
    if args.runs > 1:
        batch = mission_monte_carlo(args.runs, waypoints, current=current, box=args.box,
                                    seed=args.seed, period=1.0 / args.rate, T=args.horizon,
                                    progress=lambda done, total: progress(done + 1, total + 1),
                                    **options)
        rows += [(f"run {i}", m) for i, m in enumerate(batch)]
    written = []
    for name, fig in zip(figures, result.plot(), strict=True):
        try:
            written.append(out.save_figure(name, fig, dpi=120))
        finally:
            plt.close(fig)
    written.append(out.write_text("metrics.csv", _csv(rows, MISSION_UNITS)))
    written.append(out.write_text("report.md", _report(args, result, metrics, MISSION_UNITS,
                                                       figures, batch)))
    out.prune()
    for path in written:
        print(f"wrote {path}")
    return 0

