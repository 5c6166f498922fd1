"""Design of the pneumatic weight compensation (method section 7, Eq. 26-29).

Design variables ``x = (Rb, Rp, Fp)``: the radii (m) of the pneumatic joint circles on the
base and on the platform and the constant pneumatic force (N, + pushing). The cost of a
candidate is computed from the six electric actuator forces ``f`` (N, + pushing) along
one or more trajectories (Eq. 26-28)::

    cost = w1 |Fmax / F_N| + w2 |Fave / Fbar_N|,   F_N = m_payload |g|,  Fbar_N = F_N / 2

with two explicit readings of Fmax and Fave (:class:`Interpretation`):

- ``critical_leg`` (default): the critical leg c is the leg with the largest peak
  ``max_t |f_c(t)|``; ``Fmax = max_t |f_c(t)|`` and ``Fave = |mean_t f_c(t)|``.
- ``max_over_legs``: ``Fmax = max_i max_t |f_i(t)|`` and ``Fave = max_i |mean_t f_i(t)|``
  (the legs need not be the same one).

Fmax is a peak *magnitude*: a too-large Fp that makes the legs pull hard is penalised
exactly like a too-small one that leaves them pushing hard; ``|mean|`` is smallest for a
force profile symmetric about zero (fully reversed loading, the best for fatigue).
Several trajectories: the cost is the worst case, ``max_k cost_k`` (the terms of each
trajectory are reported too).

The optimizer is pymoo's GA (single objective) or NSGA-II on the two ratios
(``Fmax/F_N``, ``Fave/Fbar_N``) for the Pareto front. Candidate forces come from
:class:`stewart_pin.pwcs_eval.PwcsEvaluator` (everything that does not depend on the
candidate is computed once), for the whole population at once, in batches of
``batch_size`` candidates: in-process, in a process pool, or on a Dask cluster; the
batches are the same in every case, so every executor gives the same result bit for bit.

Checkpoints: after each generation the pymoo algorithm object (dill) is written
atomically to ``checkpoint_<stage>.pkl`` with a header holding a hash of the settings
that determine the result (robot, trajectories, seed, population, bounds,
interpretation, weights, batch size); the number of generations is not part of it, so a
run can be resumed to more generations. The algorithm carries its own random generator
(pymoo 0.6.2 ``algorithm.random_state``), so a resumed run reaches the same result as an
uninterrupted one with the same seed.
"""

from __future__ import annotations

import enum
import hashlib
import json
import math
import platform
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Callable, Mapping, Sequence

import numpy as np
from pymoo.core.problem import Problem

from .errors import OptimizationError
from .forces import actuator_forces
from .model import StewartRobot, load
from .params import DOF_NAMES, RobotParams, params_to_dict
from .pwcs_eval import PwcsEvaluator, candidate_params
from .trajectory import Trajectory, standard_trajectories

__all__ = [
    "Interpretation",
    "Executor",
    "Bounds",
    "DEFAULT_BOUNDS",
    "payload_weight",
    "cost_terms",
    "population_costs",
    "critical_trajectory",
    "reference_forces",
    "optimize_pwcs",
    "OptimizationResult",
    "write_result",
]

CHECKPOINT_MAGIC = b"STEWART-PIN-CHECKPOINT 1\n"
STAGES = ("ga", "pareto")


class Interpretation(str, enum.Enum):
    """How Fmax and Fave of Eq. 27-28 are read (see the module docstring)."""

    CRITICAL_LEG = "critical_leg"
    MAX_OVER_LEGS = "max_over_legs"


class Executor(str, enum.Enum):
    """Where candidate batches are evaluated."""

    LOCAL = "local"
    DASK = "dask"


def _enum(cls, value, what: str):
    try:
        return cls(value)
    except ValueError:
        raise OptimizationError(
            f"{what}: must be one of {', '.join(v.value for v in cls)}, got {value!r}") from None


@dataclass(frozen=True)
class Bounds:
    """Box bounds of the design variables (Eq. 29): ``(lo, hi)`` each, Rb and Rp in m,
    force in N."""

    rb: tuple[float, float] = (1.20, 1.70)
    rp: tuple[float, float] = (0.45, 1.35)
    force: tuple[float, float] = (10000.0, 15000.0)

    def __post_init__(self) -> None:
        for name in ("rb", "rp", "force"):
            pair = getattr(self, name)
            try:
                lo, hi = (float(v) for v in pair)
            except (TypeError, ValueError):
                raise OptimizationError(f"bounds.{name}: must be two numbers (lo, hi), got {pair!r}") from None
            if not (math.isfinite(lo) and math.isfinite(hi)):
                raise OptimizationError(f"bounds.{name}: must be finite, got [{lo:g}, {hi:g}]")
            if lo >= hi:
                raise OptimizationError(f"bounds.{name}: lower bound must be < upper bound, "
                                        f"got [{lo:g}, {hi:g}]")
            if name == "force" and lo < 0:
                raise OptimizationError(f"bounds.force: must be >= 0 N (pushing), got [{lo:g}, {hi:g}]")
            if name != "force" and lo <= 0:
                raise OptimizationError(f"bounds.{name}: radii must be > 0 m, got [{lo:g}, {hi:g}]")
            object.__setattr__(self, name, (lo, hi))

    @property
    def lower(self) -> np.ndarray:
        return np.array([self.rb[0], self.rp[0], self.force[0]])

    @property
    def upper(self) -> np.ndarray:
        return np.array([self.rb[1], self.rp[1], self.force[1]])

    def as_dict(self) -> dict[str, list[float]]:
        return {"rb": list(self.rb), "rp": list(self.rp), "force": list(self.force)}


