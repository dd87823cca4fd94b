"""Stability margins of a loop transfer function: gain, phase, delay, peak sensitivity."""

import dataclasses

import control as ct
import numpy as np

from ..blocks.loop import closed_loop
from .loops import _check_siso, loop_transfer

__all__ = ["Margins", "margins", "nyquist_contour", "loop_margins"]


#: Phase crossovers with a larger gain margin (|L| below 1e-9) are rounding
#: artefacts of the asymptotic -180 deg of a relative degree >= 2, not margins.
GAIN_MARGIN_CUTOFF = 1e9


@dataclasses.dataclass(frozen=True)
class Margins:
    """Stability margins of a loop transfer function, as :func:`margins` finds them.

    Parameters
    ----------
    gain_margin : float
        Factor (a ratio, not dB) by which the loop gain may change before the
        closed loop loses stability at a phase crossover; python-control's
        choice, the crossover nearest 1 on a log scale. Below 1 it is a gain
        *reduction* margin (typical of an open-loop unstable ``L``). ``inf``
        when the phase never crosses -180°.
    phase_margin : float
        Phase margin [deg] at the gain crossover python-control reports.
        ``inf`` when ``|L|`` never crosses 1.
    gain_crossover : float
        Frequency [rad/s] where ``|L| = 1`` (of `phase_margin`); NaN if none.
    phase_crossover : float
        Frequency [rad/s] where the phase crosses -180° (of `gain_margin`);
        NaN if none.
    delay_margin : float
        Smallest pure delay [s] that destabilises the loop: the minimum over
        all gain crossovers of ``(phase margin mod 360°) / crossover``;
        ``inf`` with no crossover, 0 if the closed loop is already unstable.
    peak_sensitivity : float
        ``Ms = max |S(jw)|``, ``S = 1 / (1 + L)`` (dimensionless); ``1 / Ms``
        is the smallest distance of the Nyquist curve to -1. NaN when the
        closed loop is unstable (then ``max |S(jw)|`` measures nothing).
    peak_frequency : float
        Frequency [rad/s] of `peak_sensitivity` (``inf`` if the supremum is
        approached as ``w -> inf``; NaN when the closed loop is unstable).
    peak_complementary : float
        ``Mt = max |T(jw)|``, ``T = L / (1 + L)`` (dimensionless): above 1,
        the loop amplifies reference and noise there. NaN when the closed
        loop is unstable.
    peak_complementary_frequency : float
        Frequency [rad/s] of `peak_complementary` (0 for a monotone roll-off
        from ``T(0)``; NaN when the closed loop is unstable).
    closed_loop_stable : bool
        Whether every pole of ``feedback(L, 1)`` has a negative real part.
    open_loop_unstable_poles : int
        Number ``P`` of poles of ``L`` in the open right half plane.
    encirclements : int
        Net clockwise encirclements ``N`` of -1 by the Nyquist curve, as
        ``control.nyquist_response`` counts them; the closed loop has
        ``Z = N + P`` unstable poles.

    Examples
    --------
    >>> from auv_control import Margins
    >>> [f.name for f in __import__("dataclasses").fields(Margins)][:3]
    ['gain_margin', 'phase_margin', 'gain_crossover']
    """

    gain_margin: float
    phase_margin: float
    gain_crossover: float
    phase_crossover: float
    delay_margin: float
    peak_sensitivity: float
    peak_frequency: float
    peak_complementary: float
    peak_complementary_frequency: float
    closed_loop_stable: bool
    open_loop_unstable_poles: int
    encirclements: int

    #: Units of the fields, for tables.
    UNITS = {
        "gain_margin": "1", "phase_margin": "deg", "gain_crossover": "rad/s",
        "phase_crossover": "rad/s", "delay_margin": "s", "peak_sensitivity": "1",
        "peak_frequency": "rad/s", "peak_complementary": "1",
        "peak_complementary_frequency": "rad/s", "closed_loop_stable": "",
        "open_loop_unstable_poles": "", "encirclements": "",
    }

    def __str__(self):
        """The margins as a few readable lines, with units."""

        def at(value, unit, w, none):
            if not np.isfinite(value):
                return none
            where = "as w -> inf" if np.isinf(w) else f"at {w:.4g} rad/s"
            return f"{value:.4g}{unit} {where}"

        gm = self.gain_margin
        gain = (
            at(gm, f" ({20 * np.log10(gm):.3g} dB)", self.phase_crossover,
               "inf (the phase never crosses -180 deg)")
            if gm > 0 else "0"
        )
        delay = self.delay_margin
        delay = (
            "inf (no gain crossover)" if np.isinf(delay)
            else f"{delay:.4g} s" if delay >= 1 else f"{1e3 * delay:.4g} ms"
        )
        unstable = "NaN (the closed loop is unstable)"
        lines = [
            ("gain margin", gain),
            ("phase margin", at(self.phase_margin, " deg", self.gain_crossover,
                                "inf (|L| never crosses 1)")),
            ("delay margin", delay),
            ("peak |S|", at(self.peak_sensitivity, "", self.peak_frequency, unstable)),
            ("peak |T|", at(self.peak_complementary, "", self.peak_complementary_frequency,
                            unstable)),
            ("closed loop", f"{'stable' if self.closed_loop_stable else 'UNSTABLE'} "
             f"(P = {self.open_loop_unstable_poles} open-loop unstable poles, "
             f"N = {self.encirclements} clockwise encirclements of -1)"),
        ]
        return "\n".join(f"{name:<13} {text}" for name, text in lines)

    def as_dict(self):
        """Return the fields as a dict by name.

        Returns
        -------
        dict
            ``{'gain_margin': ..., 'phase_margin': ..., ...}``.

        Examples
        --------
        >>> import control as ct
        >>> from auv_control import margins
        >>> margins(ct.ss(ct.tf([1], [1, 3, 2, 0]))).as_dict()["open_loop_unstable_poles"]
        0
        """
        return dataclasses.asdict(self)


