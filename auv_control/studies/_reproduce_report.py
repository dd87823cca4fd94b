"""The text :func:`reproduce` writes (private): metrics.csv and report.md.

report.md sets each paper figure beside what the paper claims and what was
measured: the set-up (:func:`_setup_lines`), a line of numbers per scenario
and a verdict per figure (:func:`_verdict`), every verdict word decided from
the numbers, every bound rounded up (:func:`_upper`); then the metrics table
and the list of files.
"""

import csv
import decimal
import io
import math

import numpy as np

from .._version import __version__
from ..simulation.response import DEFAULT_SOLVER
from ..vehicles.parameters import SteeringParameters
from .figures import FIGURES
from .metrics import METRIC_COLUMNS, METRIC_KEYS, METRIC_UNITS, SETTLING_BAND
from .scenario import UNCERTAIN, get_scenario, predicted_error
from .worst_case import worst_box_corner

METRICS_FILE = "metrics.csv"
REPORT_FILE = "report.md"

#: Overshoots [% of |e1(0)|] below this are integration noise: the report and
#: the printed table show them as 0; metrics.csv keeps them.
OVERSHOOT_FLOOR = 1e-4

#: A run "holds psi_d with zero error" if max |e1| over the last TAIL seconds
#: is at most this fraction of |e1(0)| (1 mrad for psi(0) = 1 rad): 20 times
#: below the smallest error a disturbance leaves in the study (4.2 mrad).
ZERO_ERROR = 1e-3

#: "The moment decays to zero": |tau(end)| at most this fraction of the peak.
ZERO_MOMENT = 1e-3

#: Length [s] of the final window of the steady-state metrics.
TAIL = 5.0


def _number(value, digits=4):
    if value is None or (isinstance(value, float) and math.isnan(value)):
        return "nan"
    return f"{value:.{digits}g}"


def _upper(value, digits=4):
    """`value` rounded up (towards +inf) to `digits` significant digits: a true bound."""
    if value is None or math.isnan(value):
        return "nan"
    if value == 0 or math.isinf(value):
        return _number(value, digits)
    exact = decimal.Decimal(value)  # the float's exact binary value
    quantum = decimal.Decimal(1).scaleb(exact.adjusted() - digits + 1)
    return _number(float(exact.quantize(quantum, rounding=decimal.ROUND_CEILING)), digits)


def _shown(key, value):
    """A metric as the report prints it: overshoot noise below the floor is 0."""
    if key == "overshoot" and value < OVERSHOOT_FLOOR:
        return 0.0
    return value


def _metrics_csv(metrics, controllers):
    buffer = io.StringIO()
    writer = csv.writer(buffer, lineterminator="\n")
    writer.writerow(["scenario", "controller", *(METRIC_COLUMNS[k] for k in METRIC_KEYS)])
    for name, m in metrics.items():
        writer.writerow([name, controllers[name], *(repr(float(m[k])) for k in METRIC_KEYS)])
    return buffer.getvalue()


def _overshoot(m):
    return f"{_number(_shown('overshoot', m['overshoot']), 3)} %"


def _scenario_line(name, m, resp):
    scenario = get_scenario(name)
    settled = (
        f"settles ({_number(100 * SETTLING_BAND)} %) at {_number(m['settling_time'])} s"
        if not math.isnan(m["settling_time"])
        else f"never settles in the {_number(100 * SETTLING_BAND)} % band"
    )
    text = (
        f"`{name}` ({scenario.controller.upper()}): {settled}, overshoot "
        f"{_overshoot(m)}, max |e1| over the last {_number(TAIL)} s "
        f"{_number(m['steady_state_error_max'])} rad, peak |tau| "
        f"{_number(m['peak_moment'])} N·m, psi(end) = {_number(float(resp.outputs['psi'][-1]))}"
        " rad"
    )
    if not scenario.perturbation and scenario.law == "corrected" and (
        scenario.d_constant or scenario.d_amplitude
    ):
        offset, amplitude = predicted_error(scenario)
        text += (
            f"; closed form: offset {_number(offset)} rad, amplitude {_number(amplitude)} rad"
        )
    return text + "."


def _zero_error(name, m):
    """Whether scenario `name` holds psi_d with zero error (see ZERO_ERROR)."""
    scenario = get_scenario(name)
    return m[name]["steady_state_error_max"] <= ZERO_ERROR * abs(scenario.psi0 - scenario.psi_d)


def _join(names):
    names = [f"`{n}`" for n in names]
    return names[0] if len(names) == 1 else ", ".join(names[:-1]) + " and " + names[-1]


def _tail(resp, signal):
    return np.asarray(resp.outputs[signal])[resp.time >= resp.time[-1] - TAIL]