DEFAULT_BOUNDS = Bounds()


def _as_bounds(bounds) -> Bounds:
    if bounds is None:
        return DEFAULT_BOUNDS
    if isinstance(bounds, Bounds):
        return bounds
    if isinstance(bounds, Mapping):
        unknown = set(bounds) - {"rb", "rp", "force"}
        if unknown:
            raise OptimizationError(f"bounds: unknown variable {sorted(unknown)[0]!r}; allowed: rb, rp, force")
        return Bounds(**bounds)
    raise OptimizationError(f"bounds: must be a Bounds or a dict, got {type(bounds).__name__}")


def payload_weight(params: RobotParams) -> float:
    """F_N of Eq. 27: payload mass x |g| (N)."""
    return float(params.payload.mass * np.linalg.norm(params.gravity))


# ------------------------------------------------------------------------ cost (Eq. 26-28)
def _terms(F: np.ndarray, interpretation: Interpretation):
    """Fmax (M,), Fave (M,) and the critical leg index (M,) of forces F (M, N, 6)."""
    peak = np.max(np.abs(F), axis=1)  # (M, 6)
    mean = F.mean(axis=1)  # (M, 6)
    leg = np.argmax(peak, axis=1)
    rows = np.arange(F.shape[0])
    if interpretation is Interpretation.CRITICAL_LEG:
        return peak[rows, leg], np.abs(mean[rows, leg]), leg
    return peak.max(axis=1), np.abs(mean).max(axis=1), leg


def population_costs(forces: Sequence[np.ndarray], F_N: float, w1: float = 0.5, w2: float = 0.5,
                     interpretation: str | Interpretation = Interpretation.CRITICAL_LEG) -> dict[str, np.ndarray]:
    """Vectorized Eq. 26-28 for M candidates.

    ``forces``: per trajectory an array (M, N_k, 6) of electric actuator forces (N).
    Returns arrays: ``cost`` (M,) (worst case over trajectories), ``fmax_ratio`` and
    ``fave_ratio`` (M,) (max over trajectories of Fmax/F_N and Fave/Fbar_N: the two
    objectives of the Pareto study), and per trajectory (M, K): ``cost_k``, ``fmax_k``,
    ``fave_k`` (N), ``leg_k`` (0-based critical leg).
    """
    interp = _enum(Interpretation, interpretation, "interpretation")
    fbar = F_N / 2.0
    fm, fa, lg = zip(*(_terms(np.asarray(F, dtype=float), interp) for F in forces))
    fmax_k, fave_k, leg_k = np.stack(fm, 1), np.stack(fa, 1), np.stack(lg, 1)
    cost_k = w1 * np.abs(fmax_k / F_N) + w2 * np.abs(fave_k / fbar)
    return {"cost": cost_k.max(axis=1), "fmax_ratio": (fmax_k / F_N).max(axis=1),
            "fave_ratio": (fave_k / fbar).max(axis=1), "cost_k": cost_k, "fmax_k": fmax_k,
            "fave_k": fave_k, "leg_k": leg_k}


