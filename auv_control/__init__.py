"""
auv_control: sliding-mode heading control of an AUV, on python-control
======================================================================

The steering plane of an autonomous underwater vehicle (sway velocity ``v``,
yaw rate ``r``, heading ``psi``, yaw moment ``tau``) after Mudassir & Memon
(2020), as python-control IO systems, with the paper's errata corrected.

Blocks
------
.. autosummary::

   Block
   compose
   block_of
   batch_derivatives
   trace_block
   TracedBlock
   TraceError

Parameters
----------
.. autosummary::

   SteeringParameters

Equations of motion
-------------------
.. autosummary::

   steering_derivatives
   sway_force
   yaw_moment
   sway_inertia
   yaw_inertia

Control laws
------------
.. autosummary::

   sliding_mode_law
   heading_error
   desired_yaw_acceleration
   fin_sliding_mode_law
   design_sliding_gains
   SlidingGains

IO systems
----------
.. autosummary::

   steering_plant
   smc_controller
   ismc_controller
   ismc_initial_integral
   closed_loop

REMUS 100 and actuators
-----------------------
.. autosummary::

   RemusParameters
   remus_forces
   remus_derivatives
   remus_yaw_acceleration
   remus_steering_plant
   rudder_actuator
   moment_actuator

Simulation
----------
.. autosummary::

   simulate
   SimulationError

Metrics
-------
.. autosummary::

   metrics_from_arrays
   response_metrics

Scenarios
---------
.. autosummary::

   Scenario
   scenarios
   get_scenario
   run_scenario
   worst_box_corner
   predicted_error

Figures
-------
.. autosummary::

   FigureSpec
   figure_specs
   plot_responses
   paper_figure

Reproduction of the paper
-------------------------
.. autosummary::

   reproduce
   ReproduceResult

REMUS 100 study
---------------
.. autosummary::

   heading_reference
   remus_step
   RemusStep
   plot_remus_steps
   remus_study

Batched simulation and Monte Carlo
----------------------------------
.. autosummary::

   simulate_batch
   BatchResult
   compile_loop
   CompiledLoop
   compiled_available
   monte_carlo
   MonteCarloResult
   plot_envelope
   plot_histograms

Linear analysis
---------------
.. autosummary::

   operating_point
   OperatingPointError
   linearize
   loop_transfer
   sensitivity
   complementary_sensitivity
   disturbance_response
   margins
   loop_margins
   Margins
   nyquist_contour
   bode_margins_plot
   nyquist_plot
   sensitivity_plot
   boundary_layer_study
   boundary_layer_plot

More controllers
----------------

.. autosummary::

   sta_controller
   sta_gains
   super_twisting_acceleration
   pid_controller
   lqr_controller
   lqr_design
   reference_model

Chattering, delay and sampling
------------------------------

.. autosummary::

   predict_chattering
   Chattering
   simulate_delayed
   FixedStepResponse

Controller comparison
---------------------

.. autosummary::

   compare
   CompareResult
   compare_controllers
   compare_scenarios
   chattering_rms
   compare_markdown
   plot_compare

Sampled-data control
--------------------
.. autosummary::

   sampled_controller
   simulate_sampled
   simulate_sampled_batch
   SampledBatchResult
   sampled_loop
   SampledLoop
   chatter_amplitude
   chatter_bound
   chatter_map
   ChatterMap
   plot_chatter_map
   plot_chatter_comparison
   plot_sampled_responses

The 6-DOF REMUS 100
-------------------
.. autosummary::

   Remus6DOFParameters
   remus6dof_mass_matrix
   remus6dof_forces
   remus6dof_derivatives
   ModelRangeError
   remus6dof_plant
   remus6dof_steering_plane
   remus6dof_steering_matrices
   remus6dof_trim
   remus6dof_linearize
   trim_start
   TrimStart
   remus6dof_heading_controller
   remus6dof_depth_controller
   remus6dof_speed_controller
   thrust_actuator
   remus6dof_loop
   simulate_remus6dof
   remus6dof_heading_step
   HeadingStepResult
   heading_step_metrics
   plot_heading_step

Missions
--------
.. autosummary::

   ocean_current
   OceanCurrent
   current_ned
   plane_kinematics
   los_guidance
   alos_guidance
   ilos_gain
   lawnmower
   read_waypoints
   depth_smc_controller
   design_depth_gains
   DepthGains
   depth_pid_controller
   survey_waypoints
   mission_parts
   MissionParts
   fly_mission
   MissionResult
   mission_metrics
   mission_monte_carlo
   plot_mission
"""

from ._namespace import lazy_namespace
from ._version import __version__ as __version__

# One line per subpackage, in layer order (each imports only those above it);
# the public namespace is the union of their ``__all__``. The command line
# (``auv_control.cli``) is not part of it. None is imported here: each name
# imports its subpackage when first used (``__all__`` is read from the
# sources), so that ``import auv_control`` loads no python-control, scipy or
# matplotlib.
_SUBPACKAGES = (
    "blocks",
    "vehicles",
    "controllers",
    "simulation",
    "analysis",
    "plotting",
    "studies",
)

__getattr__, __dir__ = lazy_namespace(__name__, _SUBPACKAGES, globals())
