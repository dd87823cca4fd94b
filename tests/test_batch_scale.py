"""simulate_batch in chunks, keeping only what is asked for: the same numbers, less memory."""

import numpy as np
import pytest

from auv_control import SimulationError, SteeringParameters, simulate_batch

P = SteeringParameters.paper()
T = np.linspace(0.0, 6.0, 61)
N_R = P.N_r * np.linspace(0.8, 1.2, 7)  # seven plants, yaw damping +-20 %


def test_kept_outputs_and_states_are_exactly_those_of_a_full_run():
    # Same chunking, so the same solves: keeping less must not change a bit.
    full = simulate_batch(T, {"N_r": N_R}, controller="ismc", x0=[0, 0, 1.0], chunk=3)
    kept = simulate_batch(T, {"N_r": N_R}, controller="ismc", x0=[0, 0, 1.0], chunk=3,
                          keep=("tau", "z", "psi"))
    assert kept.output_labels == ("psi", "tau")  # the loop's order
    np.testing.assert_array_equal(kept.psi, full.psi)
    np.testing.assert_array_equal(kept.tau, full.tau)
    # z, the ISMC's integral, is no output: kept as the one row of states.
    assert kept.state_labels == ("z",)
    np.testing.assert_array_equal(kept.states, full.states[:, [3]])
    assert kept.dropped == ("r", "v", "s", "e1")
    assert kept.n_runs == 7 and kept.nfev == full.nfev
    with pytest.raises(AttributeError, match="'r' was not kept: simulate_batch kept 'psi', 'tau'"):
        kept.r  # noqa: B018
    resp = kept.to_response(runs=[0, 6])
    assert resp.outputs.shape == (2, 2, T.size) and resp.state_labels == ["z"]


NUMPY = {"engine": "numpy"}  # one solve_ivp per chunk, its runs sharing the steps


def test_a_chunk_is_one_solve_with_the_tolerance_of_its_own_size():
    # linspace(0, 7, 4) rounded: chunks of runs 0-1, 2-4, 5-6. 'per-run' divides the
    # tolerances by sqrt of the chunk's size, so each chunk is exactly the batch of its runs.
    chunked = simulate_batch(T, {"N_r": N_R}, x0=[0, 0, 1.0], chunk=3, **NUMPY)
    for first, stop in ((0, 2), (2, 5), (5, 7)):
        alone = simulate_batch(T, {"N_r": N_R[first:stop]}, x0=[0, 0, 1.0], **NUMPY)
        np.testing.assert_array_equal(chunked.states[first:stop], alone.states)
        np.testing.assert_array_equal(chunked.tau[first:stop], alone.tau)
    # A batch no larger than its chunk is one solve, as without chunks.
    whole = simulate_batch(T, {"N_r": N_R}, x0=[0, 0, 1.0], **NUMPY)
    np.testing.assert_array_equal(simulate_batch(T, {"N_r": N_R}, x0=[0, 0, 1.0], chunk=7,
                                                 **NUMPY).states, whole.states)
    # An output that is a state stays a view of states, chunked or not.
    assert np.shares_memory(chunked.psi, chunked.states)
    np.testing.assert_array_equal(chunked.psi, chunked.states[:, 2])


def test_chunked_and_unchunked_agree_to_the_solver_tolerance():
    # Each run meets rtol = 1e-7, atol = 1e-9 per step in either solve; over 6 s the
    # global errors stay well below 1e-6 rad (and 1e-4 N m for tau, ~200 N m at t = 0).
    whole = simulate_batch(T, {"N_r": N_R}, x0=[0, 0, 1.0], d_amplitude=2.0, **NUMPY)
    for chunk in (1, 3):
        part = simulate_batch(T, {"N_r": N_R}, x0=[0, 0, 1.0], d_amplitude=2.0, chunk=chunk,
                              keep=("psi", "tau"), **NUMPY)
        np.testing.assert_allclose(part.psi, whole.psi, rtol=0, atol=1e-6)
        np.testing.assert_allclose(part.tau, whole.tau, rtol=0, atol=1e-4)