def cost_terms(forces: np.ndarray | Sequence[np.ndarray], payload_weight: float, w1: float = 0.5,
               w2: float = 0.5, interpretation: str | Interpretation = Interpretation.CRITICAL_LEG,
               names: Sequence[str] | None = None) -> dict[str, Any]:
    """Cost of Eq. 26 and its terms for one design.

    ``forces``: electric actuator forces (N, 6) in N (+ pushing), or a list of such arrays,
    one per trajectory (worst-case aggregation: cost = max over trajectories).
    ``payload_weight``: F_N (N), > 0. Returns a JSON-ready dict: ``cost``, ``fmax`` and
    ``fave`` (N), ``fmax_ratio`` = Fmax/F_N, ``fave_ratio`` = Fave/Fbar_N,
    ``critical_leg`` (1-based), ``worst_trajectory`` (index or name), ``F_N``,
    ``Fbar_N``, ``w1``, ``w2``, ``interpretation`` and ``per_trajectory`` (the same terms
    per trajectory).
    """
    interp = _enum(Interpretation, interpretation, "interpretation")
    if not (isinstance(payload_weight, (int, float, np.floating)) and payload_weight > 0):
        raise OptimizationError(f"payload_weight: must be > 0 N, got {payload_weight!r}")
    for w, name in ((w1, "w1"), (w2, "w2")):
        if not (math.isfinite(w) and w >= 0):
            raise OptimizationError(f"{name}: must be a finite number >= 0, got {w!r}")
    single = isinstance(forces, np.ndarray) and forces.ndim == 2
    arrays = [forces] if single else list(forces)
    if not arrays:
        raise OptimizationError("forces: at least one trajectory is needed")
    for k, F in enumerate(arrays):
        F = np.asarray(F)
        if F.ndim != 2 or F.shape[1] != 6 or F.shape[0] < 1:
            raise OptimizationError(f"forces[{k}]: must have shape (N, 6), got {list(F.shape)}")
    names = list(names) if names is not None else list(range(len(arrays)))
    pc = population_costs([np.asarray(F, float)[None] for F in arrays], float(payload_weight),
                          w1, w2, interp)
    per = []
    for k, name in enumerate(names):
        per.append({"trajectory": name, "cost": float(pc["cost_k"][0, k]),
                    "fmax": float(pc["fmax_k"][0, k]), "fave": float(pc["fave_k"][0, k]),
                    "fmax_ratio": float(pc["fmax_k"][0, k] / payload_weight),
                    "fave_ratio": float(pc["fave_k"][0, k] / (payload_weight / 2)),
                    "critical_leg": int(pc["leg_k"][0, k]) + 1})
    worst = int(np.argmax(pc["cost_k"][0]))
    return {"cost": float(pc["cost"][0]), **{k: per[worst][k] for k in
            ("fmax", "fave", "fmax_ratio", "fave_ratio", "critical_leg")},
            "worst_trajectory": names[worst], "F_N": float(payload_weight),
            "Fbar_N": float(payload_weight) / 2, "w1": float(w1), "w2": float(w2),
            "interpretation": interp.value, "per_trajectory": per}


# ------------------------------------------------------------------ trajectory helpers
def critical_trajectory(robot: StewartRobot, sample_rate: float = 1000.0) -> tuple[str, list[dict[str, Any]]]:
    """The study's critical trajectory: the standard trajectory with the largest
    |electric actuator force| without the PWCS; returns (name, ranking)."""
    from .forces import actuator_forces

    trajs = standard_trajectories(robot.params.workspace, sample_rate)
    rows = []
    for name, tr in trajs.items():
        f = actuator_forces(robot, tr, "analytic", pwcs=False).actuator_forces
        rows.append({"trajectory": name, "peak_abs_force": float(np.abs(f).max())})
    rows.sort(key=lambda r: -r["peak_abs_force"])
    return rows[0]["trajectory"], rows


def _resolve_trajectories(robot, trajectories, sample_rate) -> tuple[list[Trajectory], list[dict] | None]:
    from .trajectory import resolve_trajectory

    if trajectories is None or (not isinstance(trajectories, (str, Trajectory)) and len(trajectories) == 0):
        name, ranking = critical_trajectory(robot, sample_rate)
        return [resolve_trajectory(name, robot.params.workspace, sample_rate)], ranking
    if isinstance(trajectories, (str, Trajectory)):
        trajectories = [trajectories]
    out = []
    for t in trajectories:
        out.append(t if isinstance(t, Trajectory) else
                   resolve_trajectory(str(t), robot.params.workspace, sample_rate))
    return out, None


def _trajectory_digest(tr: Trajectory) -> str:
    h = hashlib.sha256()
    for a in (tr.times, tr.X, tr.Xdot, tr.Xddot):
        h.update(np.ascontiguousarray(a, dtype=np.float64).tobytes())
    return h.hexdigest()[:16]


