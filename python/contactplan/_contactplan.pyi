"""Type stubs of the contactplan extension module (python/src/*.cc).

Array shapes use: nq, nv (configuration / velocity length), nq_r (robot
joints = command length), T (steps), N (batch size), n_lambda = n_c (1 + d)
impulse rows for the n_c contacts of a step with d = tangent_dim tangents.
Every returned array is a new C-contiguous float64 numpy array.
"""

import os
from typing import List, Mapping, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str

ArrayLike = npt.ArrayLike
FloatArray = npt.NDArray[np.float64]
Override = Union[bool, int, float, str, None, Sequence["Override"],
                 Mapping[str, "Override"]]

class InputError(ValueError):
    """Bad input; ``file``, ``field``, ``expected``, ``line`` locate it."""

    file: str
    field: str
    expected: str
    line: int

class SimSpec:
    @property
    def h(self) -> float: ...
    @property
    def mode(self) -> str: ...
    @property
    def cone(self) -> str: ...
    @property
    def kappa(self) -> float: ...
    @property
    def mass_scale(self) -> float: ...
    @property
    def gravity(self) -> Optional[list[float]]: ...
    @property
    def randomized_sigma(self) -> float: ...
    @property
    def randomized_samples(self) -> int: ...

class Goal:
    @property
    def object(self) -> str: ...
    @property
    def position(self) -> Optional[list[float]]: ...
    @property
    def yaw(self) -> Optional[float]: ...
    @property
    def quaternion(self) -> Optional[list[float]]: ...
    @property
    def position_tolerance_m(self) -> float: ...
    @property
    def orientation_tolerance_deg(self) -> float: ...

class ObjectInfo:
    @property
    def body(self) -> str: ...
    @property
    def body_id(self) -> int: ...
    @property
    def kind(self) -> str:
        """'free' or 'planar'."""
    @property
    def q_index(self) -> int: ...
    @property
    def v_index(self) -> int: ...
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def mass(self) -> float: ...

class RobotJoint:
    @property
    def name(self) -> str: ...
    @property
    def joint_id(self) -> int: ...
    @property
    def q_index(self) -> int: ...
    @property
    def stiffness(self) -> float: ...
    @property
    def limited(self) -> bool: ...
    @property
    def lower(self) -> float: ...
    @property
    def upper(self) -> float: ...

class Model:
    @property
    def nq(self) -> int: ...
    @property
    def nv(self) -> int: ...
    @property
    def nq_o(self) -> int: ...
    @property
    def nv_o(self) -> int: ...
    @property
    def nq_r(self) -> int: ...
    @property
    def h(self) -> float: ...
    @property
    def name(self) -> str: ...
    @property
    def objects(self) -> list[ObjectInfo]: ...
    @property
    def robot_joints(self) -> list[RobotJoint]: ...
    @property
    def object_names(self) -> list[str]: ...
    @property
    def robot_joint_names(self) -> list[str]: ...
    @property
    def coordinate_names(self) -> list[str]: ...
    @property
    def q_start(self) -> FloatArray:
        """Shape (nq,)."""
    @property
    def u_start(self) -> FloatArray:
        """Shape (nq_r,)."""
    @property
    def K_r(self) -> FloatArray:
        """Shape (nq_r,)."""
    @property
    def gravity(self) -> FloatArray:
        """Shape (3,)."""
    @property
    def task(self) -> Task: ...

class Task:
    @staticmethod
    def load(path: Union[str, os.PathLike[str]],
             overrides: Union[Mapping[str, Override], Sequence[str],
                              None] = None) -> Task: ...
    @property
    def model(self) -> Model: ...
    @property
    def name(self) -> str: ...
    @property
    def file(self) -> str: ...
    @property
    def model_file(self) -> str: ...
    @property
    def robot_joints(self) -> list[str]: ...
    @property
    def stiffness(self) -> FloatArray:
        """Shape (nq_r,)."""
    @property
    def objects(self) -> list[str]: ...
    @property
    def detection_distance(self) -> float: ...
    @property
    def sim(self) -> SimSpec: ...
    @property
    def goal(self) -> Optional[Goal]: ...
    @property
    def seed(self) -> int: ...