def _unstable(poles, strict):
    scale = max(1.0, float(np.max(np.abs(poles), initial=0.0)))
    tol = 1e-9 * scale
    return poles.real > tol if strict else poles.real >= -tol


def _gain(A, B, C, D, w):
    """Largest singular value of C (jwI - A)^-1 B + D."""
    if np.isinf(w):
        return float(np.linalg.norm(D, 2)) if D.size else 0.0
    G = C @ np.linalg.solve(1j * w * np.eye(A.shape[0]) - A, B) + D
    return float(np.linalg.norm(G, 2))


def _linf_norm(A, B, C, D, rtol=1e-10):
    """Peak gain and its frequency by the Hamiltonian bisection of Bruinsma & Steinbuch.

    Valid for any A without imaginary-axis eigenvalues (then the peak is the
    L-infinity norm). Returns ``(peak, frequency)``.
    """
    n = A.shape[0]
    if n == 0:
        return _gain(A, B, C, D, np.inf), np.inf
    poles = np.linalg.eigvals(A)
    if np.any(np.abs(poles.real) <= 1e-12 * max(1.0, np.max(np.abs(poles)))):
        return np.inf, float(np.min(np.abs(poles.imag[np.abs(poles.real) <= 1e-12])))
    # Lower bound from the candidates of the algorithm plus a coarse sweep.
    candidates = [0.0, np.inf, *np.abs(poles)]
    candidates += list(np.logspace(-3, 3, 61) * max(1.0, float(np.max(np.abs(poles)))))
    peaks = [_gain(A, B, C, D, w) for w in candidates]
    k = int(np.argmax(peaks))
    peak, where = peaks[k], candidates[k]
    if peak == 0.0:
        return 0.0, where
    for _ in range(100):
        gamma = (1.0 + 2.0 * rtol) * peak
        R = D.T @ D - gamma**2 * np.eye(D.shape[1])
        Sm = D @ D.T - gamma**2 * np.eye(D.shape[0])
        Ri = np.linalg.inv(R)
        Ac = A - B @ Ri @ D.T @ C
        H = np.block([
            [Ac, -gamma * B @ Ri @ B.T],
            [gamma * C.T @ np.linalg.inv(Sm) @ C, -Ac.T],
        ])
        eig = np.linalg.eigvals(H)
        size = max(1.0, float(np.max(np.abs(eig))))
        imaginary = np.sort(eig.imag[(np.abs(eig.real) < 1e-7 * size) & (eig.imag > 0)])
        if imaginary.size == 0:
            break
        mids = np.concatenate([[imaginary[0] / 2], (imaginary[:-1] + imaginary[1:]) / 2,
                               [imaginary[-1]]]) if imaginary.size > 1 else imaginary
        gains = [_gain(A, B, C, D, w) for w in mids]
        k = int(np.argmax(gains))
        if gains[k] <= peak:
            break
        peak, where = gains[k], float(mids[k])
    return peak, where


