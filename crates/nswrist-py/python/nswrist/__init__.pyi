"""Type stub of the nswrist package (SI units: m, rad, s)."""

import os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

import numpy as np
import numpy.typing as npt

ArrayLike = npt.ArrayLike
Array = npt.NDArray[np.float64]

__version__: str

class Geometry:
    """The wrist layout: joints A_i (base frame), B_i (platform frame) in m, offsets o_i in m."""

    @staticmethod
    def default() -> Geometry:
        """The default layout."""
    @staticmethod
    def from_toml(path: Union[str, os.PathLike[str]]) -> Geometry:
        """Read a geometry TOML file; ValueError naming file, line and key."""
    def to_toml(self) -> str:
        """The geometry as TOML text."""
    @property
    def base_joints(self) -> Array:
        """A_1, A_2 in the base frame, m, shape (2, 3)."""
    @property
    def platform_joints(self) -> Array:
        """B_1, B_2 in the platform frame, m, shape (2, 3)."""
    @property
    def length_offsets(self) -> Array:
        """Encoder offsets o_1, o_2, m, shape (2,)."""

class Estimator:
    """Sensorless incremental forward kinematics (eqs. 6-7) from limb readings in m."""

    def __init__(self, initial: ArrayLike, geometry: Optional[Geometry] = ..., method: str = ...) -> None:
        """Start at (alpha, beta, gamma) rad; method "magnus" or "screw"."""
    def update(self, readings: ArrayLike) -> Array:
        """One pair of readings (m, shape (2,)) -> the estimate (rad, shape (3,))."""
    def track(self, readings: ArrayLike) -> Array:
        """Readings (m, shape (n, 2)) in time order -> estimates (rad, shape (n, 3))."""
    @property
    def euler(self) -> Array:
        """The current estimate (alpha, beta, gamma), rad."""
    @property
    def max_iterations_used(self) -> int:
        """The most Newton iterations any sample has needed."""
    @property
    def method(self) -> str:
        """"magnus" or "screw"."""

class Run:
    """A scenario run: trace columns, summary.json as a dict, resolved scenario TOML."""

    trace: Dict[str, npt.NDArray[Any]]
    summary: Dict[str, Any]
    scenario: str
    def __init__(
        self, trace: Dict[str, Any], summary: Dict[str, Any], scenario: str, _record: Any = ...
    ) -> None: ...
    def write(
        self, out: Union[str, os.PathLike[str]], *, trace_rate: Optional[float] = ...
    ) -> List[str]:
        """Write trace.csv, summary.json, scenario.toml, the figures and report.html into
        directory `out`: the bytes of `nswrist simulate --out DIR`. Returns the names."""
    def to_pandas(self) -> Any:
        """The trace as a pandas.DataFrame (needs pandas)."""

def ik(euler: ArrayLike, geometry: Optional[Geometry] = ...) -> Array:
    """Limb lengths (m, eq. 5) at (alpha, beta, gamma) rad: (3,) -> (2,), (n, 3) -> (n, 2)."""

def jacobian(euler: ArrayLike, geometry: Optional[Geometry] = ...) -> Tuple[Array, Array, Array]:
    """(N (eq. 11), D = diag(d1, d2, 1) in m, cond(D^-1 N)) at each pose."""

def to_chain(euler: ArrayLike) -> Array:
    """Chain state z = (alpha, sin beta, gamma) (eq. 17)."""

def from_chain(z: ArrayLike) -> Array:
    """(alpha, beta, gamma) = (z1, asin z2, z3), rad."""

def scenarios() -> Dict[str, str]:
    """Built-in scenario names and descriptions."""

def simulate(
    scenario: Union[str, os.PathLike[str], Mapping[str, Any]] = ...,
    overrides: Optional[Mapping[str, Any]] = ...,
    *,
    geometry: Optional[Geometry] = ...,
    true_geometry: Optional[Geometry] = ...,
    out: Optional[Union[str, os.PathLike[str]]] = ...,
    trace_rate: Optional[float] = ...,
    **set_keys: Any,
) -> Run:
    """Run a scenario (built-in name, file or dict) with dotted or `__` overrides; with
    `out`, also write its files there as `nswrist simulate --out` does."""

def plan(
    start: ArrayLike,
    goal: ArrayLike,
    time: Optional[float] = ...,
    objective: str = ...,
    rate: float = ...,
    geometry: Optional[Geometry] = ...,
    c: float = ...,
    v1_max: float = ...,
    v2_max: float = ...,
    a1_max: float = ...,
    a2_max: float = ...,
    margin: float = ...,
    stroke: Optional[Tuple[float, float]] = ...,
    limb_speed_max: Optional[float] = ...,
) -> Dict[str, Any]:
    """A rest-to-rest plan (time s, rates rad/s, lengths m): plan.json fields + "columns"."""

def calibrate(
    poses: ArrayLike,
    readings: ArrayLike,
    geometry: Optional[Geometry] = ...,
    max_std: float = ...,
    force: bool = ...,
) -> Dict[str, Any]:
    """Fit joints and offsets (m) to poses (rad, (n, 3)) and readings (m, (n, 2))."""

def validate(
    samples: int = ...,
    seed: int = ...,
    shard: Optional[Tuple[int, int]] = ...,
    scenario: str = ...,
    *,
    quick: bool = ...,
) -> Dict[str, Any]:
    """The validation report, or the partial result of shard (i, n)."""

def merge(partials: Iterable[Mapping[str, Any]]) -> Dict[str, Any]:
    """The report of the merged partials of every shard."""

def write_report(
    partials: Union[Mapping[str, Any], Iterable[Mapping[str, Any]]],
    out: Union[str, os.PathLike[str]],
) -> List[str]:
    """Write report.json, report.md, the figures and report.html into `out`; returns the file names."""

def workspace(
    geometry: Optional[Geometry] = ...,
    c: float = ...,
    grid: Tuple[int, int, int] = ...,
    samples: Optional[int] = ...,
    seed: int = ...,
    stroke: Tuple[float, float] = ...,
    thresholds: Iterable[float] = ...,
    shard: Optional[Tuple[int, int]] = ...,
    *,
    out: Optional[Union[str, os.PathLike[str]]] = ...,
) -> Dict[str, Any]:
    """Workspace maps (rad, m, m/s per rad/s) and report; a partial for a shard."""
    ...

def workspace_merge(
    partials: Iterable[Mapping[str, Any]],
    *,
    out: Optional[Union[str, os.PathLike[str]]] = ...,
) -> Dict[str, Any]:
    """The shards' partials merged into workspace()'s result."""
    ...

def design(
    c: float = ...,
    stroke: Tuple[float, float] = ...,
    *,
    base_radius: Tuple[float, float] = ...,
    base_height: Tuple[float, float] = ...,
    platform_radius: Tuple[float, float] = ...,
    platform_height: Tuple[float, float] = ...,
    angle: Tuple[float, float] = ...,
    symmetry: str = ...,
    min_separation: float = ...,
    min_clearance: float = ...,
    max_home_condition: float = ...,
    target: float = ...,
    objective: str = ...,
    weights: Optional[Tuple[float, float, float]] = ...,
    seed: int = ...,
    particles: int = ...,
    iterations: int = ...,
    polish: int = ...,
    search_grid: Tuple[int, int, int] = ...,
    check_grid: Tuple[int, int, int] = ...,
    pareto: Optional[str] = ...,
    pareto_points: int = ...,
) -> Dict[str, Any]:
    """The optimal layout (lengths m, angles rad) with its figures and geometry_toml."""
    ...
