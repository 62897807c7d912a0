"""nswrist: the nS-2SPU underactuated parallel wrist from Python, with NumPy arrays.

Kinematics (eqs. 5-11 of "Motion Control of an Underactuated Parallel Robot with First
Order Nonholonomic Constraint"), closed-loop simulation, planning, calibration and the
Monte Carlo validation, computed by the same Rust libraries as the ``nswrist`` CLI, so
the numbers are the CLI's bit for bit. Units are SI: metres, radians, seconds.

Bad input raises ``ValueError`` with the CLI's one-line message; the GIL is released
during runs, so threads and Dask workers run in parallel.
"""

from __future__ import annotations

import json as _json
import os as _os
from typing import Any, Dict, Iterable, List, Mapping, Optional, Tuple, Union

from ._nswrist import (
    Estimator,
    Geometry,
    calibrate,
    from_chain,
    ik,
    jacobian,
    plan,
    to_chain,
)
from . import _nswrist

__all__ = [
    "Estimator",
    "Geometry",
    "Run",
    "calibrate",
    "design",
    "from_chain",
    "ik",
    "jacobian",
    "merge",
    "plan",
    "scenarios",
    "workspace",
    "workspace_merge",
    "simulate",
    "to_chain",
    "validate",
    "write_report",
]

__version__ = "0.1.0"


class Run:
    """One scenario run, as ``nswrist simulate`` writes it.

    Attributes:
        trace: the columns of trace.csv as NumPy arrays, named as in its header
            (``t`` in s, angles in rad, rates in rad/s, limb lengths in m, limb rates
            in m/s; ``stage`` as integers when the controller has stages). On the
            robot plant with ``sensor.fk = "predictive"`` or imperfect devices
            (``sensor.dropout``, ``actuator.lag``, ...) also the estimator's status:
            the fault flags ``reading_missing``, ``outlier_rejected`` and
            ``estimate_lost`` as bools, ``prediction_only`` (samples in a row without
            a correction) as integers and ``uncertainty`` in rad. With the
            drive-fault guard (``actuator.guard``) its status: ``drive_fault`` as
            bools, ``failed_limb`` (1 or 2, 0: none) as integers and
            ``drive_residual`` in m.
        summary: summary.json as a dict (its ``estimation`` entry counts the faults:
            ``readings_missing``, ``outliers_rejected``, ``longest_prediction_only``,
            ``estimate_lost``, ...; ``drive_fault_time`` is the time, s, the guard
            held the drives).
        scenario: the resolved scenario (every key explicit) as TOML text, as
            scenario.toml.
    """

    __slots__ = ("trace", "summary", "scenario", "_record")

    def __init__(
        self,
        trace: Dict[str, Any],
        summary: Dict[str, Any],
        scenario: str,
        _record: Any = None,
    ) -> None:
        self.trace = trace
        self.summary = summary
        self.scenario = scenario
        self._record = _record

    def write(
        self, out: Union[str, "_os.PathLike[str]"], *, trace_rate: Optional[float] = None
    ) -> List[str]:
        """Write the run's files into directory ``out``, the same bytes as
        ``nswrist simulate --out DIR`` (``--trace-rate`` as ``trace_rate``, rows per
        second of trace.csv): trace.csv, summary.json, scenario.toml, states.svg,
        inputs.svg, report.html and, on the robot plant, robot.svg. Returns their names.

        The files are made from ``trace`` as it is now and from the run's own summary
        and scenario; all appear together at the end, or none (an unsafe target, a
        symlink say, raises ValueError; a failed write OSError, and leaves nothing).
        Only a Run made by ``simulate()`` in this process can be written (an unpickled
        one has lost its record: run it again with ``simulate(..., out=DIR)``).
        """
        if self._record is None:
            raise ValueError(
                "Run.write: this Run was not made by simulate() in this process; "
                "use simulate(..., out=DIR)"
            )
        return _nswrist.write_run(
            self._record, self.trace, _os.fspath(out), _rate(trace_rate)
        )

    def __reduce__(self) -> Any:
        # The record is Rust data that does not pickle; the rest does.
        return (Run, (self.trace, self.summary, self.scenario))

    def to_pandas(self) -> Any:
        """The trace as a ``pandas.DataFrame`` (columns in trace.csv's order).

        Raises ImportError when pandas is not installed.
        """
        import pandas

        return pandas.DataFrame(self.trace)

    def __repr__(self) -> str:
        s = self.summary
        return (
            f"Run(scenario={s.get('scenario')!r}, stop_reason={s.get('stop_reason')!r}, "
            f"t_end={s.get('t_end')!r}, rows={len(self.trace.get('t', ()))})"
        )