def _contour(L, poles, cl_poles):
    """Frequencies [rad/s] and indentation radius of the Nyquist count (see nyquist_contour)."""
    sizes = np.abs(np.concatenate([poles, cl_poles, L.zeros()]))
    sizes = sizes[sizes > 1e-12 * max(1.0, float(np.max(sizes, initial=1.0)))]
    low = min(1.0, float(np.min(sizes, initial=1.0)))
    high = max(1.0, float(np.max(sizes, initial=1.0)),
               float(np.max(np.abs(L.C @ L.B), initial=0.0)) if L.nstates else 1.0)
    grid = [np.logspace(np.log10(low) - 4, np.log10(high) + 4, 1500)]
    for pole in np.concatenate([poles, cl_poles]):
        if pole.imag > 0:
            grid.append(pole.imag + abs(pole.real) * np.linspace(-5.0, 5.0, 101))
    omega = np.unique(np.concatenate(grid))
    return {"omega": np.concatenate(([0.0], omega[omega > 0])), "indent_radius": 1e-2 * low}


def nyquist_contour(L):
    """Frequencies and indentation for ``control.nyquist_response`` to count right.

    python-control's own frequency range for a loop that rolls off slowly
    (relative degree one, a large high-frequency gain, as the heading loop
    broken at ``tau``) ends while ``|L|`` is still large, and around poles
    at the origin of high multiplicity its default indentation (1e-4) meets
    the grid; the count of encirclements then comes out non-integer or
    wrong, with a warning. This contour starts at ``w = 0`` (python-control
    indents around the poles there with a radius a hundred times smaller
    than the nearest other pole, zero or closed-loop pole), runs four decades
    past the last feature of ``L``, so that ``|L|`` has rolled off, and is
    dense near lightly damped poles. :func:`margins` and
    :func:`nyquist_plot` use it.

    Parameters
    ----------
    L : control.StateSpace
        SISO continuous-time loop transfer function (a TransferFunction is
        converted to state space).

    Returns
    -------
    dict
        ``{'omega': ndarray [rad/s], 'indent_radius': float [rad/s]}``, to
        pass as ``control.nyquist_response(L, **nyquist_contour(L))``.

    Raises
    ------
    TypeError, ValueError
        If `L` is not a SISO continuous-time LTI system.

    Examples
    --------
    An open-loop unstable heading loop (``N_r = -10`` makes the yaw mode
    unstable); python-control's default range warns, this contour counts the
    one counter-clockwise encirclement the Nyquist criterion needs:

    >>> import control as ct
    >>> from auv_control import (SteeringParameters, loop_transfer, nyquist_contour,
    ...                          smc_controller, steering_plant)
    >>> plant = steering_plant(SteeringParameters.paper().replace(N_r=-10.0))
    >>> L = loop_transfer(plant, smc_controller())
    >>> ct.nyquist_response(L, **nyquist_contour(L)).count
    -1
    """
    L = _check_siso("L", L)
    A = np.asarray(L.A, dtype=float)
    poles = np.linalg.eigvals(A) if A.size else np.array([])
    S = ct.feedback(ct.ss([], [], [], [[1.0]]), L)
    cl_poles = np.linalg.eigvals(S.A) if S.nstates else np.array([])
    return _contour(L, poles, cl_poles)


