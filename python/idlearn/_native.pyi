"""Type stubs of the native module built from crates/py (checked by ``mypy.stubtest``)."""

from collections.abc import Callable, Mapping, Sequence
from os import PathLike
from typing import Any, Final, Literal, NotRequired, Protocol, TypedDict, Unpack, final

import numpy as np
import numpy.typing as npt

__all__ = [
    "CONTROLLERS",
    "PAPER_DT",
    "PAPER_STEPS",
    "REQUEST_KEYWORDS",
    "CaseError",
    "Controller",
    "ControllerError",
    "DivergenceError",
    "Episode",
    "Error",
    "InputError",
    "Model",
    "ModelError",
    "Plant",
    "Quintic",
    "Report",
    "Run",
    "SimError",
    "State",
    "WeightsError",
    "__version__",
    "bench",
    "case",
    "collect",
    "default_parameters",
    "parameter_table",
    "parameters_toml",
    "read_parameters",
    "run_case",
    "sample_trajectory",
]

__version__: Final[str]

CONTROLLERS: Final[tuple[str, ...]]
"""Controller names: backstepping, learned, the ablations frozen, scratch, offset-only, and the
model-based baselines pid, adaptive, observer."""
PAPER_DT: Final[float]
"""The paper's control step, 5 s / 1540 steps."""
PAPER_STEPS: Final[int]
"""The paper's control steps per trajectory."""
REQUEST_KEYWORDS: Final[tuple[str, ...]]
"""The run request's keywords every binding shares (beside the controller parameters):
assets, robot, preset, realism, params_file, weights, hold_joints, trajectory_family,
net_threads, plant, plant_options, supervisor, protective_stops."""

_F64 = npt.NDArray[np.float64]
_ArrayLike = npt.ArrayLike
_StrPath = str | PathLike[str]
_CaseSpec = int | _StrPath | dict[str, Any]

class _CustomPlant(Protocol):
    """A plant stepped by the plant door (``idlearn.plants.Plant``'s protocol)."""

    def reset(self, q: _F64, qd: _F64, /) -> None: ...
    def set_payload(self, mass: float, com: _F64, inertia: _F64, /) -> None: ...
    def step(self, tau: _F64, /) -> tuple[_ArrayLike, _ArrayLike]: ...

_PlantEntry = str | tuple[str, Callable[[Any], _CustomPlant]]
"""``"rapier"``, an engine of ``idlearn.plants`` by name, or a plant's name and the factory that
gets each run's context."""
_NetInput = Literal["desired", "reference"]
_OffsetScale = Literal["inertia", "scalar"]
_OnlineOptimizer = Literal["sgd", "adam"]
_OnlineBatch = Literal["draws", "window"]

class _Parameters(TypedDict):
    """The controller parameters, as ``summary.json`` of ``idlearn bench`` records them."""

    kp: float
    kd: float
    offset_rate: float
    offset_scale: NotRequired[_OffsetScale]
    """Absent from a summary at its default, ``"inertia"``."""
    learning_rate: float
    polyak_c: float
    window: int
    draws: int
    sgd_steps: int
    net_input: _NetInput
    offset_target: _NetInput
    online_optimizer: NotRequired[_OnlineOptimizer]
    """Absent from a summary at its default, ``"sgd"``."""
    online_batch: NotRequired[_OnlineBatch]
    """Absent from a summary at its default, ``"draws"``."""
    ki: float
    observer_gain: float
    adaptation_gain: float
    friction_adaptation_gain: float
    model_armature: NotRequired[bool]
    """Absent from a summary at its default, ``True``."""

_ControllerParams = Mapping[str, Mapping[str, float | int | str | bool]]
"""Each controller's own parameters by its name: ``{"observer": {"observer_gain": 200.0}}``."""

class _Tuning(TypedDict, total=False):
    """The keyword-only controller parameters of ``run_case``, ``bench`` and ``Controller``; one
    left out or ``None`` is its default, ``default_parameters()[name]``."""

    kp: float | None
    kd: float | None
    offset_rate: float | None
    offset_scale: _OffsetScale | None
    learning_rate: float | None
    polyak_c: float | None
    window: int | None
    draws: int | None
    sgd_steps: int | None
    net_input: _NetInput | None
    offset_target: _NetInput | None
    online_optimizer: _OnlineOptimizer | None
    online_batch: _OnlineBatch | None
    ki: float | None
    observer_gain: float | None
    adaptation_gain: float | None
    friction_adaptation_gain: float | None
    model_armature: bool | None

class Error(Exception):
    """Base class of every error idlearn raises."""

