"""The result of a batch of runs (private): :class:`BatchResult`, and its sampled kind.

:func:`simulate_batch` returns a :class:`BatchResult`; :func:`simulate_sampled_batch`
returns a :class:`SampledBatchResult`, the same result with what a sampled loop adds
(the samples, the commands at them, the period and the delay). The public modules
``batch`` and ``sampled_batch`` export them; both import this module, and neither
imports the other's result.
"""

import dataclasses
from collections.abc import Mapping

import control as ct
import numpy as np

__all__: list[str] = []


@dataclasses.dataclass(frozen=True, eq=False)
class BatchResult:
    """Time responses of a batch of closed loops, from :func:`simulate_batch`.

    Every output of the loop is also an attribute: ``res.psi``, ``res.tau``
    (each of shape ``(N, n_t)``).

    Parameters
    ----------
    time : ndarray, shape (n_t,)
        Output times [s].
    states : ndarray, shape (N, nx, n_t)
        States of each run, named by `state_labels` (for the paper's plant
        ``v`` [m/s], ``r`` [rad/s], ``psi`` [rad], and for the ISMC ``z``
        [rad·s], the integral of ``e1``); only the kept ones when
        :func:`simulate_batch` was given `keep` (possibly none: shape
        ``(N, 0, n_t)``).
    outputs : Mapping of str to ndarray, shape (N, n_t)
        The loop's outputs by name, as :func:`closed_loop` names them: for the
        paper's plant and the SMC ``psi`` [rad], ``r`` [rad/s], ``v`` [m/s],
        ``tau`` [N·m], ``s`` [rad/s], ``e1`` [rad].
    state_labels : tuple of str
        Names of the states along axis 1 of `states`: the blocks' own names
        (``'v'``, ``'r'``, ``'psi'``, ``'z'``), prefixed with the block's
        name (``'auv_v'``) only where two blocks share one.
    controller : str
        ``'smc'``, ``'ismc'``, or the name of the controller block.
    nfev : int
        Right-hand-side evaluations: with the numpy engine, summed over the
        solves of the chunks (each covers the runs of its chunk); with the
        compiled engine, the most any one run needed.
    engine : {'numpy', 'compiled'}, optional
        The engine that integrated the batch (default ``'numpy'``).
    dropped : tuple of str, optional
        The loop's outputs that `simulate_batch` did not keep (its `keep`
        argument); reading one raises AttributeError saying so. Default ().

    Attributes
    ----------
    n_runs : int
        Number of runs ``N``.
    output_labels : tuple of str
        Names of the outputs.

    See Also
    --------
    SampledBatchResult : the result of a batch of sampled loops, a BatchResult.

    Examples
    --------
    >>> from auv_control import simulate_batch
    >>> res = simulate_batch([0.0, 1.0], x0=[[0, 0, 1.0], [0, 0, -1.0]])
    >>> res.n_runs, res.states.shape, res.psi.shape
    (2, (2, 3, 2), (2, 2))
    >>> res.output_labels
    ('psi', 'r', 'v', 'tau', 's', 'e1')

    Keeping only some outputs:

    >>> res = simulate_batch([0.0, 1.0], x0=[[0, 0, 1.0], [0, 0, -1.0]], keep=("psi", "tau"))
    >>> res.output_labels, res.states.shape, res.dropped
    (('psi', 'tau'), (2, 0, 2), ('r', 'v', 's', 'e1'))
    """

    time: np.ndarray
    states: np.ndarray
    outputs: Mapping
    state_labels: tuple
    controller: str
    nfev: int
    engine: str = "numpy"
    dropped: tuple = ()

    def __getattr__(self, name):
        outputs = self.__dict__.get("outputs")
        if outputs is not None and name in outputs:
            return outputs[name]
        if name in self.__dict__.get("dropped", ()):
            raise AttributeError(
                f"the output {name!r} was not kept: simulate_batch kept "
                f"{', '.join(map(repr, outputs)) or 'no output'} (its keep argument)"
            )
        raise AttributeError(f"{type(self).__name__} has no attribute or output {name!r}")

    @property
    def n_runs(self):
        """Number of runs ``N`` in the batch."""
        return self.states.shape[0]

    @property
    def output_labels(self):
        """Names of the outputs, in the loop's order."""
        return tuple(self.outputs)

    def to_response(self, runs=None):
        """The batch as a python-control ``TimeResponseData``, one trace per run.

        Parameters
        ----------
        runs : int or sequence of int, optional
            Which runs (default all).

        Returns
        -------
        control.TimeResponseData
            Outputs and states of shape ``(n, n_runs, n_t)`` with their names;
            ``.plot()`` draws them and ``.to_pandas()`` makes a table (with
            pandas installed), as for any python-control response.

        Raises
        ------
        TypeError
            If `runs` is not an int or a sequence of int.
        IndexError
            If a run index is out of range.

        Examples
        --------
        >>> from auv_control import simulate_batch
        >>> res = simulate_batch([0.0, 0.5, 1.0], x0=[[0, 0, 1.0], [0, 0, -1.0]])
        >>> resp = res.to_response()
        >>> resp.outputs.shape, resp.output_labels[:3], resp.ntraces
        ((6, 2, 3), ['psi', 'r', 'v'], 2)
        """
        if runs is None:
            index = np.arange(self.n_runs)
        else:
            index = np.atleast_1d(np.asarray(runs))
            if index.dtype.kind not in "iu" or index.ndim != 1:
                raise TypeError(f"runs must be an int or a sequence of int, got {runs!r}")
            if np.any((index < -self.n_runs) | (index >= self.n_runs)):
                raise IndexError(f"runs {runs!r} out of range for {self.n_runs} runs")
        outputs = np.stack([self.outputs[k][index] for k in self.outputs])
        return ct.TimeResponseData(
            self.time, outputs, self.states[index].transpose(1, 0, 2),
            output_labels=list(self.outputs), state_labels=list(self.state_labels),
            trace_labels=[f"run {i}" for i in index], multi_trace=True, issiso=False,
            title=f"Batch of {len(index)} run(s), {self.controller}",
        )

    def plot(self, runs=None, **kwargs):
        """Plot the outputs of some runs with python-control, one line per run.

        Parameters
        ----------
        runs : int or sequence of int, optional
            Which runs (default all), as :meth:`to_response`.
        **kwargs
            Passed to ``control.TimeResponseData.plot`` (python-control's
            ``time_response_plot``): ``title``, ``plot_inputs``, ... The
            runs share each output's axes (``overlay_traces=True``) unless
            you give ``overlay_traces=False`` (one column per run).

        Returns
        -------
        control.ControlPlot
            python-control's plot: ``.figure``, ``.axes`` (one row per
            output, labelled with its name), ``.lines``.

        Raises
        ------
        TypeError
            If `runs` is not an int or a sequence of int.
        IndexError
            If a run index is out of range.

        Examples
        --------
        >>> from auv_control import simulate_batch
        >>> res = simulate_batch(2.0, x0=[[0, 0, 1.0], [0, 0, -1.0]], keep=("psi", "tau"))
        >>> cplt = res.plot()
        >>> [ax.get_ylabel() for ax in cplt.axes[:, 0]], len(cplt.lines[0, 0])
        (['psi', 'tau'], 2)
        """
        return self.to_response(runs).plot(**{"overlay_traces": True, **kwargs})