def margins(L):
    """Gain, phase and delay margins, peak sensitivity and Nyquist count of a loop.

    Gain and phase margins and their frequencies are those of
    ``control.stability_margins`` (which picks, among several crossovers, the
    gain margin nearest 1 on a log scale and the smallest phase margin),
    except that phase crossovers where ``|L| < 1e-9`` are ignored: a loop of
    relative degree two or more approaches -180° as ``w -> inf`` and the
    root finder then reports crossings at rounding level.
    They measure distance to instability only if the loop *is* stable, so
    the closed-loop stability is decided separately, from the poles of
    ``feedback(L, 1)``, and checked by the Nyquist criterion: with ``P``
    open-loop poles in the right half plane and ``N`` clockwise encirclements
    of -1 (``control.nyquist_response``, which indents the contour around
    poles on the imaginary axis such as the heading integrator at 0), the
    closed loop has ``Z = N + P`` unstable poles. An open-loop unstable
    ``L`` (``P > 0``) needs ``N = -P``, i.e. counter-clockwise encirclements.

    Parameters
    ----------
    L : control.StateSpace
        SISO continuous-time loop transfer function under unity negative
        feedback, as :func:`loop_transfer` returns (a TransferFunction is
        converted to state space).

    Returns
    -------
    Margins
        ``gain_margin`` (ratio), ``phase_margin`` [deg], ``gain_crossover``
        and ``phase_crossover`` [rad/s], ``delay_margin`` [s],
        ``peak_sensitivity`` (Ms) and ``peak_frequency`` [rad/s],
        ``peak_complementary`` (Mt) and ``peak_complementary_frequency``
        [rad/s], ``closed_loop_stable``, ``open_loop_unstable_poles`` and
        ``encirclements``.

    Raises
    ------
    TypeError
        If `L` is not a StateSpace or TransferFunction.
    ValueError
        If `L` is not SISO or not continuous-time, or ``1 + L(inf) = 0``
        (the loop is not well posed).

    Notes
    -----
    Ms and Mt are computed by the Hamiltonian bisection of Bruinsma &
    Steinbuch (1990): ``gamma`` exceeds ``max |S(jw)|`` iff the Hamiltonian
    of ``S`` at ``gamma`` has no imaginary eigenvalue, refined to a relative
    1e-10 (the same for ``T``). ``print(margins(L))`` shows them all with
    units.

    Examples
    --------
    The textbook loop ``1 / (s (s + 1) (s + 2))``: phase crossover at
    ``sqrt(2)`` rad/s, where ``|L| = 1/6``:

    >>> import control as ct
    >>> from auv_control import margins
    >>> m = margins(ct.ss(ct.tf([1], [1, 3, 2, 0])))
    >>> round(m.gain_margin, 6), round(m.phase_crossover, 6), m.closed_loop_stable
    (6.0, 1.414214, True)
    >>> print(m)  # doctest: +NORMALIZE_WHITESPACE
    gain margin   6 (15.6 dB) at 1.414 rad/s
    phase margin  53.41 deg at 0.4457 rad/s
    delay margin  2.091 s
    peak |S|      1.568 at 0.7263 rad/s
    peak |T|      1.113 at 0.435 rad/s
    closed loop   stable (P = 0 open-loop unstable poles, N = 0 clockwise encirclements of -1)
    """
    L = _check_siso("L", L)
    A, B, C, D = (np.asarray(M, dtype=float) for M in (L.A, L.B, L.C, L.D))
    if abs(1.0 + D[0, 0]) < 1e-12:
        raise ValueError(f"1 + L(inf) = 0 for L = {L.name!r}: the loop is not well posed")
    S = ct.feedback(ct.ss([], [], [], [[1.0]]), L)
    cl_poles = np.linalg.eigvals(S.A) if S.nstates else np.array([])
    stable = not np.any(_unstable(cl_poles, strict=False))
    ol_poles = np.linalg.eigvals(A) if A.size else np.array([])
    P = int(np.count_nonzero(_unstable(ol_poles, strict=True)))

    gms, pms, _, wpcs, wgcs, _ = ct.stability_margins(L, returnall=True)
    # A relative degree >= 2 makes the phase approach -180 deg at high frequency,
    # where the polynomial root finder reports crossings with |L| ~ 1e-15: drop them.
    keep = np.asarray(gms) < GAIN_MARGIN_CUTOFF
    gms, wpcs = np.asarray(gms)[keep], np.asarray(wpcs)[keep]
    # python-control's choice: the gain margin nearest 1 on a log scale, the
    # smallest phase margin.
    if gms.size:
        k = int(np.argmin(np.abs(np.log(gms))))
        gm, wpc = gms[k], wpcs[k]
    else:
        gm, wpc = np.inf, np.nan
    if len(pms):
        k = int(np.argmin(np.abs(pms)))
        pm, wgc = pms[k], wgcs[k]
    else:
        pm, wgc = np.inf, np.nan
    if not stable:
        delay = 0.0
    elif len(wgcs):
        delays = [np.deg2rad(np.remainder(p, 360.0)) / w for p, w in zip(pms, wgcs, strict=True)
                  if w > 0]
        delay = float(min(delays)) if delays else 0.0
    else:
        delay = np.inf
    if stable:
        peak, where = _linf_norm(*(np.asarray(M, dtype=float) for M in (S.A, S.B, S.C, S.D)))
        T = ct.feedback(L, ct.ss([], [], [], [[1.0]]))
        peak_t, where_t = _linf_norm(*(np.asarray(M, dtype=float) for M in (T.A, T.B, T.C, T.D)))
    else:  # the L-infinity norm of an unstable S or T is no robustness measure
        peak, where, peak_t, where_t = np.nan, np.nan, np.nan, np.nan
    count = int(ct.nyquist_response(L, **_contour(L, ol_poles, cl_poles)).count)
    return Margins(
        gain_margin=float(gm), phase_margin=float(pm), gain_crossover=float(wgc),
        phase_crossover=float(wpc), delay_margin=float(delay),
        peak_sensitivity=float(peak), peak_frequency=float(where),
        peak_complementary=float(peak_t), peak_complementary_frequency=float(where_t),
        closed_loop_stable=bool(stable), open_loop_unstable_poles=P, encirclements=count,
    )