def _uniform(scenario):
    """Whether the scenario scales every coefficient but u0 by one factor."""
    factors = dict(scenario.perturbation)
    return set(factors) == set(UNCERTAIN) and len(set(factors.values())) == 1


def _verdict(key, m, runs):
    """One paragraph per figure comparing the claim with the numbers (or None).

    Every verdict word is decided here from the measured numbers; upper
    bounds are rounded up (:func:`_upper`), never to nearest.
    """
    spec = FIGURES[key]
    if not all(name in m for name in spec.scenarios):
        return None
    last = {name: m[name]["steady_state_error_max"] for name in spec.scenarios}
    zero = {name: _zero_error(name, m) for name in spec.scenarios}
    worst_last = _upper(max(last.values()))
    tol = f"{_number(ZERO_ERROR)} of |e1(0)|"
    if key == "fig2":
        tau_end = {n: abs(float(runs[n].outputs["tau"][-1])) for n in spec.scenarios}
        decays = all(tau_end[n] <= ZERO_MOMENT * m[n]["peak_moment"] for n in spec.scenarios)
        if all(zero.values()) and decays:
            head = ("Reproduced, except 'in finite time': both loops bring psi to psi_d "
                    f"(max |e1| over the last {_number(TAIL)} s at most {worst_last} rad, "
                    f"below {tol}) and the moment decays to zero (|tau(end)| at most "
                    f"{_upper(max(tau_end.values()))} N·m).")
        else:
            failing = [n for n in spec.scenarios if not zero[n]
                       or tau_end[n] > ZERO_MOMENT * m[n]["peak_moment"]]
            head = (f"Not reproduced for {_join(failing)}: max |e1| over the last "
                    f"{_number(TAIL)} s up to {worst_last} rad, |tau(end)| up to "
                    f"{_upper(max(tau_end.values()))} N·m.")
        smc, ismc = m["nominal-smc"], m["nominal-ismc"]
        a1 = get_scenario("nominal-smc").a1
        return (
            f"{head} The SMC settles in {_number(smc['settling_time'])} s; "
            f"ln(50)/a1 = {_number(math.log(50) / a1)} s plus the "
            f"{_number(smc['reaching_time'])} s reaching phase make "
            f"{_number(math.log(50) / a1 + smc['reaching_time'])} s. The ISMC, whose "
            f"integral starts at 0, overshoots by {_overshoot(ismc)} and settles in "
            f"{_number(ismc['settling_time'])} s. Inside the boundary layer the loop is "
            "linear, so the error decays exponentially: convergence is asymptotic, not in "
            "finite time."
        )
    if key == "fig3":
        head = ("Reproduced" if all(zero.values())
                else f"Not reproduced for {_join([n for n in zero if not zero[n]])}")
        return (
            f"{head}: max |e1| over the last {_number(TAIL)} s: SMC "
            f"{_number(last['nominal-smc'])} rad, ISMC {_number(last['nominal-ismc'])} rad "
            f"(zero error: at most {tol}); S enters the boundary layer |S| <= eps after "
            f"{_number(m['nominal-smc']['reaching_time'])} s."
        )
    if key == "fig4":
        perturbed = [n for n in spec.scenarios if n != "nominal-smc"]
        settle = {n: m[n]["settling_time"] for n in spec.scenarios}
        converged = [n for n in perturbed if zero[n]]
        if len(converged) == len(perturbed):
            head = (f"Reproduced, except 'in finite time': every perturbed plant converges "
                    f"(max |e1| over the last {_number(TAIL)} s at most "
                    f"{_upper(max(last[n] for n in perturbed))} rad)")
        else:
            head = (f"Not reproduced for {_join([n for n in perturbed if not zero[n]])} "
                    f"(max |e1| over the last {_number(TAIL)} s up to {worst_last} rad)")
        text = head + "; settling times " + ", ".join(
            f"{n} {_number(v)} s" for n, v in settle.items()) + "."
        timed = {n: settle[n] for n in perturbed if not math.isnan(settle[n])}
        if "worst-corner" in perturbed:
            _, pole = worst_box_corner("smc")
            slowest = max(timed, key=timed.get) if timed else None
            text += (f" The worst corner of the ±20 % box has the slowest linearised pole "
                     f"{_number(pole)} 1/s, so about ln(50)/{_number(-pole)} = "
                     f"{_number(math.log(50) / -pole)} s; ")
            if slowest == "worst-corner":
                text += "in simulation it is also the slowest of the perturbed runs."
            elif slowest is None:
                text += "no perturbed run settles."
            else:
                text += (f"in simulation it settles in {_number(settle['worst-corner'])} s, "
                         f"not the slowest: {slowest} takes {_number(settle[slowest])} s.")
        uniform = [n for n in ("perturbed+20", "perturbed-20")
                   if n in perturbed and _uniform(get_scenario(n))]
        if uniform and not math.isnan(settle["nominal-smc"]) and all(n in timed for n in uniform):
            change = max(abs(settle[n] / settle["nominal-smc"] - 1) for n in uniform)
            text += (f" The uniform ±20 % perturbations of the paper change the settling "
                     f"time by at most {_upper(100 * change, 2)} %: scaling every "
                     "coefficient of the sway equation by one factor leaves it unchanged.")
        return text
    if key == "fig5":
        offset, _ = predicted_error(get_scenario("constant-smc"))
        measured = m["constant-smc"]["steady_state_error_mean"]
        head = ("Reproduced for the ISMC" if zero["constant-ismc"]
                else "Not reproduced: the ISMC leaves an error")
        return (
            f"{head} (max |e1| over the last {_number(TAIL)} s "
            f"{_number(last['constant-ismc'])} rad; zero error: at most {tol}). The SMC "
            f"keeps a steady offset of {_number(measured)} rad "
            f"({_number(np.degrees(measured), 3)} deg); the closed form "
            f"eps d/(a1 beta (I_z - N_rdot)) = {_number(offset)} rad, a relative difference "
            f"of at most {_upper(abs(measured / offset - 1), 2)}."
        )
    if key == "fig6":
        amp = {n: predicted_error(get_scenario(n))[1] for n in spec.scenarios}
        if zero["cosine-ismc"]:
            head = "Reproduced: the ISMC removes d1 = 2 cos t."
        elif not any(zero.values()):
            head = ("Not reproduced as worded: neither controller removes d1 = 2 cos t; the "
                    "integral action, a zero at s = 0, rejects constants, not a sinusoid.")
        else:
            head = "Not reproduced as worded: the ISMC does not remove d1 = 2 cos t."
        return (
            f"{head} Max |e1| over the last {_number(TAIL)} s: "
            f"{_number(last['cosine-smc'])} rad (SMC; closed-form amplitude "
            f"{_number(amp['cosine-smc'])} rad) and {_number(last['cosine-ismc'])} rad "
            f"(ISMC; closed form {_number(amp['cosine-ismc'])} rad), zero error being at most "
            f"{tol}. The error is at most {_upper(np.degrees(max(last.values())), 3)} deg."
        )
    if key == "fig7":
        held = [n for n in spec.scenarios if zero[n]]
        other = [n for n in spec.scenarios if not zero[n]]
        values = ", ".join(f"{n} {_number(v)} rad" for n, v in last.items())
        if not other:
            return (f"Reproduced: the ISMC holds psi_d with zero error (at most {tol}) in "
                    f"every case (max |e1| over the last {_number(TAIL)} s: {values}).")
        text = (f"Partly reproduced: max |e1| over the last {_number(TAIL)} s: {values}. "
                + (f"Zero error (at most {tol}) in {_join(held)}; " if held else "")
                + f"an error of at most {_upper(max(last[n] for n in other))} rad "
                f"({_upper(np.degrees(max(last[n] for n in other)), 3)} deg) remains in "
                f"{_join(other)}")
        cosine = [n for n in other if get_scenario(n).d_amplitude]
        if cosine == other:
            text += ", every one of them under the sinusoidal disturbance"
        return text + "."
    if key == "errata":
        resp = runs["printed-law"]
        psi_end = float(resp.outputs["psi"][-1])
        rate = _tail(resp, "r")
        mean, spread = float(np.mean(rate)), float(np.ptp(rate))
        tracks = not math.isnan(m["printed-law"]["settling_time"])
        text = ("The law as printed settles" if tracks
                else "The law as printed does not track")
        text += f": psi(end) = {_number(psi_end)} rad ({_number(np.degrees(psi_end))} deg)"
        if not tracks and abs(mean) > 0 and spread <= 0.01 * abs(mean):
            text += (f", a steady turn (r over the last {_number(TAIL)} s = "
                     f"{_number(np.degrees(mean))} deg/s, varying by at most "
                     f"{_upper(np.degrees(spread), 2)} deg/s)")
        return (f"{text}; the corrected law settles in "
                f"{_number(m['nominal-smc']['settling_time'])} s.")
    return None


