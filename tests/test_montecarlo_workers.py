"""Monte Carlo on worker processes: a user's lambdas and closures, the finned REMUS loop.

:func:`monte_carlo` turns the systems into their blocks and ships each chunk
to the workers as cloudpickle bytes, so that what the standard pickle
refuses (a user's lambda, the closures of the package's factories) reaches
them. The study is deterministic: any workers give the serial run's numbers
exactly. The dask tests (``-k dask``) start a cluster of worker processes.
"""

import pickle

import numpy as np
import pytest

from auv_control import (
    Block,
    RemusParameters,
    block_of,
    compile_loop,
    design_sliding_gains,
    monte_carlo,
    remus_steering_plant,
    rudder_actuator,
    smc_controller,
)
from auv_control.simulation import kernel as _kernel
from auv_control.simulation.batch import batch_loop


def _user_blocks():
    """A PD heading controller (a lambda) and a moment lag (a local function)."""
    def lag(t, x, u, p):
        return [(u[0] - x[0]) / p["T_lag"]]

    pd = Block("pd", inputs=["psi_d", "r", "psi"], outputs=["tau"],
               output=lambda t, x, u, p: [-p["kp"] * (u[2] - u[0]) - p["kd"] * u[1]],
               params={"kp": 120.0, "kd": 5.0})
    return {"controller": pd,
            "actuator": Block("lag", inputs=["tau_c"], outputs=["tau"], states=["tau"],
                              update=lag, params={"T_lag": 0.05})}


def _finned_blocks():
    """The REMUS 100 at 1.5 m/s, its rudder and the finned SMC: python-control systems."""
    gains = design_sliding_gains(u0=1.5, box=0.1, a1=0.5)
    smc = smc_controller(RemusParameters.prestero(), a1=0.5, beta=gains.beta, eps=gains.eps,
                         u0=1.5)
    return {"plant": remus_steering_plant(), "actuator": rudder_actuator(), "controller": smc}


#: Six runs in three chunks of two, short horizons: each study takes well under a second.
STUDIES = {
    "user": (_user_blocks, {"duration": 6.0, "tail": 2.0}),
    "finned": (_finned_blocks, {"duration": 12.0, "tail": 2.0,
                                "scenario": {"x0": (0.0, 0.0, 0.1)}}),
}
CASES = [("user", "numpy"), ("finned", "numpy"), ("finned", "compiled")]


def _study(case, **kwargs):
    name, engine = case
    blocks, settings = STUDIES[name]
    return monte_carlo(6, seed=4, chunk_size=2, engine=engine, **blocks(), **settings,
                       **kwargs)


@pytest.fixture(scope="module")
def serial():
    """The serial runs of every case, each of which converges: the reference."""
    runs = {case: _study(case) for case in CASES}
    for mc in runs.values():
        assert mc.summary["fraction_converged"] == 1.0
        assert np.all(np.isfinite(mc.metrics["settling_time"]))
    return runs


def _assert_identical(a, b):
    np.testing.assert_array_equal(a.factors, b.factors)
    for name in ("params", "metrics"):
        first, second = getattr(a, name), getattr(b, name)
        assert list(first) == list(second)
        for key in first:
            np.testing.assert_array_equal(first[key], second[key])
    for name in ("final_error", "converged", "diverged", "psi"):
        np.testing.assert_array_equal(getattr(a, name), getattr(b, name))
    for key in ("time", "min", "max", "mean", "std"):
        np.testing.assert_array_equal(a.envelope[key], b.envelope[key])
    for p, values in a.envelope["percentiles"].items():
        np.testing.assert_array_equal(values, b.envelope["percentiles"][p])
    assert repr(a.summary) == repr(b.summary)
    assert a.settings == b.settings


def test_the_standard_pickle_refuses_what_the_workers_get():
    # What makes these tests worth running: a lambda, and python-control's systems
    # (and so the package's factories), cannot travel with the standard pickle.
    with pytest.raises((pickle.PicklingError, AttributeError), match="pickle"):
        pickle.dumps(_user_blocks()["controller"])
    with pytest.raises((pickle.PicklingError, AttributeError), match="pickle"):
        pickle.dumps(_finned_blocks()["controller"])


@pytest.mark.parametrize("case", CASES, ids="-".join)
def test_workers_give_the_serial_results(serial, case):
    mc = _study(case, workers=2)
    assert mc.settings["controller"] == block_of(STUDIES[case[0]][0]()["controller"]).name
    _assert_identical(mc, serial[case])


@pytest.fixture(scope="module")
def dask_client():
    """A dask cluster of two worker processes (spawned: they share no memory with this one)."""
    distributed = pytest.importorskip(
        "distributed", reason="dask.distributed is not installed: pip install "
        "'auv_control[distributed]' (CI does, and runs these tests with -k dask)")
    with distributed.Client(n_workers=2, threads_per_worker=1, processes=True,
                            dashboard_address=None) as client:
        yield client


@pytest.mark.parametrize("case", CASES, ids="-".join)
def test_dask_worker_processes_give_the_serial_results(serial, dask_client, case):
    mc = _study(case, executor=dask_client.get_executor())
    _assert_identical(mc, serial[case])


def test_dask_workers_load_the_kernel_compiled_here(dask_client):
    # The calling process compiles the loop; a worker process traces the blocks it
    # receives to the same code, so it loads that kernel from the disk cache.
    blocks = _finned_blocks()
    here = compile_loop(batch_loop(blocks["plant"], blocks["controller"],
                                   blocks["actuator"])[0]).path
    _study(("finned", "compiled"), executor=dask_client.get_executor())
    loaded = dask_client.run(lambda: [module.__file__ for module in _kernel._LOADED.values()])
    assert {path for paths in loaded.values() for path in paths} == {str(here)}