def loop_margins(plant, controller, *, actuator=None, at=None, params=None, psi_d=0.0, d=0.0,
                 operating_point=None):
    """Loop-at-a-time margins of a loop with several commands: one :class:`Margins` per command.

    Each command (rudder, stern plane, thrust, ...) in turn is broken with
    :func:`loop_transfer` while every other loop stays closed, and
    :func:`margins` is computed on that SISO loop. Loop-at-a-time margins
    say how much gain or phase each channel alone can lose; they do not
    bound simultaneous perturbations of several channels (a multivariable
    disk margin would).

    Parameters
    ----------
    plant : control.NonlinearIOSystem or Block
        The plant, as :func:`closed_loop` takes it.
    controller : system, Block or sequence of them
        The controllers, as :func:`closed_loop` takes them.
    actuator : system, Block or sequence of them, optional
        The actuators, as :func:`closed_loop` takes them.
    at : sequence of str, optional
        The signals to break, each as `at` of :func:`loop_transfer`; default
        every plant input a controller drives, in the plant's input order.
    params : dict, optional
        Parameter values by name.
    psi_d, d : float, optional
        Heading [rad] and disturbance [N·m] of the operating point found by
        :func:`operating_point` (default 0); not used with `operating_point`.
    operating_point : object with ``states`` and ``inputs``, optional
        The closed loop's operating point, such as :func:`trim_start` returns.

    Returns
    -------
    dict of str to Margins
        By the signal broken.

    Raises
    ------
    TypeError, ValueError, OperatingPointError
        As :func:`loop_transfer`.

    Examples
    --------
    >>> from auv_control import loop_margins, smc_controller, steering_plant
    >>> m = loop_margins(steering_plant(), smc_controller())
    >>> list(m), round(m["tau"].phase_margin, 1)
    (['tau'], 103.7)
    """
    if at is None:
        structure = closed_loop(plant, controller, actuator=actuator).structure
        at = [u for u, _, _ in structure.commands]
    elif isinstance(at, str):
        at = [at]
    return {signal: margins(loop_transfer(plant, controller, psi_d, signal, params, d=d,
                                          actuator=actuator, operating_point=operating_point))
            for signal in at}
