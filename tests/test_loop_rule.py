"""The rule of a loop of many blocks (closed_loop): what drives what, and each error of it."""

import control as ct
import numpy as np
import pytest

from auv_control import (
    Block,
    block_of,
    closed_loop,
    rudder_actuator,
    simulate,
    smc_controller,
    steering_plant,
)


def _static(name, inputs, outputs, gain=1.0, params=None):
    """A static block y_j = gain * sum(u)."""
    return Block(name, inputs=inputs, outputs=outputs, params=params or {},
                 output=lambda t, x, u, p: [gain * sum(u)] * len(outputs))


def _lag(name, inputs, outputs):
    return Block(name, inputs=inputs, outputs=outputs, states=outputs,
                 update=lambda t, x, u, p: [u[0] - x[0]])


def test_single_command_rule_is_the_special_case():
    loop = closed_loop(steering_plant(), smc_controller())
    assert loop.input_labels == ["psi_d", "d"]
    assert loop.output_labels == ["psi", "r", "v", "tau", "s", "e1"]
    assert loop.structure.commands == (("tau", "smc.tau", None),)
    assert loop.structure.command == "tau" and loop.structure.command_source == "smc.tau"


def test_guidance_in_front_feeds_the_heading_controller():
    # The guidance turns a course into the heading the SMC reads: psi_d = chi_d + bias.
    guide = Block("guide", inputs=["chi_d"], outputs=["psi_d"], params={"bias": 0.1},
                  output=lambda t, x, u, p: [u[0] + p["bias"]])
    loop = closed_loop(steering_plant(), [guide, smc_controller()])
    assert loop.input_labels == ["chi_d", "d"]
    assert ["smc.psi_d", "guide.psi_d"] in loop.structure.connections
    times = np.linspace(0.0, 10.0, 11)
    with_guide = simulate(loop, times, inputs={"chi_d": 0.4})
    alone = simulate(closed_loop(steering_plant(), smc_controller()), times, psi_d=0.5)
    np.testing.assert_allclose(with_guide.outputs["psi"], alone.outputs["psi"], atol=1e-9)


def test_several_commands_through_several_actuators():
    # A plant with two commands, each behind its own fin: y1' = a - y1, y2' = b - y2.
    plant = Block("p", inputs=["a", "b", "d"], outputs=["y1", "y2"], states=["y1", "y2"],
                  update=lambda t, x, u, p: [u[0] - x[0] + u[2], u[1] - x[1]])
    c1 = _static("c1", ["y1_d", "y1"], ["a"])  # drives actuator 'fa' by its output's name
    c2 = _static("c2", ["y2"], ["b_c"])  # drives actuator 'fb' by its command's name
    fa = rudder_actuator(name="fa", input="a_c", output="a")
    fb = rudder_actuator(name="fb", input="b_c", output="b")
    loop = closed_loop(plant, [c1, c2], actuators=[fa, fb])
    assert loop.structure.commands == (("a", "c1.a", "fa.a_c"), ("b", "c2.b_c", "fb.b_c"))
    assert loop.input_labels == ["y1_d", "d"]
    assert loop.output_labels == ["y2", "y1", "a", "b", "a_c", "b_c"]
    assert loop.state_labels == ["p_y1", "p_y2", "fa_a", "fb_b"]
    # The composed block (the batch engine's loop) is the same system.
    x, u = np.array([0.1, -0.2, 0.03, -0.04]), np.array([0.5, 0.2])
    p = dict(loop.block.params)
    np.testing.assert_allclose(loop.dynamics(0.0, x, u), loop.block.update(0.0, x, u, p),
                               rtol=1e-15)
    np.testing.assert_allclose(loop.output(0.0, x, u), loop.block.output(0.0, x, u, p),
                               rtol=1e-15)


def test_a_free_input_read_by_two_parts_is_one_loop_input():
    plant = Block("p", inputs=["a", "w"], outputs=["y"], states=["y"],
                  update=lambda t, x, u, p: [u[0] + u[1] - x[0]])
    ctrl = _static("c", ["y", "w"], ["a"], gain=-1.0)  # reads the plant's input w too
    loop = closed_loop(plant, ctrl)
    assert loop.input_labels == ["w"]
    assert loop.structure.inplist == [["c.w", "p.w"]]
    # y' = -(y + w) + w - y = -2 y: the input w cancels.
    assert loop.dynamics(0.0, [1.0], [3.0])[0] == pytest.approx(-2.0)
    assert loop.block.update(0.0, np.array([1.0]), [3.0], {})[0] == pytest.approx(-2.0)


def test_a_user_lqr_on_a_block_plant_needs_no_interconnect():
    # A Block where a system goes: the plant and the controller as Blocks, not nlsys.
    plant = block_of(steering_plant())
    K = np.array([1.0, 20.0, 30.0])
    lqr = Block("lqr", inputs=["psi_d", "v", "r", "psi"], outputs=["tau"],
                output=lambda t, x, u, p: [-(K[0] * u[1] + K[1] * u[2] + K[2] * (u[3] - u[0]))])
    loop = closed_loop(plant, lqr)
    lin = ct.linearize(loop, np.zeros(3), np.zeros(2))
    A = ct.linearize(steering_plant(), np.zeros(3), np.zeros(2))
    expected = A.A - A.B[:, :1] @ K[None, :]
    np.testing.assert_allclose(lin.A, expected, rtol=1e-6, atol=1e-9)