class InputError(Error, ValueError):
    """An argument has the wrong shape, dtype or length, is not finite, or is out of range."""

class ModelError(Error):
    """The robot model: URDF, inertial parameters, payload."""

class SimError(Error):
    """The simulated plant."""

class DivergenceError(SimError):
    """The plant's state became non-finite or ran away on a step."""

class ControllerError(Error):
    """Trajectories and controllers."""

class WeightsError(Error):
    """Network weights or their manifest."""

class CaseError(Error):
    """An unknown, unreadable or invalid test case."""

@final
class Model:
    """Rigid-body model of a serial arm built from a URDF (spatial vectors [angular; linear])."""

    def __reduce__(self) -> tuple[Any, ...]: ...
    @staticmethod
    def ur5(*, assets: _StrPath | None = None) -> Model: ...
    @staticmethod
    def robot(robot: _StrPath | None = None, *, assets: _StrPath | None = None) -> Model: ...
    @staticmethod
    def from_urdf(
        path: _StrPath, tool: str = "tool0", lock: dict[str, float] | None = None
    ) -> Model: ...
    @staticmethod
    def from_urdf_string(
        xml: str, tool: str = "tool0", lock: dict[str, float] | None = None
    ) -> Model: ...
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def tool(self) -> str: ...
    @property
    def effort_limits(self) -> _F64: ...
    @property
    def velocity_limits(self) -> _F64: ...
    @property
    def position_limits(self) -> _F64: ...
    @property
    def friction(self) -> _F64: ...
    @property
    def damping(self) -> _F64: ...
    @property
    def armature(self) -> _F64: ...
    def set_armature(self, armature: _ArrayLike) -> None: ...
    @property
    def world_gravity(self) -> _F64: ...
    @world_gravity.setter
    def world_gravity(self, g: _ArrayLike) -> None: ...
    @property
    def locked_joints(self) -> list[tuple[str, float, str | None]]: ...
    @property
    def payload(self) -> tuple[float, _F64, _F64]: ...
    def set_payload(
        self, mass: float, com: _ArrayLike | None = None, inertia: _ArrayLike | None = None
    ) -> None: ...
    def rnea(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _F64: ...
    def joint_torque_regressor(self, q: _ArrayLike, qd: _ArrayLike, qdd: _ArrayLike) -> _F64: ...
    def dynamic_parameters(self) -> _F64: ...
    def mass_matrix(self, q: _ArrayLike) -> _F64: ...
    def coriolis(self, q: _ArrayLike, qd: _ArrayLike) -> _F64: ...
    def gravity(self, q: _ArrayLike) -> _F64: ...
    def nle(self, q: _ArrayLike, qd: _ArrayLike) -> _F64: ...
    def forward_dynamics(self, q: _ArrayLike, qd: _ArrayLike, tau: _ArrayLike) -> _F64: ...
    def aba(self, q: _ArrayLike, qd: _ArrayLike, tau: _ArrayLike) -> _F64: ...
    def fk(self, q: _ArrayLike) -> _F64: ...
    def body_poses(self, q: _ArrayLike) -> _F64: ...
    def jacobian(self, q: _ArrayLike) -> _F64: ...

@final
class State:
    """A snapshot of the plant's state after a step or reset."""

    def __reduce__(self) -> tuple[Any, ...]: ...
    @property
    def q(self) -> _F64: ...
    @property
    def qd(self) -> _F64: ...
    @property
    def qdd(self) -> _F64: ...
    @property
    def tau_applied(self) -> _F64: ...
    @property
    def saturated(self) -> npt.NDArray[np.bool_]: ...
    @property
    def tool_pose(self) -> _F64: ...
    @property
    def tool_position(self) -> _F64: ...
    @property
    def time(self) -> float: ...
    @property
    def step(self) -> int: ...

@final
class Plant:
    """The simulated arm (Rapier multibody) driven by joint torques."""

    def __new__(
        cls,
        model: Model,
        dt: float | None = None,
        substeps: int | None = None,
        friction: _ArrayLike | None = None,
        damping: _ArrayLike | None = None,
        friction_iterations: int | None = None,
        max_speed: float | None = None,
        friction_model: Literal["coulomb", "paper"] | None = None,
    ) -> Plant: ...
    @property
    def nq(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def dt(self) -> float: ...
    @property
    def substeps(self) -> int: ...
    @property
    def state(self) -> State: ...
    @property
    def body_poses(self) -> _F64: ...
    def reset(self, q: _ArrayLike, qd: _ArrayLike | None = None) -> State: ...
    def step(self, tau: _ArrayLike) -> State: ...
    @property
    def payload(self) -> tuple[float, _F64, _F64]: ...
    def set_payload(
        self, mass: float, com: _ArrayLike | None = None, inertia: _ArrayLike | None = None
    ) -> None: ...
    @property
    def friction(self) -> _F64: ...
    @friction.setter
    def friction(self, friction: _ArrayLike) -> None: ...
    @property
    def damping(self) -> _F64: ...
    @damping.setter
    def damping(self, damping: _ArrayLike) -> None: ...
    def _time_steps(self, tau: _ArrayLike, n: int) -> float: ...

@final
class Quintic:
    """A joint-space quintic with zero velocity and acceleration at both ends."""

    def __reduce__(self) -> tuple[Any, ...]: ...
    def __new__(
        cls, start: _ArrayLike, target: _ArrayLike, duration: float = ..., steps: int = ...
    ) -> Quintic: ...
    @property
    def start(self) -> _F64: ...
    @property
    def target(self) -> _F64: ...
    @property
    def duration(self) -> float: ...
    @property
    def steps(self) -> int: ...
    @property
    def dt(self) -> float: ...
    @property
    def nq(self) -> int: ...
    def sample(self, t: float) -> tuple[_F64, _F64, _F64]: ...
    def samples(self) -> tuple[_F64, _F64, _F64, _F64]: ...

class _Telemetry(TypedDict):
    qdd_reference: _F64
    offset: _F64 | None
    prediction: _F64 | None
    payload_estimate: _F64 | None

@final
class Controller:
    """A joint-torque controller: backstepping, learned, an ablation, or a model-based baseline
    (pid, adaptive, observer)."""

    def __new__(
        cls,
        kind: str,
        case: _CaseSpec | None = None,
        seed: int = 0,
        trajectory: int = 0,
        *,
        assets: _StrPath | None = None,
        robot: _StrPath | None = None,
        preset: str | None = None,
        realism: _StrPath | None = None,
        params_file: _StrPath | None = None,
        controller_params: _ControllerParams | None = None,
        weights: _StrPath | None = None,
        net_threads: int | None = None,
        **params: Unpack[_Tuning],
    ) -> Controller: ...
    @staticmethod
    def backstepping(
        model: Model, kp: float | None = None, kd: float | None = None
    ) -> Controller: ...
    @property
    def name(self) -> str: ...
    @property
    def nq(self) -> int: ...
    def torque(
        self,
        q: _ArrayLike,
        qd: _ArrayLike,
        q_desired: _ArrayLike,
        qd_desired: _ArrayLike,
        qdd_desired: _ArrayLike,
    ) -> _F64: ...
    def observe(self, qdd: _ArrayLike, tau_applied: _ArrayLike) -> None: ...
    def telemetry(self) -> _Telemetry: ...

@final
class Run:
    """One closed-loop run: metrics and per-step arrays (row k: after control step k)."""

    def __reduce__(self) -> tuple[Any, ...]: ...
    @property
    def case(self) -> str: ...
    @property
    def case_id(self) -> int: ...
    @property
    def controller(self) -> str: ...
    @property
    def seed(self) -> int: ...
    @property
    def trajectory(self) -> int: ...
    @property
    def joint_names(self) -> list[str]: ...
    @property
    def rms_tool_error(self) -> float: ...
    @property
    def final_tool_error(self) -> float: ...
    @property
    def max_tool_error(self) -> float: ...
    @property
    def rms_joint_error(self) -> float: ...
    @property
    def saturated_steps(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def payload_events(self) -> list[tuple[int, float]]: ...
    @property
    def log_status(self) -> str | None: ...
    @property
    def start(self) -> _F64: ...
    @property
    def target(self) -> _F64: ...
    @property
    def time(self) -> _F64: ...
    @property
    def q(self) -> _F64: ...
    @property
    def qd(self) -> _F64: ...
    @property
    def qdd(self) -> _F64: ...
    @property
    def q_desired(self) -> _F64: ...
    @property
    def qd_desired(self) -> _F64: ...
    @property
    def qdd_desired(self) -> _F64: ...
    @property
    def qdd_reference(self) -> _F64: ...
    @property
    def tau_command(self) -> _F64: ...
    @property
    def tau_applied(self) -> _F64: ...
    @property
    def saturated(self) -> npt.NDArray[np.bool_]: ...
    @property
    def offset(self) -> _F64: ...
    @property
    def prediction(self) -> _F64: ...
    @property
    def p_desired(self) -> _F64: ...
    @property
    def p_actual(self) -> _F64: ...
    @property
    def payload_mass(self) -> _F64: ...
    @property
    def payload_estimate(self) -> _F64 | None: ...
    @property
    def measured_q(self) -> _F64 | None: ...
    @property
    def measured_qd(self) -> _F64 | None: ...
    @property
    def measured_qdd(self) -> _F64 | None: ...
    @property
    def measured_tau_applied(self) -> _F64 | None: ...
    @property
    def supervision(self) -> _Supervision | None: ...

class _Supervision(TypedDict):
    """What a run's supervisor did (docs/supervisor.md)."""

    steps: int
    trips: int
    first_trip_step: int | None
    fallback_steps: int
    bounds: list[Literal["slew", "model", "tracking"]]
    peak_slew: float
    peak_model: float
    peak_tracking: float

class _SupervisorSettings(TypedDict, total=False):
    """The supervisor's settings; those left out take their defaults."""

    fallback: Literal["backstepping", "pid", "adaptive", "observer"]
    slew_limit: float
    """The largest command rate, in effort limits per second (1/s)."""
    model_bound: float
    """The largest distance from backstepping's command on the nominal model (effort limits)."""
    tracking_bound: float
    """The largest joint position error (rad)."""
    hold_time: float
    """How long the error stays inside the return bound before control returns (s)."""
    return_bound: float
    """The tracking error under which control may return (rad), at most the tracking bound."""
    recovery_time: float
    """The time constant with which the fallback's reference joins the trajectory (s)."""

_SupervisorEntry = (
    bool | Literal["backstepping", "pid", "adaptive", "observer", "off"] | _SupervisorSettings
)

@final
class Report:
    """A benchmark's result, as ``idlearn bench`` writes it."""

    def __reduce__(self) -> tuple[Any, ...]: ...
    @staticmethod
    def merge(parts: Sequence[Report]) -> Report:
        """The whole benchmark's report from its parts' (``bench(part=(i, n))``, any order)."""

    @property
    def runs(self) -> list[dict[str, Any]]: ...
    @property
    def summary(self) -> dict[str, Any]: ...
    @property
    def status(self) -> Literal["complete", "interrupted"]: ...
    def to_json(self) -> str: ...
    def table(self) -> str: ...
    def markdown(self) -> str: ...
    def runs_csv(self) -> str: ...
    def write(self, out: _StrPath) -> None: ...

class _Metrics(TypedDict):
    rms_tool_error: float
    final_tool_error: float
    max_tool_error: float
    rms_joint_error: float
    samples: int

class _Measured(TypedDict):
    q: _F64
    qd: _F64
    qdd: _F64
    tau_applied: _F64

@final
class Episode:
    """One trajectory of a case on the plant, stepped by the caller (the run loop's engine)."""

    def __new__(
        cls,
        case: _CaseSpec | None = None,
        seed: int = 0,
        trajectory: int = 0,
        *,
        assets: _StrPath | None = None,
        robot: _StrPath | None = None,
        preset: str | None = None,
        hold_joints: Sequence[int] | None = None,
        trajectory_family: Literal["joint_box", "tool_points"] | None = None,
        realism: _StrPath | None = None,
        plant: _PlantEntry | None = None,
        plant_options: dict[str, Any] | None = None,
    ) -> Episode: ...
    @property
    def state(self) -> State: ...
    def measured(self) -> _Measured: ...
    def reference(self) -> tuple[_F64, _F64, _F64]: ...
    @property
    def p_desired(self) -> _F64: ...
    @property
    def p_actual(self) -> _F64: ...
    @property
    def payload_mass(self) -> float: ...
    @property
    def steps_taken(self) -> int: ...
    @property
    def steps(self) -> int: ...
    @property
    def is_finished(self) -> bool: ...
    @property
    def trajectory(self) -> Quintic: ...
    def metrics(self) -> _Metrics: ...
    def step(self, tau: _ArrayLike) -> State: ...

class _PayloadSpec(TypedDict):
    mass: float
    com_in_tool: _F64
    inertia_diagonal: _F64

class _CaseInfo(TypedDict):
    name: str
    description: str
    id: int
    origin: str
    payload: _PayloadSpec
    controller_knows_payload: bool
    controller_payload_mass: float
    friction: _F64
    friction_model: Literal["coulomb", "paper"]
    damping: _F64
    events: list[tuple[int, _PayloadSpec]]

def default_parameters(
    robot: _StrPath | None = None,
    *,
    assets: _StrPath | None = None,
    realism: str | None = None,
    controller: str | None = None,
) -> _Parameters: ...
def parameters_toml(**params: Unpack[_Tuning]) -> str: ...

class _ParameterRow(TypedDict):
    """One controller parameter as the command line offers it."""

    name: str
    help: str
    value_name: str
    default: str

def parameter_table() -> list[_ParameterRow]: ...
def read_parameters(path: _StrPath) -> _Parameters: ...
def _unpickle(class_: str, state: bytes) -> Any: ...
def run_case(
    case: _CaseSpec,
    controller: str,
    seed: int = 0,
    trajectory: int = 0,
    *,
    mcap: _StrPath | None = None,
    assets: _StrPath | None = None,
    robot: _StrPath | None = None,
    preset: str | None = None,
    realism: _StrPath | None = None,
    params_file: _StrPath | None = None,
    controller_params: _ControllerParams | None = None,
    weights: _StrPath | None = None,
    hold_joints: Sequence[int] | None = None,
    trajectory_family: Literal["joint_box", "tool_points"] | None = None,
    net_threads: int | None = None,
    plant: _PlantEntry | None = None,
    plant_options: dict[str, Any] | None = None,
    supervisor: _SupervisorEntry | None = None,
    protective_stops: bool | None = None,
    **params: Unpack[_Tuning],
) -> Run: ...
def sample_trajectory(
    seed: int = 0,
    case: _CaseSpec | None = None,
    trajectory: int = 0,
    *,
    assets: _StrPath | None = None,
    robot: _StrPath | None = None,
    preset: str | None = None,
    hold_joints: Sequence[int] | None = None,
    trajectory_family: Literal["joint_box", "tool_points"] | None = None,
) -> Quintic: ...
def collect(
    out: _StrPath,
    *,
    seed: int = 0,
    case: _CaseSpec | None = None,
    trajectories: int | None = None,
    dither: float | None = None,
    stride: int | None = None,
    window: int | None = None,
    feedback: Literal["backstepping", "none"] | None = None,
    threads: int = 0,
    assets: _StrPath | None = None,
    robot: _StrPath | None = None,
    hold_joints: Sequence[int] | None = None,
    trajectory_family: Literal["joint_box", "tool_points"] | None = None,
    plant: _PlantEntry | None = None,
    plant_options: dict[str, Any] | None = None,
    kp: float | None = None,
    kd: float | None = None,
) -> int: ...
def case(
    spec: _CaseSpec | None = None, *, assets: _StrPath | None = None, robot: _StrPath | None = None
) -> _CaseInfo: ...

class _ControllerContext(TypedDict):
    """What a custom controller's factory gets for one run of ``bench``."""

    model: Model
    """The controllers' nominal model (the case's controller payload on the URDF model)."""
    case: str
    case_id: int
    robot: str
    seed: int
    trajectory: int
    dt: float
    """The control period (s)."""
    parameters: _Parameters

class _CustomTelemetry(TypedDict):
    qdd_reference: NotRequired[_ArrayLike | None]
    offset: NotRequired[_ArrayLike | None]
    prediction: NotRequired[_ArrayLike | None]

class _CustomController(Protocol):
    """A controller stepped by ``bench``: ``idlearn.Controller``'s protocol (``observe`` and
    ``telemetry`` are optional)."""

    def torque(self, q: _F64, qd: _F64, q_d: _F64, qd_d: _F64, qdd_d: _F64, /) -> _ArrayLike: ...

_ControllerEntry = str | tuple[str, Callable[[Any], _CustomController]]
"""A built-in's name, or a custom controller's name and the factory that gets each run's
``_ControllerContext``."""

def bench(
    cases: Sequence[_CaseSpec] | None = None,
    controllers: Sequence[_ControllerEntry] | None = None,
    trajectories: int | None = None,
    seed: int | None = None,
    threads: int = 0,
    *,
    workers: int = 1,
    part: tuple[int, int] | None = None,
    mcap: _StrPath | None = None,
    assets: _StrPath | None = None,
    robot: _StrPath | None = None,
    preset: str | None = None,
    realism: _StrPath | None = None,
    params_file: _StrPath | None = None,
    controller_params: _ControllerParams | None = None,
    weights: _StrPath | None = None,
    hold_joints: Sequence[int] | None = None,
    trajectory_family: Literal["joint_box", "tool_points"] | None = None,
    plant: _PlantEntry | None = None,
    plant_options: dict[str, Any] | None = None,
    supervisor: _SupervisorEntry | None = None,
    protective_stops: bool | None = None,
    **params: Unpack[_Tuning],
) -> Report:
    """The Table III benchmark; ``workers`` > 1 runs it in that many processes (for Python
    controllers, which hold the GIL), ``part=(i, n)`` only part ``i`` of ``n``."""
