"""Type stubs of the private native module ``throwlab._native`` (PyO3)."""

import os
from collections.abc import Callable, Sequence
from typing import Any, final

import numpy as np
from numpy.typing import NDArray

__all__ = [
    "ThrowlabError",
    "InvalidActionError",
    "InvalidConfigError",
    "ResetNeededError",
    "ConcurrentUseError",
    "LearnerError",
    "OBS_DIM",
    "INFO_KEYS",
    "INFO_MINIMAL",
    "INFO_LEVELS",
    "ACTION_DIM",
    "MAX_NUM_ENVS",
    "NO_MEASUREMENT_REWARD",
    "GOAL_TOLERANCE",
    "REWARD_CLIP",
    "MAX_REWARD_CLIP",
    "SCALED_ERROR_CLIP",
    "RAW_ERROR_CLIP",
    "ACTION_BOX_NAMES",
    "OBSERVATION_MODES",
    "REWARD_MODES",
    "STANDARD_GOAL_REGION",
    "resolve_config",
    "preset_config",
    "config_json",
    "observation_bounds",
    "ThrowEnv",
    "VecThrowEnv",
    "vec_goals_into",
    "EPSILON",
    "Learner",
    "learner_names",
    "learner_settings",
    "scenario_names",
    "run_scenario",
    "run_object_scenario",
    "CommandSpace",
    "FAILED_LOSS",
    "iqm_interval",
    "mean_interval",
    "render_leaderboard_html",
    "probability_of_improvement",
    "performance_profile",
    "BOOTSTRAP_RESAMPLES",
    "LeaderboardPlan",
    "Leaderboard",
    "tune_run",
    "load_thresholds",
    "MAX_SWEEP_SEEDS",
    "MAX_TRIALS",
    "TUNING_SEEDS",
    "DEFAULT_TRIALS",
    "DEFAULT_TUNE_SCENARIO",
    "DEFAULT_TUNE_PRESET",
    "DEFAULT_SAMPLER_SEED",
    "EVALUATION_SEEDS",
    "DEFAULT_SWEEP_SEEDS",
    "DEFAULT_SWEEP_PRESETS",
    "tunable_names",
    "as_action",
    "tune_evaluate",
]

OBS_DIM: int
INFO_KEYS: list[str]
INFO_MINIMAL: list[str]
INFO_LEVELS: list[str]
ACTION_DIM: int
MAX_NUM_ENVS: int  # the Rust vector env's bound (throwlab_env::vector::MAX_NUM_ENVS)
NO_MEASUREMENT_REWARD: float
GOAL_TOLERANCE: float
REWARD_CLIP: float
MAX_REWARD_CLIP: float
SCALED_ERROR_CLIP: float
RAW_ERROR_CLIP: float
ACTION_BOX_NAMES: list[str]
OBSERVATION_MODES: list[str]
REWARD_MODES: list[str]
EPSILON: float
BOOTSTRAP_RESAMPLES: int
MAX_SWEEP_SEEDS: int
MAX_TRIALS: int
TUNING_SEEDS: tuple[int, int]  # first and last, both included (eval's tune::TUNING_SEEDS)
DEFAULT_TRIALS: int  # throwlab tune's --trials default
DEFAULT_TUNE_SCENARIO: str
DEFAULT_TUNE_PRESET: str
DEFAULT_SAMPLER_SEED: int
EVALUATION_SEEDS: tuple[int, int]  # start, end (end excluded): seeds the tuner refuses
DEFAULT_SWEEP_SEEDS: int  # throwlab leaderboard's --seeds default
DEFAULT_SWEEP_PRESETS: list[str]  # throwlab leaderboard's --presets default
STANDARD_GOAL_REGION: tuple[tuple[float, float], tuple[float, float]]

class ThrowlabError(Exception):
    """Base class of every error that throwlab raises."""

class InvalidActionError(ThrowlabError, ValueError):
    """An action the environment rejects; the environment is unchanged."""

class InvalidConfigError(ThrowlabError, ValueError):
    """A configuration that cannot be simulated; the message names the field."""

class ResetNeededError(ThrowlabError, RuntimeError):
    """step() was called before reset() or after the episode ended."""

class ConcurrentUseError(ThrowlabError, RuntimeError):
    """An environment was used from two threads at once; give each thread its own env."""

class LearnerError(ThrowlabError):
    """A Python learner run by the Rust runner failed (its exception is the __cause__)."""

