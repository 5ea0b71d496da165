"""Type stubs of the pathsafe extension module (python/src/*.cpp). Units: m, rad, s."""

from __future__ import annotations

import enum
from os import PathLike
from typing import Any, Optional, Sequence, Union

import numpy as np
import numpy.typing as npt

__version__: str
BUILD: dict[str, bool]
CASE_STUDY_LAWS: list[str]

FloatArray = npt.NDArray[np.float64]
ArrayLike = Union[FloatArray, Sequence[float]]
Obstacles = Union[Sequence["Obstacle"], FloatArray]

class InputError(ValueError):
    """Bad file or field; the message names both."""
    file: str
    field: str

class OptionError(ValueError):
    """Bad option value; the message names the option as the command line does."""

class DhJoint:
    a: float
    d: float
    alpha: float
    theta_offset: float
    braking_time: float
    qdot_max: Optional[float]
    q_min: Optional[float]
    q_max: Optional[float]
    prismatic: bool

class Robot:
    name: str
    form: str
    urdf: Optional[dict[str, str]]
    joints: list[DhJoint]
    dof: int
    link_count: int
    point_count: int
    has_tool: bool
    tool: Optional[FloatArray]
    link_radius: FloatArray
    def braking_times(self, t_react: float = 0.0, t_comm: float = 0.0) -> FloatArray: ...
    def points(self, q: ArrayLike) -> FloatArray: ...
    def link_segments(self, q: ArrayLike) -> FloatArray: ...
    def tcp_pose(self, q: ArrayLike) -> tuple[FloatArray, FloatArray]: ...
    def point_jacobian(self, q: ArrayLike, link: int, p: ArrayLike) -> FloatArray: ...
    def task_jacobian(self, q: ArrayLike, position_only: bool = False) -> FloatArray: ...
    def constraint_rows(self, q: ArrayLike, obstacles: Obstacles, capsule_rule: str = "nearest",
                        t_react: float = 0.0, t_comm: float = 0.0) -> dict[str, Any]: ...

class Obstacle:
    @staticmethod
    def point(p: ArrayLike, v: Optional[ArrayLike] = None) -> Obstacle: ...
    @staticmethod
    def capsule(a: ArrayLike, b: ArrayLike, radius: float, v_a: Optional[ArrayLike] = None,
                v_b: Optional[ArrayLike] = None) -> Obstacle: ...
    is_point: bool
    c0: FloatArray
    c1: FloatArray
    radius: float
    v0: FloatArray
    v1: FloatArray
    has_velocity: bool

class TaskSpace(enum.Enum):
    Pose = 0
    Position = 1

class Task:
    def __init__(self, space: str, xdot: ArrayLike, K: Union[float, ArrayLike] = 5.0,
                 position: Optional[ArrayLike] = None, quaternion_wxyz: Optional[ArrayLike] = None) -> None: ...
    space: TaskSpace
    xdot: FloatArray
    K: FloatArray
    size: int

class Scenario:
    robot: Robot
    q: FloatArray
    qdot: FloatArray
    obstacles: list[Obstacle]
    t_react: float
    t_comm: float
    task: Optional[Task]
    def to_json(self) -> str: ...

def load_robot(source: Union[str, PathLike[str], dict[str, Any]],
               base_dir: Optional[Union[str, PathLike[str]]] = None) -> Robot: ...
def load_scenario(source: Union[str, PathLike[str], dict[str, Any]],
                  base_dir: Optional[Union[str, PathLike[str]]] = None) -> Scenario: ...

class Status(enum.Enum):
    Optimal = 0
    Infeasible = 1
    Singular = 2
    Failed = 3
    InvalidInput = 4
    StaleInput = 5
    Unsupported = 6
    @property
    def label(self) -> str: ...
    @property
    def solved(self) -> bool: ...

class Certificate:
    upper: float
    gap: float
    evaluations: int
    budget_spent: bool

class CycleResult:
    status: Status
    delta: float
    qdot: FloatArray
    binding: Optional[dict[str, Any]]
    min_clearance: float
    row_clearance: float
    max_row_violation: float
    solve_time_us: float
    reason: str
    certificate: Optional[Certificate]

class SafetyCycle:
    def __init__(self, robot: Robot, *, formulation: str = "eq14", solver: str = "closed-form",
                 capsule_rule: str = "nearest", criterion: str = "rows", exact_tol: float = 1e-3,
                 t_react: float = 0.0, t_comm: float = 0.0, max_obstacles: int = 64,
                 human_motion: str = "none", human_speed: float = 1.6, human_acceleration: float = 2.0,
                 intrusion: float = 0.0, sensing_uncertainty: float = 0.05,
                 robot_uncertainty: float = 0.0) -> None: ...
    def update(self, q: ArrayLike, qdot_nom: Optional[ArrayLike] = None, obstacles: Obstacles = (),
               task: Optional[Task] = None, obstacle_age: float = 0.0,
               velocity_lag: float = 0.0) -> CycleResult: ...
    def rows(self) -> dict[str, Any]: ...
    robot: Robot
    formulation: str
    solver: str
    capsule_rule: str
    criterion: str

def backends() -> list[str]: ...
def available_pairs() -> list[tuple[str, str]]: ...
def formulations() -> list[str]: ...
def supports(formulation: str, solver: str, capsule_rule: str = "nearest") -> bool: ...

def run_case_study(*, laws: Union[None, str, Sequence[str]] = None, path_file: str = ...,
                   operator_file: str = "", t_comm: float = 0.1, t_react: float = 0.1,
                   resume_distance: float = 0.25, lookahead: float = -1.0, human_speed: float = 1.6,
                   human_acceleration: float = 2.0, intrusion: float = 0.0, sensing_uncertainty: float = 0.05,
                   robot_uncertainty: float = 0.0, history: bool = True,
                   dataframe: Optional[bool] = None) -> dict[str, Any]: ...

def benchmark_states(*, robot: str = "irb140", count: int = 500, capsules: int = 15,
                     data_dir: str = ...) -> dict[str, Any]: ...
