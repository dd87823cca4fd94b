"""Blocks and composed loops pickle with the standard pickle (for process pools)."""

import pickle
import types

import numpy as np
import pytest

import auv_control as ac
from auv_control import Block, ModelRangeError, block_of, compose


def _lag_update(t, x, u, p):
    return [(u[0] - x[0]) / p["T"]]


def _lag_check(t, x, u, p):
    if np.any(np.abs(np.asarray(x[0])) > p["y_max"]):
        raise ModelRangeError("|y| is beyond y_max", t, {"y": x[0]})


def _p_output(t, x, u, p):
    # u = (y_d, y): a proportional law
    return [p["kp"] * (u[0] - u[1])]


def lag():
    return Block("lag", inputs=["u"], outputs=["y"], states=["y"], update=_lag_update,
                 params={"T": 0.5, "y_max": 10.0}, check=_lag_check)


def p_law():
    return Block("p", inputs=["y_d", "y"], outputs=["u"], output=_p_output, params={"kp": 3.0})


def _same_block(a, b):
    for key in ("name", "inputs", "outputs", "states", "feedthrough"):
        assert getattr(a, key) == getattr(b, key)
    assert dict(a.params) == dict(b.params)


def test_a_block_of_module_level_functions_round_trips():
    block = lag()
    copy = pickle.loads(pickle.dumps(block))
    _same_block(copy, block)
    assert copy.update is _lag_update and copy.check is _lag_check
    # rebuilt through the constructor: params read-only again
    assert isinstance(copy.params, types.MappingProxyType)
    with pytest.raises(TypeError, match="does not support item assignment"):
        copy.params["T"] = 1.0
    # (u - y) / T = (1 - 0.25) / 0.5
    assert copy.update(0.0, [0.25], [1.0], dict(copy.params)) == [1.5]
    with pytest.raises(ModelRangeError, match=r"\|y\| is beyond y_max \(at t = 1 s\)"):
        copy.nlsys().dynamics(1.0, [11.0], [0.0])


def test_the_package_plants_pickle():
    for system in (ac.steering_plant(), ac.remus6dof_plant()):
        block = block_of(system)
        copy = pickle.loads(pickle.dumps(block))
        _same_block(copy, block)
        x = np.linspace(0.1, 0.2, len(block.states))
        u = [0.01] * len(block.inputs)
        np.testing.assert_array_equal(copy.update(0.0, x, u, dict(copy.params)),
                                      block.update(0.0, x, u, dict(block.params)))


def test_a_composed_loop_round_trips_with_its_check():
    loop = compose([lag(), p_law()], inplist=["y_d"], outlist=["lag.y", "p.u"],
                   outputs=["y", "command"], name="servo")
    copy = pickle.loads(pickle.dumps(loop))
    _same_block(copy, loop)
    assert repr(copy.update) == "<update of compose 'servo'>"
    # y' = (kp (y_d - y) - y) / T = (3 (1 - 0.2) - 0.2) / 0.5, and the command 3 (1 - 0.2)
    params = dict(copy.params)
    np.testing.assert_allclose(copy.update(0.0, np.array([0.2]), [1.0], params), [4.4],
                               rtol=1e-15)
    np.testing.assert_allclose(copy.output(0.0, np.array([0.2]), [1.0], params), [0.2, 2.4],
                               rtol=1e-15)
    with pytest.raises(ModelRangeError, match=r"\|y\| is beyond y_max"):
        copy.check(0.0, np.array([[0.0, -12.0]]), [np.zeros(2)], params)


def test_changed_and_nested_composites_round_trip():
    # with_params, a new name (block_of of an nlsys), and a composite inside a composite
    loop = compose([lag(), p_law()], inplist=["y_d"], name="servo")
    tuned = block_of(loop.with_params({"kp": 5.0}).nlsys(name="tuned"))
    copy = pickle.loads(pickle.dumps(tuned))
    assert copy.name == "tuned" and copy.params["kp"] == 5.0
    _same_block(copy, tuned)
    feed = Block("ref", inputs=[], outputs=["y_d"], states=["y_d"],
                 update=_lag_update_zero, params={})
    outer = compose([feed, loop], name="outer")
    copy = pickle.loads(pickle.dumps(outer))
    _same_block(copy, outer)
    x, params = np.array([1.0, 0.2]), dict(copy.params)
    np.testing.assert_array_equal(copy.update(0.0, x, [], params),
                                  outer.update(0.0, x, [], dict(outer.params)))


def _lag_update_zero(t, x, u, p):
    return [0.0 * x[0]]


def test_a_block_of_lambdas_is_refused_by_pickle():
    block = Block("k", ["e"], ["u"], output=lambda t, x, u, p: [u[0]])
    with pytest.raises((pickle.PicklingError, AttributeError), match="lambda"):
        pickle.dumps(block)


def test_a_model_range_error_keeps_its_time_and_state_through_pickle():
    err = ModelRangeError("pitch |theta| = 86.0° is beyond 85°", 2.5, {"theta": 1.5})
    copy = pickle.loads(pickle.dumps(err))
    assert str(copy) == "pitch |theta| = 86.0° is beyond 85° (at t = 2.5 s)"
    assert (copy.reason, copy.time, copy.state) == (err.reason, 2.5, {"theta": 1.5})