def resolve_config(file_text: str | None = None, overrides_json: str | None = None) -> str: ...
def preset_config(preset: str) -> str: ...
def config_json(config_toml: str) -> str: ...
def observation_bounds(
    config_toml: str,
) -> tuple[NDArray[np.float32], NDArray[np.float32]]: ...

_StepTuple = tuple[NDArray[np.float32], float, bool, bool, dict[str, Any]]

@final
class ThrowEnv:
    def __new__(cls, config_toml: str, info: str | Sequence[str] | None = None) -> ThrowEnv: ...
    @property
    def config_toml(self) -> str: ...
    @property
    def info_keys(self) -> list[str]: ...
    def _try_lock(self) -> bool: ...
    def _unlock(self) -> None: ...
    @property
    def _locked(self) -> bool: ...
    @property
    def goal(self) -> tuple[float, float]: ...
    @property
    def throws(self) -> int: ...
    @property
    def is_active(self) -> bool: ...
    def reset(self, seed: int | None = None) -> NDArray[np.float32]: ...
    def step(self, action: object) -> _StepTuple: ...
    def step_command(self, alpha: float, beta: float, theta_s: float) -> _StepTuple: ...
    def bench_steps(self, action: tuple[float, float, float], n: int) -> float: ...
    def command_of(self, action: object) -> tuple[float, float, float]: ...
    def normalize_command(
        self, alpha: float, beta: float, theta_s: float
    ) -> tuple[float, float, float]: ...
    def observation(self) -> NDArray[np.float32]: ...
    def render_rgb(self, width: int = 600, height: int = 400) -> NDArray[np.uint8]: ...
    def render_svg(self, width: int = 800, height: int = 600) -> str: ...
    def __copy__(self) -> ThrowEnv: ...
    def __deepcopy__(self, memo: Any) -> ThrowEnv: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

@final
class VecThrowEnv:
    def __new__(cls, config_toml: str, num_envs: int, autoreset: bool) -> VecThrowEnv: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def autoreset(self) -> bool: ...
    def reset_one(self, index: int, seed: int | None = None) -> None: ...
    def observations_into(self, out: NDArray[np.float32]) -> None: ...
    def step_into(
        self,
        actions: NDArray[np.float64],
        observations: NDArray[np.float32],
        rewards: NDArray[np.float64],
        terminated: NDArray[np.bool_],
        truncated: NDArray[np.bool_],
    ) -> None: ...
    def info_into(
        self,
        thrown: NDArray[np.bool_],
        measured: NDArray[np.bool_],
        error_norm: NDArray[np.float64],
        saturated_ticks: NDArray[np.int64],
        outside_actuator_region: NDArray[np.bool_],
    ) -> None: ...
    def report(self, index: int) -> dict[str, Any] | None: ...
    def render_rgb(self, index: int, width: int = 600, height: int = 400) -> NDArray[np.uint8]: ...
    def __copy__(self) -> VecThrowEnv: ...
    def __deepcopy__(self, memo: Any) -> VecThrowEnv: ...
    def __reduce__(self) -> tuple[Any, ...]: ...

