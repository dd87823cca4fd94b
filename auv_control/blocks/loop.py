"""A loop of many blocks: a plant, its actuators and its controllers joined by signal name.

One rule decides every connection, for :func:`closed_loop` (through
``control.interconnect``) and for the batch engine (through :func:`compose`),
as ``interconnect`` matches names:

- a controller output named like a plant input ``u`` (or ``u_c``, a command)
  drives it; where an actuator's output is that plant input, the controller
  output named like the actuator's input, ``u`` or ``u_c`` drives the actuator
  instead;
- a controller output named like another controller's input feeds it (a
  guidance block's ``psi_d`` into the heading autopilot), except the name of
  an actuated plant input, which is the actuator's output;
- a controller input named like a plant output or an actuator's output is that
  measurement (what the actuator delivers, not the command);
- what nothing drives stays an input of the loop: references, disturbances,
  an ocean current; one loop input feeds every part that reads that name.

A signal driven twice, a controller that drives nothing, a ``*_c`` command
with no destination, no command to the plant at all, and outputs that depend
on each other with no state between them (an algebraic loop) are errors that
name the signal. The paper's loop (one controller, one command) is the
special case.
"""

import control as ct

from .._validation import check_name
from .compose import compose
from .loop_rule import as_parts, loop_structure
from .protocol import Block, block_of

__all__ = ["closed_loop"]

def closed_loop(plant, controllers, name="auv_loop", *, actuators=None, actuator=None):
    """Join a plant, its controllers and its actuators by signal name (``control.interconnect``).

    The rule of this module's docstring: a controller output named like a plant
    input (or its command ``<input>_c``) drives it, through the actuator whose
    output that input is; a controller output named like another controller's
    input feeds it; controller inputs named like plant outputs are
    measurements; what nothing drives becomes an input of the loop. Any
    system that follows the rule works, python-control systems written by
    hand included.

    Parameters
    ----------
    plant : control.NonlinearIOSystem or Block
        The plant, such as :func:`steering_plant` (inputs ``tau, d``, outputs
        ``v, r, psi``) or :func:`remus6dof_plant`.
    controllers : control.NonlinearIOSystem, Block, or sequence of them
        One controller, such as :func:`smc_controller`, or several: guidance
        first, then the autopilots (heading, depth, speed), each driving the
        plant inputs (or actuators) its outputs are named after.
    name : str, optional
        System name (default ``'auv_loop'``).
    actuators : system, Block, or sequence of them, optional
        Systems with one input (the command) and one output (the plant input
        it drives), placed between the controllers and the plant, such as
        :func:`rudder_actuator` or :func:`thrust_actuator`.
    actuator : system or Block, optional
        One actuator; the same as ``actuators=actuator`` (not both).

    Returns
    -------
    control.InterconnectedSystem
        Inputs: what nothing drives, the first controller's first such input
        (``psi_d`` [rad]) first, then the plant's (``d`` [N·m]), the
        actuators', the other controllers' (``r_d``, ``rdot_d``, ``z_d``,
        ...), one input per name. Outputs: the plant's outputs last first
        (``psi, r, v``), each actuator's output, then every controller's
        outputs in order (``tau, s, e1``); a controller output named like a
        plant or actuator output is renamed ``<name>_c`` (the command beside
        the actuator's output), one named like an earlier controller's
        output ``<controller>_<name>``. States: the
        plant's (``auv_v, auv_r, auv_psi``), the actuators', the
        controllers' (``ismc_z``), in the order given. Parameters: the union
        of theirs. When every part is a :class:`Block` or built from one, its
        attribute ``block`` is the same loop composed with :func:`compose`,
        for the batch engine; its attribute ``structure`` lists the
        connections, and ``structure.commands`` which controller output
        drives which plant input.

    Raises
    ------
    TypeError
        If a part is not a python-control IO system or a Block, or `name` is
        not a str.
    ValueError
        If two parts share a name or a parameter name, an actuator is not one
        command to one plant input, a signal is driven twice, a controller or
        a ``*_c`` command drives nothing, no controller drives the plant, or
        the parts form an algebraic loop (the messages name the signal).

    See Also
    --------
    steering_plant, smc_controller, ismc_controller, simulate, compose

    Examples
    --------
    >>> from auv_control import closed_loop, smc_controller, steering_plant
    >>> loop = closed_loop(steering_plant(), smc_controller())
    >>> loop.input_labels, loop.output_labels
    (['psi_d', 'd'], ['psi', 'r', 'v', 'tau', 's', 'e1'])

    A PID written by hand as a python-control system, reading only ``psi_d``,
    ``psi`` and ``r``:

    >>> import control as ct
    >>> pid = ct.nlsys(
    ...     lambda t, x, u, p: [u[1] - u[0]],
    ...     lambda t, x, u, p: [-p["kp"] * (u[1] - u[0]) - p["kd"] * u[2] - p["ki"] * x[0]],
    ...     inputs=["psi_d", "psi", "r"], outputs=["tau"], states=["xi"],
    ...     params={"kp": 60.0, "ki": 5.0, "kd": 30.0}, name="pid")
    >>> closed_loop(steering_plant(), pid).state_labels
    ['auv_v', 'auv_r', 'auv_psi', 'pid_xi']

    A first-order lag between the controller's moment and the plant's:

    >>> lag = ct.tf2ss(ct.tf([1], [0.1, 1]), inputs="tau_c", outputs="tau", name="lag")
    >>> loop = closed_loop(steering_plant(), smc_controller(), actuator=lag)
    >>> loop.nstates, loop.output_labels
    (4, ['psi', 'r', 'v', 'tau', 'tau_c', 's', 'e1'])

    A guidance block in front of the heading controller: it turns a course
    ``chi_d`` into the heading ``psi_d`` the SMC reads, so the loop's input is
    ``chi_d``:

    >>> from auv_control import Block
    >>> guide = Block("guide", inputs=["chi_d"], outputs=["psi_d"],
    ...               output=lambda t, x, u, p: [u[0]])
    >>> closed_loop(steering_plant(), [guide, smc_controller()]).input_labels
    ['chi_d', 'd']
    """
    if actuator is not None and actuators is not None:
        raise ValueError("give actuators or actuator, not both")
    if not isinstance(plant, (ct.InputOutputSystem, Block)):
        raise TypeError(
            f"plant must be a python-control IO system or a Block, got {type(plant).__name__}"
        )
    controllers = as_parts(controllers, "controllers", required=True)
    actuators = (as_parts(actuator, "actuator") if actuator is not None
                 else as_parts(actuators, "actuators"))
    check_name("name", name)
    structure = loop_structure(plant, controllers, actuators)
    systems = [s.nlsys() if isinstance(s, Block) else s for s in structure.systems]
    loop = ct.interconnect(
        systems,
        connections=structure.connections,
        inplist=structure.inplist,
        inputs=structure.inputs,
        outlist=structure.outlist,
        outputs=structure.outputs,
        name=name,
    )
    loop.structure = structure
    try:
        blocks = [block_of(s) for s in structure.systems]
    except TypeError:
        return loop
    loop.block = loop_block(blocks, structure, name)
    return loop


def loop_block(blocks, structure, name):
    """The loop of `structure` composed from `blocks` (the batch engine's loop)."""
    return compose(
        blocks,
        connections=structure.connections,
        inplist=structure.inplist,
        inputs=structure.inputs,
        outlist=structure.outlist,
        outputs=structure.outputs,
        name=name,
    )