def _override_text(value: Any, name: str) -> str:
    """A Python value as the text of a ``--set KEY=VALUE``; ``name`` is how the caller
    wrote the key, for the message."""
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, (int, float)):
        return repr(value) if isinstance(value, float) else str(int(value))
    if isinstance(value, str):
        return value
    if isinstance(value, (list, tuple)):
        return "[" + ", ".join(_override_text(v, name) for v in value) + "]"
    try:  # NumPy scalars and 0-d arrays
        return _override_text(value.item(), name)
    except AttributeError:
        raise ValueError(
            f"{name}: a {type(value).__name__} is not a scenario value "
            "(give a number, a string, a bool or a list)"
        ) from None


def scenarios() -> Dict[str, str]:
    """The built-in scenarios: name -> one-line description (``nswrist scenarios``)."""
    return {name: about for name, about, _ in _nswrist.builtin_scenarios()}


def simulate(
    scenario: Union[str, "_os.PathLike[str]", Mapping[str, Any]] = "paper-smc",
    overrides: Optional[Mapping[str, Any]] = None,
    *,
    geometry: Optional[Geometry] = None,
    true_geometry: Optional[Geometry] = None,
    out: Optional[Union[str, "_os.PathLike[str]"]] = None,
    trace_rate: Optional[float] = None,
    **set_keys: Any,
) -> Run:
    """Run a closed-loop scenario, as ``nswrist simulate``, and return its ``Run``.

    Args:
        scenario: a built-in name (see ``scenarios()``), a path to a scenario TOML file,
            or a dict with the TOML file's structure.
        overrides: dotted scenario keys and values, as ``--set KEY=VALUE``
            (e.g. ``{"controller.z2_star": "auto"}``); see ``nswrist scenarios --keys``
            for every key with its unit.
        geometry: the layout the estimator and controller use (``--geometry``).
        true_geometry: the wrist as built, robot plant (``--true-geometry``).
        out: also write the run's files into this directory as the run streams, as
            ``nswrist simulate --out DIR`` does (see ``Run.write``).
        trace_rate: with ``out``, rows of trace.csv per second of simulated time
            (``--trace-rate``); the returned trace keeps every sample.
        **set_keys: more overrides, with ``__`` for the dots:
            ``controller__z2_star="auto"``.

    Raises ValueError naming the key, and its line or override, when the scenario is
    refused. The GIL is released during the run.
    """
    pairs: List[Tuple[str, str]] = []
    # Each override's name as the caller wrote it, for the messages.
    origins: List[Tuple[str, str]] = []
    given = [(str(k), v, f"overrides[{str(k)!r}]") for k, v in (overrides or {}).items()]
    given += [(k.replace("__", "."), v, k) for k, v in set_keys.items()]
    for key, value, name in given:
        text = _override_text(value, name)
        pairs.append((key, text))
        origins.append((f"--set {key}={text}", f"{name}={value!r}"))
    if isinstance(scenario, Mapping):
        spec, table = None, _json.dumps(scenario, allow_nan=False)
    elif isinstance(scenario, (str, _os.PathLike)):
        spec, table = _os.fspath(scenario), None
    else:
        raise ValueError(
            f"scenario: a {type(scenario).__name__} is not a name, a path or a dict"
        )
    try:
        trace, summary, resolved, record = _nswrist.run_scenario(
            spec,
            table,
            pairs,
            geometry,
            true_geometry,
            None if out is None else _os.fspath(out),
            _rate(trace_rate),
        )
    except ValueError as e:
        raise ValueError(_python_origin(str(e), origins)) from None
    return Run(trace, _json.loads(summary), resolved, record)


def _python_origin(message: str, origins: List[Tuple[str, str]]) -> str:
    """The message with an override's CLI form (``--set controller.k1=-1``) replaced by
    the Python the caller wrote (``controller__k1=-1``)."""
    for cli, python in origins:
        if message.startswith(cli + ":"):
            return python + message[len(cli):]
    return message


def _rate(trace_rate: Any) -> Optional[float]:
    """``trace_rate`` as a float (or None), refused when it is not a number."""
    if trace_rate is None:
        return None
    if isinstance(trace_rate, bool):
        raise ValueError(f"trace_rate: expected rows per second, got {trace_rate!r}")
    try:
        return float(trace_rate)
    except (TypeError, ValueError):
        raise ValueError(
            f"trace_rate: expected rows per second, got {trace_rate!r}"
        ) from None