def _setup_lines(selected):
    paper = SteeringParameters.paper()
    chosen = [get_scenario(n) for n in selected]
    base = get_scenario("nominal-smc")
    durations = sorted({s.duration for s in chosen})
    solver = ", ".join(f"{k} {v}" for k, v in DEFAULT_SOLVER.items() if k != "method")
    ismc = get_scenario("nominal-ismc")
    ratio = ismc.a2 / (ismc.a1**2 / 4)  # s^2 + a1 s + a2: critically damped at 1
    damping = ("= a1²/4: a critically damped ISMC surface" if ratio == 1.0
               else f"= {_number(ratio)} a1²/4: an {'under' if ratio > 1 else 'over'}damped "
               "ISMC surface")
    laws = sorted({s.law for s in chosen if s.name != "printed-law"})
    if laws == ["corrected"]:
        law = "the corrected law, the one the Lyapunov step (16) needs; "
    elif laws:
        law = "the laws " + ", ".join(f"'{x}'" for x in laws) + " (see `smc_controller`); "
    else:
        law = ""
    return [
        "- Plant: eq. (18) with Table II (`SteeringParameters.paper()`); Table II omits "
        "`I_z` and `N_r`, taken from the REMUS vehicle the paper cites (Prestero 2001): "
        f"`I_z = {paper.I_z!r}` kg·m², `N_r = {paper.N_r!r}` kg·m²/s. Surge speed "
        f"u0 = {paper.u0:g} m/s.",
        f"- Law: {law}the law as printed is the `printed-law` scenario (errata figure).",
        f"- psi(0) = {base.psi0:g} rad, psi_d = {base.psi_d:g} (the model does not depend "
        "on psi, so any constant reference gives the same error), "
        f"a1 = {base.a1:g} 1/s, a2 = {ismc.a2:g} 1/s² ({damping}), beta = {base.beta:g} rad/s², "
        f"eps = {base.eps:g} rad/s (Table II); "
        + " and ".join(f"{d:g}" for d in durations)
        + f" s; {DEFAULT_SOLVER['method']} with {solver}.",
        "- Perturbations: the controller keeps the nominal model; `perturbed±20` scales "
        "every coefficient but u0; `worst-corner` is the corner of the ±20 % box "
        f"({2 ** len(UNCERTAIN)} corners) with the slowest linearised closed-loop pole "
        "(`worst_box_corner`).",
    ]


