"""The batch engine fails loudly, as simulate does: a diverged run is an error naming it."""

import numpy as np
import pytest

from auv_control import (
    SimulationError,
    SteeringParameters,
    simulate_batch,
    simulate_sampled_batch,
    smc_controller,
    steering_plant,
)

P = SteeringParameters.paper()


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_an_unstable_run_is_named_not_returned(engine):
    # N_r = +500 makes the yaw mode unstable, r' ~ (500 - 40 kg m^2/s ...) r / 8.35: the
    # solver still "succeeds" with finite numbers of no meaning; the bound catches run 1.
    n_r = np.array([P.N_r, 500.0, P.N_r])
    with pytest.raises(SimulationError, match=r"run 1 diverged .* beyond 1e\+06"):
        simulate_batch(np.linspace(0.0, 20.0, 201), {"N_r": n_r}, x0=[0, 0, 1.0], engine=engine)


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_a_disturbance_beyond_the_switching_authority_diverges(engine):
    # |d| = 1e4 N m >> beta (I_z - N_rdot) = 167 N m: no sliding, the yaw rate runs away.
    with pytest.raises(SimulationError, match="run 0 diverged"):
        simulate_batch(np.linspace(0.0, 20.0, 201), x0=[0, 0, 1.0], d=1e4, engine=engine)


@pytest.mark.parametrize("engine", ["numpy", "compiled"])
def test_the_bound_is_the_callers(engine):
    # psi starts at 2 rad: a bound of 1 rad calls even the first point a divergence,
    # and the error carries the state where it happened.
    with pytest.raises(SimulationError, match="run 0 diverged") as info:
        simulate_batch([0.0, 0.1], x0=[0, 0, 2.0], limit=1.0, engine=engine)
    assert info.value.state["psi"] == 2.0
    with pytest.raises(ValueError, match="limit must be > 0"):
        simulate_batch([0.0, 0.1], limit=0.0)


def test_a_sampled_batch_diverging_before_its_first_output_time_is_a_simulation_error():
    # Outputs at 0 and 30 s only: the run diverges (one sample of delay at 0.3 s) between
    # them, where solve_ivp's y is an empty list; the error still names where it failed.
    with pytest.raises(SimulationError, match="failed between 7.5 and 7.8 s"):
        simulate_sampled_batch(steering_plant(), smc_controller(),
                                  np.linspace(0.0, 30.0, 2), period=0.3, delay=1,
                                  x0=[0, 0, 1.0], params={"eps": np.array([0.5])},
                                  engine="numpy")