def vec_goals_into(
    env: VecThrowEnv,
    goals: NDArray[np.float64],
    last_goals: NDArray[np.float64],
    measured_apexes: NDArray[np.float64],
) -> None: ...
def learner_names() -> list[str]: ...
def scenario_names() -> list[str]: ...
def tunable_names() -> list[str]: ...
def as_action(action: object, shape: tuple[int, ...]) -> NDArray[np.float64]: ...
def run_scenario(
    learner: str,
    scenario: str = "paper",
    preset: str = "paper",
    seeds: list[int] = ...,
    epsilon: float = ...,
    settings_json: str | None = None,
    tuned: bool = True,
) -> list[dict[str, Any]]: ...
def run_object_scenario(
    obj: Any,
    name: str,
    training_throws: int,
    scenario: str,
    preset: str,
    seeds: list[int],
    epsilon: float,
) -> list[dict[str, Any]]: ...
def learner_settings(name: str, scenario: str | None = None) -> str: ...
def iqm_interval(
    strata: list[list[float]], label: str = "", resamples: int = ...
) -> tuple[float, float, float]: ...
def mean_interval(
    strata: list[list[float]], label: str = "", resamples: int = ...
) -> tuple[float, float, float]: ...
def render_leaderboard_html(
    json: str | os.PathLike[str], out: str | os.PathLike[str]
) -> None: ...
def probability_of_improvement(
    x: list[list[float]], y: list[list[float]], lower_is_better: bool = True
) -> float: ...
def performance_profile(values: list[float], taus: list[float]) -> list[float]: ...
@final
class Learner:
    def __new__(
        cls, name: str, config_toml: str | None = None, settings_json: str | None = None
    ) -> Learner: ...
    @property
    def name(self) -> str: ...
    @property
    def training_throws(self) -> int: ...
    @property
    def learned(self) -> int: ...
    @property
    def trajectory_parameter(self) -> tuple[float, float, float, float] | None: ...
    @property
    def action_box(
        self,
    ) -> tuple[tuple[float, float], tuple[float, float], tuple[float, float]]: ...
    def reset(self, seed: int) -> None: ...
    def propose(
        self,
        goal: tuple[float, float],
        observation: NDArray[np.float64] | None = None,
        throw_index: int | None = None,
    ) -> NDArray[np.float64]: ...
    def propose_normalized(
        self,
        goal: tuple[float, float],
        observation: NDArray[np.float64] | None = None,
        throw_index: int | None = None,
    ) -> NDArray[np.float32]: ...
    def learn(
        self,
        goal: tuple[float, float],
        command: tuple[float, float, float],
        measured_apex: tuple[float, float] | None,
        throw_index: int | None = None,
    ) -> None: ...

@final
class LeaderboardPlan:
    def __new__(
        cls,
        learners: list[str],
        scenarios: list[str],
        presets: list[str],
        seeds: int,
        *,
        learner_configs: list[tuple[str, str]] = ...,
        reference_settings: bool = False,
        statistics: bool = True,
        external: list[tuple[str, str]] = ...,
    ) -> LeaderboardPlan: ...
    @staticmethod
    def _from_spec(spec_json: str) -> LeaderboardPlan: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    @property
    def jobs(self) -> int: ...
    @property
    def seeds(self) -> int: ...
    def job(self, j: int) -> tuple[str, str, str, int]: ...
    def run_jobs(self, start: int, stop: int) -> bytes: ...
    def assemble(
        self, shards: list[bytes], seconds_before: float, workers: int
    ) -> Leaderboard: ...
    def run_local(self, progress: bool = False) -> Leaderboard: ...

@final
class Leaderboard:
    def to_json(self) -> str: ...
    def write(self, out: str | os.PathLike[str]) -> None: ...
    def markdown_cell_table(self, scenario: str, preset: str) -> str: ...
    @property
    def episodes(self) -> int: ...
    @property
    def wall_seconds(self) -> float: ...
    @property
    def threads(self) -> int: ...
    @property
    def cells(self) -> list[tuple[str, str]]: ...
    def check(self, path: str | os.PathLike[str]) -> tuple[list[str], str]: ...

def load_thresholds(path: str | os.PathLike[str]) -> None: ...
def tune_run(
    learner: str,
    scenario: str,
    preset: str,
    trials: int,
    seeds: tuple[int, int],
    sampler_seed: int,
    evaluate: Callable[[list[tuple[int, str]], list[int]], list[tuple[float, float, float]]]
    | None = None,
    *,
    writer: str = ...,
    trials_csv_name: str = ...,
    command: str | None = None,
) -> dict[str, Any]: ...
def tune_evaluate(
    learner: str,
    scenario: str,
    preset: str,
    settings_json: str,
    seeds: list[int],
    threads: int = 1,
) -> tuple[float, float, float]: ...

FAILED_LOSS: float

@final
class CommandSpace:
    """The Rust black-box learners' command space (scaled z, prior, projection onto F)."""

    def __init__(self) -> None: ...
    @property
    def scale(self) -> tuple[float, float, float]: ...
    def prior_z(self, goal: tuple[float, float]) -> tuple[float, float, float]: ...
    def project(self, z: tuple[float, float, float]) -> tuple[float, float, float]: ...
    def command(self, z: tuple[float, float, float]) -> tuple[float, float, float]: ...
    def to_z(self, command: tuple[float, float, float]) -> tuple[float, float, float]: ...
    def contains(self, z: tuple[float, float, float], tol: float = 0.0) -> bool: ...
    @staticmethod
    def loss(goal: tuple[float, float], measured_apex: tuple[float, float] | None) -> float: ...