def validate(
    samples: int = 2000,
    seed: int = 1,
    shard: Optional[Tuple[int, int]] = None,
    scenario: str = "paper-smc",
    *,
    quick: bool = False,
) -> Dict[str, Any]:
    """The Monte Carlo validation of every claim, as ``nswrist validate``.

    Args:
        samples: Monte Carlo trials per check (at least 1).
        seed: the seed; the same seed gives the same result whatever the thread count.
        shard: ``(i, n)`` runs shard i of n (0 <= i < n) and returns the *partial*
            result (the JSON of ``--shard I/N``), for ``merge``.
        scenario: the base scenario, a built-in name or a file.
        quick: the ``--quick`` setting (a coarser map), for smoke runs.

    Returns the report (report.json as a dict) of the whole run, or a partial result
    for a shard. The GIL is released while the trials run.
    """
    partial = _nswrist.validate_partial(
        _count("samples", samples),
        _count("seed", seed, least=0),
        None if shard is None else _shard(shard),
        _os.fspath(scenario),
        bool(quick),
    )
    if shard is not None:
        return _json.loads(partial)
    return _json.loads(_nswrist.report_of([partial]))


def merge(partials: Iterable[Mapping[str, Any]]) -> Dict[str, Any]:
    """Merge the partial results of every shard into the report of one run
    (``nswrist validate merge``); raises ValueError when a shard is missing or the
    partials do not belong together."""
    return _json.loads(_nswrist.report_of(_partial_texts(partials)))


def write_report(
    partials: Union[Mapping[str, Any], Iterable[Mapping[str, Any]]],
    out: Union[str, "_os.PathLike[str]"],
) -> List[str]:
    """Write report.json, report.md, the SVG figures and report.html of the merged partials into
    directory ``out``, the same bytes as ``nswrist validate`` / ``cargo xtask validate``
    writes; returns the file names."""
    if isinstance(partials, Mapping):
        partials = [partials]
    return _nswrist.write_report_files(_partial_texts(partials), _os.fspath(out))


def _partial_texts(partials: Iterable[Mapping[str, Any]]) -> List[str]:
    texts = []
    for k, p in enumerate(partials):
        if not isinstance(p, Mapping):
            raise ValueError(f"partials[{k}]: expected a dict, got {type(p).__name__}")
        texts.append(_json.dumps(p))
    return texts


def _count(name: str, value: Any, least: int = 1) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        try:
            value = value.__index__()
        except AttributeError:
            raise ValueError(f"{name}: expected a whole number, got {value!r}") from None
    if value < least or value >= 2**64:
        raise ValueError(f"{name}: {value} must be a whole number >= {least}")
    return int(value)


def _shard(shard: Any) -> Tuple[int, int]:
    try:
        i, n = shard
    except (TypeError, ValueError):
        raise ValueError(f"shard: expected (index, count), got {shard!r}") from None
    return _count("shard index", i, least=0), _count("shard count", n, least=0)


def workspace(
    geometry: Optional[Geometry] = None,
    c: float = 1.0,
    grid: Tuple[int, int, int] = (41, 41, 37),
    samples: Optional[int] = None,
    seed: int = 1,
    stroke: Tuple[float, float] = (0.15, 0.6),
    thresholds: Iterable[float] = (50.0, 100.0, 1e3, 1e6),
    shard: Optional[Tuple[int, int]] = None,
    *,
    out: Optional[Union[str, "_os.PathLike[str]"]] = None,
) -> Dict[str, Any]:
    """The workspace analysis of ``nswrist workspace``: cond(D^-1 N), the FK Newton
    matrix's condition, the limb lengths against the stroke and the limb speed needed for
    a unit rotation rate, over |alpha|, |beta| <= c and gamma in [-pi, pi].

    Args:
        geometry: the wrist (the default layout when None).
        c: the workspace bound, rad.
        grid: points on the alpha, beta and gamma axes, both ends included.
        samples: instead of the grid, this many random poses seeded by ``seed``.
        stroke: the actuator stroke (min, max), m.
        thresholds: condition numbers whose shares are reported.
        shard: ``(i, n)`` computes poses k = i (mod n) only and returns that *partial*
            result (the JSON of ``--shard I/N``), for ``workspace_merge``.
        out: a directory to write the files of ``nswrist workspace --out`` into (the
            same bytes: report.json, map.csv, singular.csv, geometry.toml, the SVG maps,
            workspace.html), all together, never through a symlink.

    Returns ``{"report": report.json as a dict, "poses": (n, 3), "condition": ...,
    "fk_condition", "det", "d1", "d2", "speed", "clearance"}``, each map of shape
    (gamma, beta, alpha) on a grid and (n,) for a sample; or the partial for a shard.
    The GIL is released while the poses are computed.
    """
    partial = _nswrist.workspace_partial(
        geometry,
        float(c),
        tuple(_count("grid", n, least=0) for n in _triple("grid", grid)),
        None if samples is None else _count("samples", samples, least=0),
        _count("seed", seed, least=0),
        _pair("stroke", stroke),
        [float(t) for t in thresholds],
        None if shard is None else _shard(shard),
    )
    if shard is not None:
        return _json.loads(partial)
    return _workspace_result([partial], out)