@dataclasses.dataclass(frozen=True, eq=False, kw_only=True)
class SampledBatchResult(BatchResult):
    """Time responses of a batch of sampled loops, from :func:`simulate_sampled_batch`.

    A :class:`BatchResult` (its outputs by name, ``res.psi``,
    :meth:`~BatchResult.to_response`, :meth:`~BatchResult.plot`) that also
    holds what only a sampled loop has: the sample instants, the
    controllers' outputs at them, the period and the delay.

    Parameters
    ----------
    time : ndarray, shape (n_t,)
        Output times [s].
    states : ndarray, shape (N, nx, n_t)
        The plant's and the actuators' states of each run, on `time`.
    outputs : Mapping of str to ndarray, shape (N, n_t)
        The loop's outputs by name, on `time`, in the order and with the
        names of :func:`closed_loop` and :func:`simulate_sampled`: the plant's
        first, the actuators', then the controllers' held outputs.
    state_labels : tuple of str
        Names of the states, ``'<block>_<state>'``.
    controller : str
        The name of the (last) controller.
    nfev : int
        Right-hand-side evaluations of the plant side, summed over the
        solves of the sample intervals.
    engine : {'numpy'}, optional
        The engine: the sampled loop runs on numpy (default ``'numpy'``).
    dropped : tuple of str, optional
        Always () (every output is kept).
    sample_time : ndarray, shape (n_k,)
        The sample instants [s].
    commands : ndarray, shape (N, n_c, n_k)
        The controllers' outputs at the samples (held until the next one).
    command_labels : tuple of str
        Their names, the controllers' own (as ``samples.output_labels`` of
        :func:`simulate_sampled`).
    period : float
        Sampling period [s].
    delay : int
        Computation delay [samples] (its whole samples).
    delay_time : float
        Computation delay [s]: from a sample to the plant side.

    Notes
    -----
    The attributes and methods of :class:`BatchResult` (``n_runs``,
    ``output_labels``, one attribute per output, ``to_response``, ``plot``)
    hold as they are.

    A subclass, not optional fields of :class:`BatchResult`: a sampled batch
    always has its samples and a continuous one never has, so no field is
    None for one kind, and code that needs the samples asks for this type.

    Examples
    --------
    >>> from auv_control import simulate_sampled_batch, smc_controller, steering_plant
    >>> res = simulate_sampled_batch(steering_plant(), smc_controller(), 1.0, period=0.05,
    ...                              x0=[[0, 0, 1.0], [0, 0, -1.0]])
    >>> res.n_runs, res.states.shape, res.commands.shape
    (2, (2, 3, 101), (2, 3, 21))
    >>> res.psi.shape, res.output_labels
    ((2, 101), ('psi', 'r', 'v', 'tau', 's', 'e1'))
    """

    sample_time: np.ndarray
    commands: np.ndarray
    command_labels: tuple
    period: float
    delay: int
    delay_time: float
