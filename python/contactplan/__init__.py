"""contactplan: contact-rich manipulation planning on the CQDC contact model.

The convex quasi-dynamic contact (CQDC) step, its analytic derivatives,
rollouts, randomized smoothing and execution in MuJoCo, on numpy arrays::

    import numpy as np
    import contactplan

    task = contactplan.Task.load("tasks/planar_hand_ball.yaml",
                                 overrides={"sim.h": 0.05})
    model = task.model
    sim = contactplan.Simulator(model)
    step = sim.step_with_derivatives(model.q_start, model.u_start)
    step.q_next, step.lambda_, step.B       # (nq,), (n_lambda,), (nq, nq_r)
    result = contactplan.plan(task)         # MPC from the start, validated in MuJoCo
    result.validation.success

Every array the package returns is a new C-contiguous float64 numpy array.
Bad input raises ``InputError`` (a ``ValueError``) with the C++ message;
other failures raise ``RuntimeError``; solver failures are reported in the
results' ``status``.  See docs/python.md.
"""

from contactplan._contactplan import (
    Contact,
    Goal,
    InputError,
    Model,
    ObjectInfo,
    PlanIteration,
    PlanResult,
    PlanValidation,
    PlantResult,
    RandomizedResult,
    RobotJoint,
    RolloutResult,
    SimSpec,
    Simulator,
    SimulatorOptions,
    StepResult,
    Task,
    __version__,
    batch_rollout,
    execute_in_mujoco,
    plan,
)

__all__ = [
    "Contact",
    "Goal",
    "InputError",
    "Model",
    "ObjectInfo",
    "PlanIteration",
    "PlanResult",
    "PlanValidation",
    "PlantResult",
    "RandomizedResult",
    "RobotJoint",
    "RolloutResult",
    "SimSpec",
    "Simulator",
    "SimulatorOptions",
    "StepResult",
    "Task",
    "__version__",
    "batch_rollout",
    "execute_in_mujoco",
    "plan",
]