@pytest.mark.parametrize(
    ("build", "error", "match"),
    [
        (lambda: closed_loop(steering_plant(), []), ValueError, "controllers is empty"),
        (lambda: closed_loop(steering_plant(), [smc_controller(), "pid"]), TypeError,
         r"controllers\[1\] must be a python-control IO system or a Block, got str"),
        (lambda: closed_loop(steering_plant(), smc_controller(), actuator=rudder_actuator(),
                             actuators=[rudder_actuator()]),
         ValueError, "give actuators or actuator, not both"),
        (lambda: closed_loop(steering_plant(), [smc_controller(), smc_controller()]),
         ValueError, "controller and controller share the name 'smc'"),
        # Two actuators on one plant input.
        (lambda: closed_loop(steering_plant(), _static("c", ["psi"], ["tau_c"]), actuators=[
            rudder_actuator(name="f1", input="tau_c", output="tau"),
            rudder_actuator(name="f2", input="tau_k", output="tau")]),
         ValueError, r"plant input auv.tau is driven twice, by actuators 'f1' and 'f2'"),
        (lambda: closed_loop(steering_plant(), _static("c", ["psi"], ["tau"]),
                             actuator=rudder_actuator(input="delta_c", output="delta")),
         ValueError, r"actuator 'rudder' must have one input \(the command\) and one output "
                     r"that is an input of plant 'auv'"),
        # Two controllers drive the same plant input.
        (lambda: closed_loop(steering_plant(), [_static("c1", ["psi"], ["tau"]),
                                                _static("c2", ["r"], ["tau"])]),
         ValueError, r"signal auv.tau is driven twice, by c1.tau and c2.tau"),
        # A controller's output named like a plant output that another controller reads.
        (lambda: closed_loop(steering_plant(), [_static("est", ["r"], ["psi"]),
                                                _static("c", ["psi"], ["tau"])]),
         ValueError, r"signal c.psi is driven twice, by est.psi and auv.psi"),
        (lambda: closed_loop(steering_plant(), [_static("c", ["psi"], ["tau", "thrust_c"])]),
         ValueError, r"command c.thrust_c drives nothing: no plant input 'thrust'"),
        (lambda: closed_loop(steering_plant(), [_static("c", ["psi"], ["tau"]),
                                                _static("log", ["psi"], ["note"])]),
         ValueError, r"controller 'log' drives nothing: none of its outputs \('note'\)"),
        (lambda: closed_loop(steering_plant(), [_static("c1", ["psi"], ["x1"]),
                                                _static("c2", ["x1"], ["x2"])]),
         ValueError, r"no controller drives plant 'auv': none of the controllers 'c1', 'c2' "
                     r"has the output\(s\) 'tau' \(or 'tau_c'\) or 'd' \(or 'd_c'\)"),
        # Guidance and autopilot that read each other's outputs with no state between.
        (lambda: closed_loop(steering_plant(), [_static("g", ["tau"], ["psi_d"]),
                                                _static("c", ["psi_d", "psi"], ["tau"])]),
         ValueError, r"algebraic loop: (g -> c -> g|c -> g -> c)"),
        (lambda: closed_loop(steering_plant(), [_static("g", ["psi"], ["k"], params={"N_r": 1})]
                             + [_static("c", ["k"], ["tau"])]),
         ValueError, "plant and controller both have the parameter 'N_r'"),
    ],
)
def test_rule_rejections(build, error, match):
    with pytest.raises(error, match=match):
        build()


def test_a_state_between_two_controllers_is_no_algebraic_loop():
    # The same two controllers as the rejected pair, with a lag in the guidance.
    loop = closed_loop(steering_plant(), [_lag("g", ["tau"], ["psi_d"]),
                                          _static("c", ["psi_d", "psi"], ["tau"], gain=-1.0)])
    assert loop.state_labels[-1] == "g_psi_d"


def test_a_controller_reading_an_actuated_input_measures_the_actuator_not_the_command():
    # The SMC's 'tau' commands the lag (the actuated plant input's name is the lag's
    # output); a second controller that reads 'tau' (an anti-windup, say) gets what the
    # lag delivers, as the loop's output 'tau' is, not the command 'tau_c'.
    lag = _lag("lag", ["tau_c"], ["tau"])
    watch = _lag("watch", ["tau", "psi"], ["psi_d"])
    loop = closed_loop(steering_plant(), [watch, smc_controller()], actuator=lag)
    assert ["watch.tau", "lag.tau"] in loop.structure.connections
    assert ["lag.tau_c", "smc.tau"] in loop.structure.connections
    assert loop.output_labels[3:6] == ["tau", "psi_d", "tau_c"]


def test_no_command_names_what_an_actuated_input_takes():
    lag = rudder_actuator(name="lag", input="tau_k", output="tau")
    with pytest.raises(ValueError, match=r"lacks the output\(s\) 'd' \(or 'd_c'\) or 'tau' "
                                         r"\(or 'tau_c', 'tau_k', for actuator 'lag'\)"):
        closed_loop(steering_plant(), _static("c", ["psi"], ["x"]), actuator=lag)