def test_the_compiled_engine_does_not_depend_on_the_chunks():
    # Every run has its own steps there: a chunked batch is the unchunked one, bit for bit,
    # with per-run references and cosine disturbances sliced into the chunks.
    pytest.importorskip("numba")
    kwargs = {"x0": [0, 0, 1.0], "psi_d": np.linspace(-0.5, 0.5, 7),
              "d_amplitude": np.linspace(0.0, 3.0, 7), "engine": "compiled"}
    whole = simulate_batch(T, {"N_r": N_R}, **kwargs)
    part = simulate_batch(T, {"N_r": N_R}, chunk=3, keep=("psi", "tau"), **kwargs)
    assert part.engine == "compiled" and part.nfev == whole.nfev
    np.testing.assert_array_equal(part.psi, whole.psi)
    np.testing.assert_array_equal(part.tau, whole.tau)


def test_per_run_inputs_follow_their_runs_into_the_chunks():
    # Per-run reference, cosine disturbance and a callable d(t) of shape (N,): run i of a
    # chunked batch is run i of the batch, so it equals run i simulated in a chunk of one.
    psi_d = np.linspace(-0.5, 0.5, 7)
    amplitude = np.linspace(0.0, 3.0, 7)
    kwargs = {"x0": [0, 0, 1.0], "psi_d": psi_d, "d_amplitude": amplitude,
              "d": lambda t: 0.1 * np.arange(7.0) * t}
    chunked = simulate_batch(T[:31], {"N_r": N_R}, chunk=1, keep=("psi",), **kwargs)
    for i in (0, 3, 6):
        alone = simulate_batch(T[:31], {"N_r": N_R[i]}, x0=[0, 0, 1.0], psi_d=psi_d[i],
                               d_amplitude=amplitude[i], d=lambda t, i=i: 0.1 * i * t)
        np.testing.assert_array_equal(chunked.psi[i], alone.psi[0])


@pytest.mark.parametrize("engine", ["numpy", "auto", "sampled"])
def test_a_diverging_run_is_named_by_its_index_in_the_batch(engine):
    # Run 4 starts at psi = 2 rad beyond the bound of 1; the others rest at 0 (tau = 0).
    x0 = np.zeros((7, 3))
    x0[4, 2] = 2.0
    how = {"period": 0.05} if engine == "sampled" else {"engine": engine}
    with pytest.raises(SimulationError, match=r"\brun 4\b") as info:
        simulate_batch(T[:11], x0=x0, limit=1.0, chunk=2, **how)
    assert "run 0" not in str(info.value)


def test_sampled_batch_in_chunks_keeps_its_rows():
    full = simulate_batch(T[:31], {"N_r": N_R[:3]}, x0=[0, 0, 1.0], period=0.05)
    part = simulate_batch(T[:31], {"N_r": N_R[:3]}, x0=[0, 0, 1.0], period=0.05, chunk=1,
                          keep=("tau",))
    alone = simulate_batch(T[:31], {"N_r": N_R[2]}, x0=[0, 0, 1.0], period=0.05)
    np.testing.assert_array_equal(part.tau[2], alone.tau[0])
    np.testing.assert_allclose(part.tau, full.tau, rtol=0, atol=1e-4)


@pytest.mark.parametrize(("kwargs", "error", "match"), [
    ({"keep": ("psi", "heading")}, ValueError,
     r"keep has unknown name 'heading'.*accepted: .*psi.*tau"),
    ({"keep": [1]}, TypeError, "keep must be a sequence of names"),
    ({"keep": 3}, TypeError, "keep must be a sequence of names"),
    ({"chunk": 0}, ValueError, "chunk must be >= 1, got 0"),
    ({"chunk": 2.5}, TypeError, "chunk must be an int, got 2.5"),
])
def test_rejections(kwargs, error, match):
    with pytest.raises(error, match=match):
        simulate_batch([0.0, 0.1], **kwargs)


def test_keep_takes_one_name_as_a_string():
    res = simulate_batch([0.0, 0.1], x0=[0, 0, 1.0], keep="tau")
    assert res.output_labels == ("tau",) and res.states.shape == (1, 0, 2)
