"""MuJoCo simulation of the generated convex MPC walking a quadruped (``mpcgen.sim``).

Modules, in the order data flows: :mod:`.models` (MuJoCo models from the URDFs),
:mod:`.kinematics` (Pinocchio kinematics from MuJoCo's state), :mod:`.mpc_stage` (the
C MPC runtime: gait, reference, solve), :mod:`.swing` and :mod:`.controller` (leg
control), :mod:`.simulate` (the loop, log and summary), :mod:`.plotting`,
:mod:`.render` (video, viewer), :mod:`.cli` (``mpcgen sim``) and :mod:`.validate`
(acceptance runs). Nothing is imported here, so ``MUJOCO_GL`` can still be chosen.
"""
