"""``auv-control analyze``: Bode, Nyquist, sensitivity and margins of the heading loop."""

import csv
import io
import textwrap

import numpy as np

from .common import SLIDING_MODE_CONTROLLERS, add_output_arguments

__all__: list[str] = []

FIGURES = ("bode", "nyquist", "sensitivity")


def register(subparsers):
    """Add the ``analyze`` command to the ``auv-control`` parser."""
    parser = subparsers.add_parser(
        "analyze",
        help="linearise the loop at rest: Bode, Nyquist, sensitivity and margins",
        description="Linearise the heading loop (paper preset, default gains) at rest, "
        "break it at the plant input tau and write its Bode plot with margins, its "
        "Nyquist plot, the magnitudes of S and T, and margins.csv; print the margins.",
    )
    parser.add_argument(
        "--controller", choices=SLIDING_MODE_CONTROLLERS, default="smc",
        help="sliding-mode controller: smc (a1=1, beta=20, eps=0.5) or ismc "
        "(also a2=0.25); default smc",
    )
    add_output_arguments(parser, "auv_control_analysis")
    parser.set_defaults(func=run)
    return parser


def _table(controller, m):
    rows = []
    for name, value in m.as_dict().items():
        rows.append({"controller": controller, "at": "tau", "quantity": name,
                     "value": value, "unit": m.UNITS[name]})
    return rows


def _format(value, digits=6):
    if isinstance(value, (bool, np.bool_)):
        return str(bool(value))
    if isinstance(value, (int, np.integer)):
        return str(int(value))
    return f"{value:.{digits}g}"


def run(args):
    """Run ``analyze`` with parsed arguments; return the exit status."""
    import matplotlib.pyplot as plt

    from ..analysis.loops import complementary_sensitivity, loop_transfer, sensitivity
    from ..analysis.stability import margins
    from ..controllers.sliding_mode import CONTROLLERS
    from ..plotting.analysis import bode_margins_plot, nyquist_plot, sensitivity_plot
    from ..plotting.style import FIGURE_DPI
    from ..studies.output import OutputDir
    from ..vehicles.plant import steering_plant

    out = OutputDir(args.out, force=args.force, command="analyze")
    names = [f"{figure}.{args.format}" for figure in FIGURES] + ["margins.csv"]
    out.check(names)  # refuse foreign files before any work

    controller = CONTROLLERS[args.controller]()
    L = loop_transfer(steering_plant(), controller)
    m = margins(L)
    label = args.controller.upper()

    bode = bode_margins_plot(L, title=f"{label} loop broken at the plant input tau")
    nyquist = nyquist_plot(L, title=f"Nyquist plot of L, {label}, broken at tau")
    st = sensitivity_plot(sensitivity(L), complementary_sensitivity(L),
                          title=f"Sensitivity S and complementary sensitivity T, {label}")
    for figure, plot in zip(FIGURES, (bode, nyquist, st), strict=True):
        out.save_figure(f"{figure}.{args.format}", plot.figure, dpi=FIGURE_DPI)
        plt.close(plot.figure)

    rows = _table(args.controller, m)
    buffer = io.StringIO()
    writer = csv.DictWriter(buffer, fieldnames=list(rows[0]), lineterminator="\n")
    writer.writeheader()
    for row in rows:
        writer.writerow({**row, "value": _format(row["value"], digits=12)})
    out.write_text("margins.csv", buffer.getvalue())
    out.prune()  # the files of an earlier run that this one did not write again

    print(f"Margins of the {label} loop broken at the plant input tau "
          "(paper preset, linearised at rest):")
    print(textwrap.indent(str(m), "  "))
    print(f"wrote {', '.join(names)} to {out.path}")
    return 0