def _jsonable(obj):
    if isinstance(obj, Mapping):
        return {str(k): _jsonable(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [_jsonable(v) for v in obj]
    if isinstance(obj, np.ndarray):
        return obj.tolist()
    if isinstance(obj, np.generic):
        return obj.item()
    return obj


def _settings_hash(settings: Mapping[str, Any]) -> str:
    text = json.dumps(_jsonable(settings), sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(text.encode()).hexdigest()


# ---------------------------------------------------------------------- executors
_WORKER_CACHE: dict[tuple[str, int], Any] = {}
_WORKER_LOCK = threading.Lock()


def _build_evaluator(spec: Mapping[str, Any]) -> PwcsEvaluator:
    return PwcsEvaluator(load(spec["params"]), spec["trajectories"])


def _cached_evaluator(spec: Mapping[str, Any]):
    """One evaluator per (spec key, thread) in this process (Dask workers, pools)."""
    key = (spec["key"], threading.get_ident())
    with _WORKER_LOCK:
        ev = _WORKER_CACHE.get(key)
    if ev is None:
        ev = _build_evaluator(spec)
        with _WORKER_LOCK:
            _WORKER_CACHE[key] = ev
    return ev


def _batch_objectives(ev, X: np.ndarray, theta: float, F_N: float, w1: float, w2: float,
                      interpretation: str) -> np.ndarray:
    """(M, 3): cost, Fmax/F_N, Fave/Fbar_N of the candidates X (M, 3)."""
    X = np.asarray(X, float)
    forces = ev.electric_forces(X[:, 0], X[:, 1], X[:, 2], np.full(len(X), theta))
    pc = population_costs(forces, F_N, w1, w2, interpretation)
    return np.column_stack([pc["cost"], pc["fmax_ratio"], pc["fave_ratio"]])


def _remote_batch(spec, X, theta, F_N, w1, w2, interpretation):
    return _batch_objectives(_cached_evaluator(spec), X, theta, F_N, w1, w2, interpretation)


_POOL_SPEC: dict[str, Any] = {}


def _init_pool(spec) -> None:
    _POOL_SPEC["spec"] = spec
    _cached_evaluator(spec)  # build once per process


def _pool_batch(X, theta, F_N, w1, w2, interpretation):
    return _remote_batch(_POOL_SPEC["spec"], X, theta, F_N, w1, w2, interpretation)


class _Runner:
    """Evaluates candidate batches: in-process, in a process pool or on Dask."""

    def __init__(self, spec: dict[str, Any], cost_args: tuple, batch_size: int, executor: Executor,
                 workers: int, scheduler: str | None):
        self.spec, self.cost_args, self.batch_size = spec, cost_args, batch_size
        self.executor, self.workers, self.scheduler = executor, workers, scheduler
        self._local = None
        self._pool = None
        self._client = None
        self._cluster = None
        self._spec_future = None
        self.n_evaluated = 0
        self.eval_time = 0.0

    def start(self, evaluator=None) -> "_Runner":
        if self.executor is Executor.DASK:
            try:
                from dask.distributed import Client, LocalCluster
            except ImportError:  # pragma: no cover
                raise OptimizationError("executor dask: needs dask[distributed] (pip install 'dask[distributed]')") from None
            if self.scheduler:
                try:
                    self._client = Client(self.scheduler, timeout=10)
                except Exception as exc:  # noqa: BLE001
                    raise OptimizationError(f"scheduler: cannot connect to {self.scheduler!r}: "
                                            f"{str(exc).splitlines()[0] if str(exc) else type(exc).__name__}") from None
            else:
                self._cluster = LocalCluster(n_workers=max(1, self.workers), threads_per_worker=1,
                                             processes=True, dashboard_address=":0")
                self._client = Client(self._cluster)
            self._spec_future = self._client.scatter(self.spec, broadcast=True)
        elif self.workers > 1:
            import multiprocessing as mp
            from concurrent.futures import ProcessPoolExecutor

            self._pool = ProcessPoolExecutor(self.workers, mp_context=mp.get_context("fork"),
                                             initializer=_init_pool, initargs=(self.spec,))
        else:
            self._local = evaluator if evaluator is not None else _build_evaluator(self.spec)
        return self

    def close(self) -> None:
        if self._pool is not None:
            self._pool.shutdown(cancel_futures=True)
        if self._client is not None:
            self._client.close()
        if self._cluster is not None:
            self._cluster.close()
        self._pool = self._client = self._cluster = None

    def __call__(self, X: np.ndarray) -> np.ndarray:
        t0 = time.perf_counter()
        X = np.asarray(X, float)
        batches = [X[i:i + self.batch_size] for i in range(0, len(X), self.batch_size)]
        if self._client is not None:
            futs = [self._client.submit(_remote_batch, self._spec_future, b, *self.cost_args, pure=False)
                    for b in batches]
            parts = self._client.gather(futs)
        elif self._pool is not None:
            futs = [self._pool.submit(_pool_batch, b, *self.cost_args) for b in batches]
            parts = [f.result() for f in futs]
        else:
            parts = [_batch_objectives(self._local, b, *self.cost_args) for b in batches]
        self.n_evaluated += len(X)
        self.eval_time += time.perf_counter() - t0
        return np.vstack(parts)


class PwcsProblem(Problem):
    """(Rb, Rp, Fp) -> cost (GA, ``n_obj=1``) or (Fmax/F_N, Fave/Fbar_N) (NSGA-II,
    ``n_obj=2``), vectorized over the population. ``runner`` (the evaluator side) is not
    serialized with checkpoints; it is re-attached on resume."""

    def __init__(self, bounds: Bounds, n_obj: int, runner):
        super().__init__(n_var=3, n_obj=n_obj, xl=bounds.lower, xu=bounds.upper,
                         exclude_from_serialization=["runner"])
        self.runner = runner

    def _evaluate(self, X, out, *args, **kwargs):
        obj = self.runner(X)
        out["F"] = obj[:, :1] if self.n_obj == 1 else obj[:, 1:]


def _make_problem(bounds: Bounds, n_obj: int, runner) -> PwcsProblem:
    return PwcsProblem(bounds, n_obj, runner)


# ---------------------------------------------------------------------- checkpoints
def _checkpoint_path(folder: Path, stage: str) -> Path:
    return Path(folder) / f"checkpoint_{stage}.pkl"


def _write_checkpoint(path: Path, settings: dict, stage: str, payload: dict) -> None:
    import dill

    from ._io import atomic_path

    blob = dill.dumps(payload)
    header = {"settings_hash": _settings_hash(settings), "stage": stage,
              "generation": payload["generation"], "payload_sha256": hashlib.sha256(blob).hexdigest(),
              "settings": _jsonable(settings)}
    with atomic_path(path) as tmp:
        with open(tmp, "wb") as fh:
            fh.write(CHECKPOINT_MAGIC)
            fh.write(json.dumps(header, sort_keys=True).encode() + b"\n")
            fh.write(blob)


def _read_checkpoint(path: Path, settings: dict, stage: str) -> dict:
    import dill

    try:
        raw = Path(path).read_bytes()
    except OSError as exc:
        raise OptimizationError(f"resume: cannot read {path}: {exc.strerror or exc}") from None
    if not raw.startswith(CHECKPOINT_MAGIC):
        raise OptimizationError(f"resume: {path} is not a stewart-pin checkpoint (corrupt or foreign file)")
    rest = raw[len(CHECKPOINT_MAGIC):]
    nl = rest.find(b"\n")
    try:
        header = json.loads(rest[:nl])
    except (ValueError, UnicodeDecodeError):
        raise OptimizationError(f"resume: {path} is corrupt (unreadable header)") from None
    blob = rest[nl + 1:]
    if nl < 0 or hashlib.sha256(blob).hexdigest() != header.get("payload_sha256"):
        raise OptimizationError(f"resume: {path} is corrupt (content does not match its checksum)")
    if header.get("settings_hash") != _settings_hash(settings):
        old = header.get("settings", {})
        new = _jsonable(settings)
        diff = sorted(k for k in set(old) | set(new) if old.get(k) != new.get(k))
        raise OptimizationError(f"resume: checkpoint {path} was made with different settings "
                                f"({', '.join(diff) or 'unknown'}); use the same settings or a new --out")
    try:
        payload = dill.loads(blob)
    except Exception as exc:  # noqa: BLE001
        raise OptimizationError(f"resume: {path} cannot be loaded ({type(exc).__name__})") from None
    return payload


# ---------------------------------------------------------------------- the optimizer
@dataclass
class OptimizationResult:
    """What :func:`optimize_pwcs` found.

    ``best``: ``{"rb", "rp", "force"}`` (m, m, N); ``cost`` and ``terms`` (see
    :func:`cost_terms`, on the optimization trajectories); ``params``: the validated
    description of the optimized robot; ``history``: one record per generation
    (``generation``, ``n_eval``, ``best_cost``, ``mean_cost``, best x); ``pareto``: the
    NSGA-II front (None unless requested); ``results``: the JSON document of
    ``result.json``.
    """

    best: dict[str, float]
    cost: float
    terms: dict[str, Any]
    params: RobotParams
    history: list[dict[str, Any]]
    pareto: dict[str, Any] | None
    results: dict[str, Any]
    settings: dict[str, Any] = field(default_factory=dict)


def _versions() -> dict[str, str]:
    import dill
    import pinocchio
    import pymoo
    import scipy

    from . import __version__

    return {"stewart_pin": __version__, "pinocchio": pinocchio.__version__, "numpy": np.__version__,
            "scipy": scipy.__version__, "pymoo": pymoo.__version__, "dill": dill.__version__,
            "python": sys.version.split()[0], "platform": platform.platform()}


def _check_int(value, name: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or value < minimum:
        raise OptimizationError(f"{name}: must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _run_stage(stage: str, algorithm_factory: Callable[[], Any], problem, generations: int,
               settings: dict, checkpoint_dir: Path | None, resume_dir: Path | None,
               progress: bool, callback, record: Callable[[Any], dict]) -> tuple[Any, list[dict]]:
    """Run one pymoo algorithm generation by generation with checkpoints."""
    from pymoo.termination.max_gen import MaximumGenerationTermination
    from tqdm.auto import tqdm

    history: list[dict] = []
    algorithm = None
    if resume_dir is not None:
        path = _checkpoint_path(resume_dir, stage)
        if path.exists():
            payload = _read_checkpoint(path, settings, stage)
            algorithm, history = payload["algorithm"], payload["history"]
            algorithm.problem = problem
            algorithm.termination = MaximumGenerationTermination(generations)
            algorithm.termination.update(algorithm)
        elif stage == "ga":
            raise OptimizationError(f"resume: no checkpoint in {resume_dir} (expected {path.name})")
    if algorithm is None:
        algorithm = algorithm_factory()
        algorithm.setup(problem, termination=MaximumGenerationTermination(generations),
                        seed=settings["seed"], verbose=False)
    bar = tqdm(total=generations, initial=min(len(history), generations), desc=stage, unit="gen",
               disable=None if progress else True, file=sys.stderr, leave=False)  # None: off when not a terminal
    try:
        while len(history) < generations:
            algorithm.next()
            rec = record(algorithm)
            rec["generation"] = len(history) + 1
            history.append(rec)
            if checkpoint_dir is not None:
                _write_checkpoint(_checkpoint_path(checkpoint_dir, stage), settings, stage,
                                  {"algorithm": algorithm, "history": history,
                                   "generation": len(history)})
            bar.update()
            bar.set_postfix(best=f"{rec['best']:.5f}")
            if callback is not None:
                callback(stage, len(history), rec)
    finally:
        bar.close()
    return algorithm, history


def optimize_pwcs(robot: StewartRobot, trajectories: Sequence[str | Trajectory] | None = None, *,
                  seed: int = 0, pop_size: int = 50, generations: int = 100,
                  bounds: Bounds | Mapping[str, Sequence[float]] | None = None,
                  interpretation: str | Interpretation = Interpretation.CRITICAL_LEG,
                  w1: float = 0.5, w2: float = 0.5, sample_rate: float = 1000.0,
                  workers: int = 1, executor: str | Executor = Executor.LOCAL,
                  scheduler: str | None = None, batch_size: int = 25,
                  checkpoint_dir: str | Path | None = None, resume: bool | str | Path = False,
                  pareto: bool = False, report: bool = True, progress: bool = False,
                  callback: Callable[[str, int, dict], None] | None = None,
                  evaluator=None) -> OptimizationResult:
    """Optimize the PWCS (Rb, Rp, Fp) of ``robot`` with pymoo's GA (Eq. 26-29).

    ``trajectories``: names (standard) / CSV paths / :class:`Trajectory` objects; default
    the critical trajectory (largest |force| without PWCS among the six standard
    trajectories at ``sample_rate``). ``seed``: the GA's seed (same seed, same result).
    ``bounds``: :class:`Bounds` or ``{"rb": (lo, hi), ...}`` (default Eq. 29).
    ``interpretation``, ``w1``, ``w2``: the cost (:func:`cost_terms`). ``executor``:
    ``"local"`` (``workers`` > 1: a process pool) or ``"dask"`` (``scheduler`` address,
    or a LocalCluster of ``workers`` processes when None). ``checkpoint_dir``: a
    checkpoint per generation goes there; ``resume``: True (continue from
    ``checkpoint_dir``) or a folder holding the checkpoint. ``pareto``: also run NSGA-II
    on (Fmax/F_N, Fave/Fbar_N) with the same population and generations. ``report``:
    compute the per-trajectory force statistics of ``result.json`` (six standard
    trajectories, with the optimum PWCS and without any). ``callback(stage, generation,
    record)`` is called after each generation (after its checkpoint is written).
    ``evaluator``: an already built PwcsEvaluator for these trajectories (local
    executor, one worker only).

    Raises OptimizationError for bad settings and bad checkpoints.
    """
    from pymoo.algorithms.moo.nsga2 import NSGA2
    from pymoo.algorithms.soo.nonconvex.ga import GA

    t_start = time.perf_counter()
    seed = _check_int(seed, "seed", 0)
    pop_size = _check_int(pop_size, "population", 2)
    generations = _check_int(generations, "generations", 1)
    workers = _check_int(workers, "workers", 1)
    batch_size = _check_int(batch_size, "batch_size", 1)
    bounds = _as_bounds(bounds)
    interp = _enum(Interpretation, interpretation, "interpretation")
    executor = _enum(Executor, executor, "executor")
    for w, name in ((w1, "w1"), (w2, "w2")):
        if not (isinstance(w, (int, float)) and math.isfinite(w) and w >= 0):
            raise OptimizationError(f"{name}: must be a finite number >= 0, got {w!r}")
    if not (isinstance(sample_rate, (int, float)) and math.isfinite(sample_rate) and sample_rate > 0):
        raise OptimizationError(f"sample_rate: must be a finite number > 0 (Hz), got {sample_rate!r}")
    if scheduler is not None and executor is not Executor.DASK:
        raise OptimizationError("scheduler: only used with executor 'dask'")
    checkpoint_dir = Path(checkpoint_dir) if checkpoint_dir is not None else None
    if resume is True:
        if checkpoint_dir is None:
            raise OptimizationError("resume: needs a checkpoint folder")
        resume_dir = checkpoint_dir
    elif resume:
        resume_dir = Path(resume)
    else:
        resume_dir = None
    if resume_dir is not None and not _checkpoint_path(resume_dir, "ga").exists():
        raise OptimizationError(f"resume: no checkpoint in {resume_dir} "
                                f"(expected {_checkpoint_path(resume_dir, 'ga').name})")

    params = robot.params
    trajs, ranking = _resolve_trajectories(robot, trajectories, float(sample_rate))
    names = [t.name for t in trajs]
    F_N = payload_weight(params)
    theta = float(params.pwcs.theta)
    params_dict = _jsonable(params_to_dict(params))
    settings = {
        "robot": params_dict,
        "trajectories": [{"name": t.name, "samples": t.n_samples, "sha256": _trajectory_digest(t)}
                         for t in trajs],
        "seed": seed, "pop_size": pop_size, "bounds": bounds.as_dict(),
        "interpretation": interp.value, "w1": float(w1), "w2": float(w2),
        "theta_deg": math.degrees(theta), "batch_size": batch_size, "pareto": bool(pareto),
    }
    spec = {"key": _settings_hash({"robot": params_dict, "trajectories": settings["trajectories"]}),
            "params": params_dict, "trajectories": trajs}
    cost_args = (theta, F_N, float(w1), float(w2), interp.value)
    runner = _Runner(spec, cost_args, batch_size, executor, workers, scheduler)
    if checkpoint_dir is not None:
        checkpoint_dir.mkdir(parents=True, exist_ok=True)

    def ga_record(alg) -> dict:
        best = alg.opt[0]
        F = alg.pop.get("F")[:, 0]
        return {"n_eval": int(alg.evaluator.n_eval), "best": float(best.F[0]),
                "mean": float(np.mean(F)), "x": best.X.tolist()}

    def nsga_record(alg) -> dict:
        Fo = alg.opt.get("F")
        ws = w1 * Fo[:, 0] + w2 * Fo[:, 1]
        return {"n_eval": int(alg.evaluator.n_eval), "best": float(ws.min()), "front_size": int(len(Fo))}

    t_setup = time.perf_counter() - t_start
    runner.start(evaluator if (executor is Executor.LOCAL and workers == 1) else None)
    try:
        t0 = time.perf_counter()
        problem = _make_problem(bounds, 1, runner)
        ga, history = _run_stage("ga", lambda: GA(pop_size=pop_size, eliminate_duplicates=True), problem,
                                 generations, settings, checkpoint_dir, resume_dir, progress, callback,
                                 ga_record)
        t_ga = time.perf_counter() - t0
        front = None
        if pareto:
            t0 = time.perf_counter()
            problem2 = _make_problem(bounds, 2, runner)
            nsga, phist = _run_stage("pareto", lambda: NSGA2(pop_size=pop_size), problem2, generations,
                                     settings, checkpoint_dir, resume_dir, progress, callback, nsga_record)
            Xf, Ff = nsga.opt.get("X"), nsga.opt.get("F")
            order = np.lexsort([Ff[:, 1], Ff[:, 0]])
            Xf, Ff = Xf[order], Ff[order]
            ws = w1 * Ff[:, 0] + w2 * Ff[:, 1]
            k = int(np.argmin(ws))
            front = {"objectives": ["Fmax/F_N", "Fave/Fbar_N"], "X": Xf.tolist(), "F": Ff.tolist(),
                     "weighted_sum": ws.tolist(), "weighted_sum_best_index": k,
                     "weighted_sum_best": {"rb": float(Xf[k, 0]), "rp": float(Xf[k, 1]),
                                           "force": float(Xf[k, 2]), "cost": float(ws[k])},
                     "history": phist, "elapsed_s": time.perf_counter() - t0}
        x = ga.opt[0].X.astype(float)
        obj = runner(x[None])[0]
    finally:
        runner.close()
    best = {"rb": float(x[0]), "rp": float(x[1]), "force": float(x[2])}
    opt_params = candidate_params(params, *x, theta)
    local_ev = evaluator if evaluator is not None else None
    if local_ev is None:
        local_ev = _build_evaluator(spec)
    forces = [f[0] for f in local_ev.electric_forces(x[0], x[1], x[2], theta)]
    terms = cost_terms(forces, F_N, w1, w2, interp, names=names)
    if front is not None:
        front["ga_optimum"] = {**best, "fmax_ratio": terms["fmax_ratio"], "fave_ratio": terms["fave_ratio"],
                               "cost": terms["cost"]}
    results: dict[str, Any] = {
        "robot": params.name,
        "best": best,
        "cost": float(obj[0]),
        "terms": terms,
        "optimization_trajectories": names,
        "critical_ranking": ranking,
        "history": history,
        "settings": {**{k: v for k, v in settings.items() if k != "robot"},
                     "generations": generations, "sample_rate": float(sample_rate),
                     "executor": executor.value, "workers": workers, "scheduler": scheduler,
                     "settings_hash": _settings_hash(settings)},
        "versions": _versions(),
    }
    if report:
        results["trajectories"] = reference_forces(opt_params, float(sample_rate))
    results["timing"] = {"setup_s": t_setup, "ga_s": t_ga, "evaluations": runner.n_evaluated,
                         "evaluation_s": runner.eval_time, "elapsed_s": time.perf_counter() - t_start}
    if front is not None:
        results["pareto_summary"] = {"front_size": len(front["F"]),
                                     "weighted_sum_best": front["weighted_sum_best"]}
    return OptimizationResult(best, float(obj[0]), terms, opt_params, history, front, results, settings)


def reference_forces(params: RobotParams, sample_rate: float = 1000.0,
                     method: str = "analytic") -> dict[str, dict[str, Any]]:
    """Per standard trajectory: max, min and mean (N, per electric leg) of the electric
    actuator forces with the PWCS of ``params`` and without any PWCS, computed from
    scratch (a new model, :func:`stewart_pin.forces.actuator_forces`)."""
    robot = load(params, pwcs=True)
    out = {}
    for name, tr in standard_trajectories(params.workspace, sample_rate).items():
        row = {}
        for case, pw in (("with_pwcs", True), ("without_pwcs", False)):
            f = actuator_forces(robot, tr, method, pwcs=pw).actuator_forces
            row[case] = {"max": f.max(0).tolist(), "min": f.min(0).tolist(), "mean": f.mean(0).tolist(),
                         "peak_abs": float(np.abs(f).max())}
        row["peak_reduction"] = 1.0 - row["with_pwcs"]["peak_abs"] / row["without_pwcs"]["peak_abs"]
        out[name] = row
    return out


# ---------------------------------------------------------------------- output
def plot_convergence(result: OptimizationResult, path: str | Path) -> Path:
    from .plots import _pyplot, _save

    plt = _pyplot()
    h = result.history
    g = [r["generation"] for r in h]
    fig, ax = plt.subplots(figsize=(7, 4))
    ax.plot(g, [r["best"] for r in h], "-", lw=1.6, label="best cost")
    ax.plot(g, [r["mean"] for r in h], "--", lw=1.0, label="population mean")
    ax.set_xlabel("generation")
    ax.set_ylabel("cost  w1|Fmax/F_N| + w2|Fave/Fbar_N|")
    b = result.best
    ax.set_title(f"GA convergence: cost {result.cost:.4f} at Rb={b['rb']:.3f} m, "
                 f"Rp={b['rp']:.3f} m, Fp={b['force']:.0f} N", fontsize=9)
    lo = min(r["best"] for r in h)
    hi = np.percentile([r["mean"] for r in h], 90)
    ax.set_ylim(lo - 0.05 * (hi - lo + 1e-9), hi + 0.05 * (hi - lo + 1e-9))
    ax.grid(True, alpha=0.3)
    ax.legend()
    return _save(fig, path)


def plot_pareto(result: OptimizationResult, path: str | Path) -> Path:
    from .plots import _pyplot, _save

    plt = _pyplot()
    fr = result.pareto
    F = np.array(fr["F"])
    fig, ax = plt.subplots(figsize=(6.5, 4.5))
    ax.plot(F[:, 0], F[:, 1], "o", ms=4, label="NSGA-II front")
    k = fr["weighted_sum_best_index"]
    ax.plot(F[k, 0], F[k, 1], "*", ms=14, color="C3", label="weighted-sum optimum on the front")
    go = fr.get("ga_optimum")
    if go:
        ax.plot(go["fmax_ratio"], go["fave_ratio"], "x", ms=10, mew=2, color="k", label="GA optimum")
    ax.set_xlabel("Fmax / F_N")
    ax.set_ylabel("Fave / Fbar_N")
    ax.grid(True, alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title("Pareto front of the PWCS design", fontsize=10)
    return _save(fig, path)


def write_result(result: OptimizationResult, out: str | Path) -> list[Path]:
    """Write ``result.json``, ``convergence.png``, ``optimized.toml`` (and ``pareto.json`` +
    ``pareto.png``) to folder ``out``, atomically. Returns the paths."""
    import tomli_w

    from ._io import atomic_write_json, atomic_write_text

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    paths = [atomic_write_json(out / "result.json", _jsonable(result.results))]
    paths.append(plot_convergence(result, out / "convergence.png"))
    raw = _jsonable(params_to_dict(result.params))
    b = result.best
    head = (f"# Optimized by stewart-pin optimize: Rb = {b['rb']:.6g} m, Rp = {b['rp']:.6g} m, "
            f"Fp = {b['force']:.6g} N, cost {result.cost:.6g}\n")
    paths.append(atomic_write_text(out / "optimized.toml", head + tomli_w.dumps(raw)))
    if result.pareto is not None:
        paths.append(atomic_write_json(out / "pareto.json", _jsonable(result.pareto)))
        paths.append(plot_pareto(result, out / "pareto.png"))
    return paths