def workspace_merge(
    partials: Iterable[Mapping[str, Any]],
    *,
    out: Optional[Union[str, "_os.PathLike[str]"]] = None,
) -> Dict[str, Any]:
    """Merge the partial results of every shard (``nswrist workspace merge``) into what
    ``workspace`` returns for the whole; raises ValueError when a shard is missing or the
    partials belong to different analyses or wrists."""
    return _workspace_result(_partial_texts(partials), out)


def _workspace_result(texts: List[str], out: Any) -> Dict[str, Any]:
    report, arrays = _nswrist.workspace_result(texts, None if out is None else _os.fspath(out))
    result: Dict[str, Any] = {"report": _json.loads(report)}
    result.update(dict(arrays))
    return result


def design(
    c: float = 1.0,
    stroke: Tuple[float, float] = (0.15, 0.6),
    *,
    base_radius: Tuple[float, float] = (0.05, 0.4),
    base_height: Tuple[float, float] = (-0.4, 0.1),
    platform_radius: Tuple[float, float] = (0.02, 0.3),
    platform_height: Tuple[float, float] = (-0.1, 0.3),
    angle: Tuple[float, float] = (0.0, 3.141592653589793),
    symmetry: str = "mirror",
    min_separation: float = 0.05,
    min_clearance: float = 0.03,
    max_home_condition: float = 10.0,
    target: float = 50.0,
    objective: str = "condition",
    weights: Optional[Tuple[float, float, float]] = None,
    seed: int = 1,
    particles: int = 48,
    iterations: int = 120,
    polish: int = 300,
    search_grid: Tuple[int, int, int] = (13, 13, 19),
    check_grid: Tuple[int, int, int] = (41, 41, 37),
    pareto: Optional[str] = None,
    pareto_points: int = 5,
) -> Dict[str, Any]:
    """The optimal joint layout of ``nswrist design`` (same keywords as its flags): a
    seeded particle swarm and a Nelder-Mead polish minimise the worst cond(D^-1 N) over
    the workspace (or, with ``objective="mix"``, ``weights`` of log10 of it, the share of
    the stroke used and the speed needed, default (1, 1, 1), normalised to sum 1), under
    the stroke, the joint separation, the limbs' clearance from O and the home
    condition. ``pareto="stroke"`` or ``"speed"`` adds a front of ``pareto_points``
    weighted searches (``result["pareto"]["points"]``, each marked ``on_front``).

    Returns the design as ``nswrist design --json`` prints it, a dict (``solved``,
    ``geometry``, ``figures`` beside ``default_figures``, ``report``, ``pareto``, ...),
    plus ``"geometry_toml"``: the file ``simulate --geometry`` and ``validate --geometry``
    take. The same seed gives the same design, bit for bit, whatever the thread count.
    """
    if weights is not None and objective != "mix":
        raise ValueError(f'weights: the weights apply to objective="mix" only (the objective is {objective!r})')
    text, toml = _nswrist.design_json(
        float(c),
        _pair("stroke", stroke),
        [
            _pair("base_radius", base_radius),
            _pair("base_height", base_height),
            _pair("platform_radius", platform_radius),
            _pair("platform_height", platform_height),
            _pair("angle", angle),
        ],
        str(symmetry),
        float(min_separation),
        float(min_clearance),
        float(max_home_condition),
        float(target),
        str(objective),
        tuple(float(w) for w in _triple("weights", (1.0, 1.0, 1.0) if weights is None else weights)),
        _count("seed", seed, least=0),
        _count("particles", particles, least=0),
        _count("iterations", iterations, least=0),
        _count("polish", polish, least=0),
        tuple(_count("search_grid", n, least=0) for n in _triple("search_grid", search_grid)),
        tuple(_count("check_grid", n, least=0) for n in _triple("check_grid", check_grid)),
        None if pareto is None else str(pareto),
        _count("pareto_points", pareto_points, least=0),
    )
    result = _json.loads(text)
    result["geometry_toml"] = toml
    return result


def _pair(name: str, value: Any) -> Tuple[float, float]:
    try:
        a, b = value
        return float(a), float(b)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected two numbers (min, max), got {value!r}") from None


def _triple(name: str, value: Any) -> Tuple[Any, Any, Any]:
    try:
        a, b, c = value
        return a, b, c
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected three values, got {value!r}") from None