def _report(selected, metrics, controllers, runs, figure_files, elapsed):
    lines = [
        "# Reproduction of Mudassir & Memon (2020), Sections IV-V",
        "",
        f"Written by `auv-control reproduce` (auv_control {__version__}) in "
        f"{elapsed:.1f} s. Each figure is set beside what the paper claims and what was "
        "measured; every number is in `metrics.csv`. Bounds (\"at most\") are rounded up; "
        f"overshoots below {OVERSHOOT_FLOOR:g} % of |e1(0)| (integration noise) are printed "
        "as 0, `metrics.csv` keeps the raw values. A run has zero error when max |e1| over "
        f"the last {_number(TAIL)} s is at most {_number(ZERO_ERROR)} of |e1(0)|.",
        "",
        "## Set-up",
        "",
        *_setup_lines(selected),
        "",
        "## Figures",
        "",
    ]
    for key, path in figure_files.items():
        spec = FIGURES[key]
        heading = spec.paper_figure if key != "errata" else "Errata"
        lines += [f"### {heading}: {spec.title}", "", f"![{heading}]({path.name})", ""]
        lines += [f"**The paper:** {spec.claim}", "", "**Measured:**", ""]
        lines += [
            f"- {_scenario_line(name, metrics[name], runs[name])}"
            for name in spec.scenarios if name in metrics
        ]
        verdict = _verdict(key, metrics, runs)
        if verdict:
            lines += ["", f"**Verdict:** {verdict}"]
        lines.append("")
    header = ["scenario", "controller"] + [f"{k} [{METRIC_UNITS[k]}]" for k in METRIC_KEYS]
    lines += [
        "## Metrics",
        "",
        f"Settling time: last entry into |e1| <= {_number(100 * SETTLING_BAND)} % of "
        "|e1(0)|; overshoot: how far e1 crosses past zero beyond the final max |e1| (a "
        "ripple that stays is no overshoot), in % of |e1(0)| (below "
        f"{OVERSHOOT_FLOOR:g} %: 0); steady-state error: mean and max of |e1| over the last "
        f"{_number(TAIL)} s; reaching time: first |S| <= eps; control energy: ∫ tau² dt; "
        "chattering: total variation of tau per second. Sampled on each scenario's output "
        "grid.",
        "",
        "| " + " | ".join(header) + " |",
        "|" + "---|" * len(header),
    ]
    for name in selected:
        row = [f"`{name}`", controllers[name]] + [
            _number(_shown(k, metrics[name][k])) for k in METRIC_KEYS
        ]
        lines.append("| " + " | ".join(row) + " |")
    lines += [
        "",
        "## Files",
        "",
        *(f"- `{p.name}`: {FIGURES[k].paper_figure} figure" for k, p in figure_files.items()),
        f"- `{METRICS_FILE}`: one row per scenario (and its controller), one column per metric",
        f"- `{REPORT_FILE}`: this report",
        "",
    ]
    return "\n".join(lines)
