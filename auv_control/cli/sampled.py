"""``auv-control sampled``: the heading loop run by a sampling computer, and its chatter."""

import argparse
import csv
import io

import numpy as np

from .common import SLIDING_MODE_CONTROLLERS, _number, add_output_arguments, positive

__all__: list[str] = []

#: Final window [s] over which the chatter (peak-to-peak moment) is measured.
WINDOW = 2.0

#: The controller's discretisations (simulation.sampled.DISCRETIZATIONS, written out
#: so that ``--help`` imports no python-control; a test checks that they agree).
DISCRETIZATIONS = ("explicit", "implicit")


def delay_samples(text):
    """argparse type: a whole number of samples >= 0."""
    value = _number(int, text)
    if value < 0:
        raise argparse.ArgumentTypeError(f"must be an int >= 0, got {value}")
    return value


def register(subparsers):
    """Add the ``sampled`` command to the ``auv-control`` parser."""
    parser = subparsers.add_parser(
        "sampled",
        help="run the controller sampled (ZOH, computation delay): response and chatter",
        description="Simulate the paper's heading loop (psi(0) = 1 rad, psi_d = 0) with the "
        "controller run at a sampling period, its command held between samples and "
        "optionally some samples late, discretised explicitly (forward Euler) or "
        "implicitly (the switching value at the predicted sliding variable); write the "
        "heading and held moment (response."
        "FORMAT) and the moment at the samples (samples.csv); print the chatter "
        f"(peak-to-peak moment over the last {WINDOW:g} s), the sufficient bound on the "
        "period and the spectral radius and margins of the linearised sampled loop.",
    )
    parser.add_argument("--period", metavar="T", type=positive, default=0.05,
                        help="sampling period [s] (default: 0.05, 20 Hz)")
    parser.add_argument("--delay", metavar="N", type=delay_samples, default=0,
                        help="computation delay [samples] (default: 0)")
    parser.add_argument("--controller", choices=SLIDING_MODE_CONTROLLERS, default="smc",
                        help="sliding-mode controller, paper gains (default: smc)")
    parser.add_argument("--discretization", choices=DISCRETIZATIONS, default="explicit",
                        help="how the controller is sampled (default: explicit)")
    parser.add_argument("--duration", metavar="S", type=positive, default=10.0,
                        help=f"simulated time [s], >= {2 * WINDOW:g} (default: 10)")
    add_output_arguments(parser, "auv_control_sampled")
    parser.set_defaults(func=run)
    return parser


def run(args):
    """Run ``sampled`` with parsed arguments; return the exit status."""
    import matplotlib.pyplot as plt

    from ..analysis.chatter import chatter_amplitude, chatter_bound, chatter_threshold
    from ..analysis.sampled import sampled_loop
    from ..controllers.sliding_mode import CONTROLLERS
    from ..plotting.sampled import plot_sampled_responses
    from ..simulation.hybrid import simulate_sampled
    from ..studies.output import OutputDir
    from ..vehicles.plant import steering_plant

    if args.duration < 2 * WINDOW:
        raise ValueError(f"--duration must be >= {2 * WINDOW:g} s, got {args.duration:g}")
    out = OutputDir(args.out, force=args.force, command="sampled")
    names = [f"response.{args.format}", "samples.csv"]
    out.check(names)

    controller = CONTROLLERS[args.controller]()
    plant = steering_plant()
    times = np.linspace(0.0, args.duration, int(round(args.duration / 0.01)) + 1)
    implicit = args.discretization == "implicit"
    resp = simulate_sampled(plant, controller, times, period=args.period, delay=args.delay,
                            x0={"psi": 1.0}, discretization=args.discretization)
    amplitude = chatter_amplitude(resp, WINDOW)
    gains = controller.params
    bound = chatter_bound(gains["beta"], gains["eps"], args.delay,
                          discretization=args.discretization)
    linear = sampled_loop(plant, controller, args.period, delay=args.delay,
                          discretization=args.discretization)

    label = (f"{args.controller.upper()}, T = {1e3 * args.period:g} ms, delay {args.delay}"
             + (", implicit" if implicit else ""))
    fig = plot_sampled_responses([resp], [label])
    out.save_figure(f"response.{args.format}", fig, dpi=120)
    plt.close(fig)

    samples = resp.samples
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    units = {"tau": "N·m", "s": "rad/s", "e1": "rad"}
    writer.writerow(["t [s]"] + [f"{y} [{units.get(y, '-')}]" for y in samples.output_labels])
    for k, t in enumerate(samples.time):
        writer.writerow([f"{t:.9g}"] + [f"{v:.12g}" for v in samples.outputs[:, k]])
    out.write_text("samples.csv", buffer.getvalue())
    out.prune()

    verdict = "chatters" if amplitude > chatter_threshold(gains["beta"]) else "chatter-free"
    rows = [
        (f"chatter: peak-to-peak tau, last {WINDOW:g} s ({verdict})", amplitude, "N·m"),
        ("sufficient chatter-free period (bound on beta T / "
         f"{'(eps + T beta)' if implicit else 'eps'})", bound, "s"),
        ("spectral radius of the linearised sampled loop "
         f"({'stable' if linear.stable else 'unstable'})", linear.spectral_radius, ""),
        ("phase margin of the sampled loop", linear.phase_margin, "deg"),
        ("delay margin of the sampled loop", linear.delay_margin, "s"),
    ]
    print(f"{label} (paper preset, psi(0) = 1 rad):")
    width = max(len(row[0]) for row in rows)
    for text, value, unit in rows:
        print(f"  {text:<{width}}  {value:>12.6g}  {unit}")
    print(f"wrote {', '.join(names)} to {out.path}")
    return 0