class SimulatorOptions:
    mode: str
    cone: str
    kappa: float
    mass_scale: float
    include_dJ_dq: bool
    dJ_dq_step: float
    warm_start: bool

    def __init__(self, mode: str = "smoothed", cone: str = "icecream",
                 kappa: float = 100.0, mass_scale: float = 1.0,
                 include_dJ_dq: bool = False,
                 dJ_dq_step: float = 1e-6,
                 warm_start: bool = False) -> None: ...
    @staticmethod
    def from_task(task: Union[Task, Model]) -> SimulatorOptions: ...

OptionsLike = Union[SimulatorOptions, Mapping[str, object], None]

class Contact:
    @property
    def geom_a(self) -> str: ...
    @property
    def geom_b(self) -> str: ...
    @property
    def geom_a_id(self) -> int: ...
    @property
    def geom_b_id(self) -> int: ...
    @property
    def body_a(self) -> str: ...
    @property
    def body_b(self) -> str: ...
    @property
    def body_a_id(self) -> int: ...
    @property
    def body_b_id(self) -> int: ...
    @property
    def object_a(self) -> int: ...
    @property
    def object_b(self) -> int: ...
    @property
    def category(self) -> str: ...
    @property
    def phi(self) -> float: ...
    @property
    def mu(self) -> float: ...
    @property
    def p_WA(self) -> FloatArray:
        """Shape (3,)."""
    @property
    def p_WB(self) -> FloatArray:
        """Shape (3,)."""
    @property
    def n_W(self) -> FloatArray:
        """Shape (3,)."""
    @property
    def t1_W(self) -> FloatArray:
        """Shape (3,)."""
    @property
    def t2_W(self) -> FloatArray:
        """Shape (3,)."""
    @property
    def in_plane(self) -> bool: ...
    @property
    def J_c(self) -> Optional[FloatArray]:
        """Shape (3, nv)."""
    @property
    def lambda_index(self) -> int: ...

class StepResult:
    @property
    def status(self) -> str:
        """'solved', 'max_iterations', 'infeasible' or 'numerical_failure'."""
    @property
    def solver_status(self) -> str: ...
    @property
    def iterations(self) -> int: ...
    @property
    def u(self) -> FloatArray:
        """Shape (nq_r,)."""
    @property
    def v(self) -> FloatArray:
        """Shape (nv,)."""
    @property
    def q_next(self) -> FloatArray:
        """Shape (nq,)."""
    @property
    def lambda_(self) -> FloatArray:
        """Shape (n_lambda,)."""
    @property
    def tangent_dim(self) -> int: ...
    @property
    def contacts(self) -> list[Contact]: ...
    @property
    def has_derivatives(self) -> bool: ...
    @property
    def A(self) -> Optional[FloatArray]:
        """Shape (nq, nq)."""
    @property
    def B(self) -> Optional[FloatArray]:
        """Shape (nq, nq_r)."""
    @property
    def dlambda_du(self) -> Optional[FloatArray]:
        """Shape (n_lambda, nq_r)."""

class RolloutResult:
    @property
    def q(self) -> FloatArray:
        """Shape (K + 1, nq), K = steps taken."""
    @property
    def u(self) -> FloatArray:
        """Shape (K, nq_r)."""
    @property
    def lambda_(self) -> list[FloatArray]: ...
    @property
    def status(self) -> str: ...
    @property
    def failed_step(self) -> int: ...
    @property
    def steps(self) -> int: ...

class RandomizedResult:
    @property
    def q_next(self) -> FloatArray:
        """Shape (nq,)."""
    @property
    def B(self) -> FloatArray:
        """Shape (nq, nq_r)."""
    @property
    def lambda_(self) -> FloatArray:
        """Shape (n_lambda,)."""
    @property
    def dlambda_du(self) -> FloatArray:
        """Shape (n_lambda, nq_r)."""
    @property
    def used_samples(self) -> int: ...
    @property
    def failed_samples(self) -> int: ...

class PlantResult:
    @property
    def status(self) -> str:
        """'ok', 'diverged' or 'time_limit'."""
    @property
    def q(self) -> FloatArray:
        """Shape (T + 1, nq) (one more row with settle_time > 0)."""
    @property
    def mujoco_steps(self) -> int: ...
    @property
    def wall_time_s(self) -> float: ...

class Simulator:
    def __init__(self, model: Union[Model, Task],
                 options: OptionsLike = None) -> None: ...
    @property
    def model(self) -> Model: ...
    @property
    def options(self) -> SimulatorOptions: ...
    def step(self, q: ArrayLike, u: ArrayLike) -> StepResult: ...
    def step_with_derivatives(self, q: ArrayLike,
                              u: ArrayLike) -> StepResult: ...
    def clear_warm_start(self) -> None: ...
    def rollout(self, q0: ArrayLike, U: ArrayLike) -> RolloutResult: ...
    def randomized_smoothing(
            self, q: ArrayLike, u: ArrayLike, samples: Optional[int] = None,
            sigma: Optional[float] = None, seed: int = 0, threads: int = 0,
            estimator: str = "first_order") -> RandomizedResult: ...

def batch_rollout(model: Union[Model, Task], q0: ArrayLike, U: ArrayLike,
                  options: OptionsLike = None,
                  threads: int = 0) -> list[RolloutResult]: ...
def execute_in_mujoco(model: Union[Model, Task], q0: ArrayLike, U: ArrayLike,
                      timestep: float = 0.0, settle_time: float = 0.0,
                      max_wall_time_s: float = 60.0) -> PlantResult: ...

class PlanIteration:
    @property
    def step(self) -> int:
        """MPC step (0 for trajopt)."""
    @property
    def cost(self) -> float: ...
    @property
    def predicted_cost(self) -> float: ...
    @property
    def candidate_cost(self) -> float:
        """NaN when the subproblem or the candidate's rollout failed."""
    @property
    def ratio(self) -> float: ...
    @property
    def trust_radius(self) -> float: ...
    @property
    def kappa(self) -> float: ...
    @property
    def accepted(self) -> bool: ...
    @property
    def solver_status(self) -> str: ...
    @property
    def solver_iterations(self) -> int: ...

class PlanValidation:
    @property
    def success(self) -> bool:
        """Plant ok and the settled object within both tolerances."""
    @property
    def plant_status(self) -> str:
        """'ok', 'diverged' or 'time_limit'."""
    @property
    def position_error_m(self) -> float: ...
    @property
    def orientation_error_deg(self) -> float: ...
    @property
    def position_tolerance_m(self) -> float: ...
    @property
    def orientation_tolerance_deg(self) -> float: ...
    @property
    def settle_time_s(self) -> float: ...
    @property
    def q(self) -> FloatArray:
        """MuJoCo q at t = k h, k = 0 … K, then the settled state: (K + 2, nq)."""

class PlanResult:
    @property
    def planner(self) -> str:
        """'mpc' or 'trajopt'."""
    @property
    def model(self) -> str:
        """'motion_set', 'exact_taylor', 'smoothed_taylor' or 'randomized'."""
    @property
    def status(self) -> str:
        """The planner's own status (docs/result-format.md)."""
    @property
    def u(self) -> FloatArray:
        """Inputs (K, nq_r)."""
    @property
    def q(self) -> FloatArray:
        """trajopt: its CQDC rollout; MPC: the plant's observations (K + 1, nq)."""
    @property
    def q_predicted(self) -> FloatArray: ...
    @property
    def object_target(self) -> FloatArray: ...
    @property
    def position_error_m(self) -> float: ...
    @property
    def orientation_error_deg(self) -> float: ...
    @property
    def iterations(self) -> List[PlanIteration]: ...
    @property
    def validation(self) -> PlanValidation: ...
    @property
    def planning_time_s(self) -> float: ...

def plan(task: Union[Model, Task], planner: str = "mpc", model: Optional[str] = None,
         plant: Optional[str] = None, settle_time: float = 0.5) -> PlanResult: ...
