"""From a checked spec to the list of runs: run ids, perturbation draws and each run's config TOML.

Everything here happens on the driver and is deterministic, so the pool, Ray, ``--resume`` and ``campaign rerun``
all see the same runs with the same draws.
"""
from __future__ import annotations

import hashlib
import itertools
import json
import math
import tempfile
import zlib
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from .spec import DURATION_KEY, INITIAL_PHI_KEY, PERTURBATIONS, SEED_KEY, SpecError


@dataclass
class Task:
    """One run: what the worker needs (``config_toml``, ``engine``) and what the record keeps."""

    run_id: str
    config: str                 # the base config, absolute
    config_as_written: str      # as the spec gives it (groups and run ids use it)
    seed: int
    grid: dict[str, Any]
    perturb: dict[str, Any]
    engine: str
    config_toml: str            # the run's own config: include of the base's snapshot plus the tables set here
    files: dict[str, str] = field(default_factory=dict)  # the snapshot: relative path -> text (materialize)
    keep_logs: bool = False
    extra: dict[str, Any] = field(default_factory=dict)  # e.g. the tune trial number
    tmp_root: str | None = None  # where the run's temporary folder goes (None: the system's temporary folder)

    def to_dict(self) -> dict[str, Any]:
        return asdict(self)


def _toml_value(v: Any) -> str:
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        if math.isnan(v):
            return "nan"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return repr(v)  # shortest repr that reads back to the same double
    if isinstance(v, str):
        return json.dumps(v)  # a JSON string is a valid TOML basic string
    if isinstance(v, (list, tuple)):
        return "[" + ", ".join(_toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{json.dumps(k)} = {_toml_value(x)}" for k, x in v.items()) + "}"
    raise SpecError(f"cannot write {v!r} ({type(v).__name__}) into a config")


#: The folder, beside a run's config.toml, that holds the snapshot of its base config and includes.
SNAPSHOT = "base"


def snapshot_path(path: str) -> str:
    """Where a config file of the snapshot goes, relative to the run's folder: its absolute path under base/, so
    that relative includes between snapshot files resolve as they did between the originals."""
    return f"{SNAPSHOT}/{Path(path).as_posix().lstrip('/')}"


def materialize(files: dict[str, str], folder: Path) -> None:
    """Writes a task's snapshot files into a run folder."""
    for rel, text in files.items():
        p = folder / rel
        p.parent.mkdir(parents=True, exist_ok=True)
        p.write_text(text)


def config_text(base: str, tables: dict[tuple[str, ...], dict[str, Any]]) -> str:
    """A run's config: ``include`` of the base (whose keys the tables here override) and the given tables."""
    lines = [f"include = [{json.dumps(base)}]"]
    for table in sorted(tables):
        lines.append("")
        lines.append("[" + ".".join(json.dumps(t) if not t.replace("_", "").isalnum() else t for t in table) + "]")
        for key, value in tables[table].items():
            lines.append(f"{key} = {_toml_value(value)}")
    return "\n".join(lines) + "\n"


def _set(tables: dict, dotted: tuple[str, ...], value: Any) -> None:
    tables.setdefault(tuple(dotted[:-1]), {})[dotted[-1]] = value


def grid_points(grid: dict[str, list]) -> list[dict[str, Any]]:
    """The full factorial of the grid, in spec order (one empty point without a grid)."""
    if not grid:
        return [{}]
    keys = list(grid)
    return [dict(zip(keys, combo)) for combo in itertools.product(*(grid[k] for k in keys))]


def grid_tag(config_as_written: str, point: dict[str, Any]) -> str:
    """8 hex digits from the config (as written) and the grid point: the group part of the run id."""
    blob = json.dumps({"config": config_as_written, "grid": point}, sort_keys=True)
    return hashlib.sha1(blob.encode()).hexdigest()[:8]


def make_run_id(config_as_written: str, point: dict[str, Any], seed: int) -> str:
    """Stable and readable: ``<config stem>-<grid tag>-s<seed>``; the same on every machine and across --resume."""
    return f"{Path(config_as_written).stem}-{grid_tag(config_as_written, point)}-s{seed}"


def _rng(seed: int, name: str) -> np.random.Generator:
    # One stream per (seed, perturbation): adding a perturbation leaves the others' draws unchanged, and the same
    # seed draws the same model errors at every grid point (common random numbers: grid points compare paired).
    return np.random.default_rng(np.random.SeedSequence([seed, zlib.crc32(name.encode())]))


def draw_perturbations(perturb: dict[str, Any], seed: int, initial_phi: list[float] | None) -> dict[str, Any]:
    """The values one run gets: fixed values as they are, [low, high] drawn uniformly from the run's seed."""
    out: dict[str, Any] = {}
    for name in PERTURBATIONS:  # table order, so the record reads the same whatever the spec's order
        if name not in perturb:
            continue
        value, rng = perturb[name], _rng(seed, name)
        v = float(rng.uniform(value[0], value[1])) if isinstance(value, list) else float(value)
        out[name] = v
        if name == "initial_phi_noise":
            assert initial_phi is not None
            out["initial_phi_delta"] = [float(x) for x in rng.normal(0.0, v, len(initial_phi))]
    return out


def _load(config: str, tables: dict, files: dict[str, str]) -> Any:
    """The base config with ``tables`` applied, loaded (and checked) by the core; raises ValueError."""
    from .. import _core

    with tempfile.TemporaryDirectory(prefix="snakecpp-plan-") as tmp:
        path = Path(tmp) / "config.toml"
        materialize(files, Path(tmp))
        path.write_text(config_text(snapshot_path(config), tables))
        return _core.load_config(str(path))


def _check_engine(cfg: Any, engine: str) -> None:
    """What the loop and the engine refuse at their start (e.g. the kinematic engine: friction and mass scales, a
    latency above dt), refused now instead of in every run. The MuJoCo engine's keys are all checked by the schema,
    and building its model takes longer than a plan should."""
    from .. import experiment

    loop = experiment.make_loop(cfg)
    if engine == "kinematic":
        experiment.make_engine(cfg, loop, engine, Path("."))


def _resolved(config: str, point: dict[str, Any], spec: dict[str, Any], files: dict[str, str]) -> tuple[Any, str]:
    """The base config with the grid point (and the duration) applied, loaded by the core, and the engine the run
    uses. A bad grid value, or a perturbation range that the config key or the engine does not allow at either end,
    is refused here, before any run, naming the key."""
    tables: dict = {}
    for key, value in point.items():
        _set(tables, tuple(key.split(".")), value)
    if spec["duration"] is not None:
        _set(tables, DURATION_KEY, spec["duration"])
    where = f" with [grid] {json.dumps(point)}" if point else ""
    try:
        cfg = _load(config, tables, files)
    except ValueError as e:
        raise SpecError(f"{config}{where}: {e}") from None
    engine = spec["engine"] or cfg.engine.type  # the config's own: [engine] type (default kinematic)
    try:
        _check_engine(cfg, engine)
    except ValueError as e:
        raise SpecError(f"{config}{where}: {e}") from None
    for name, value in spec["perturb"].items():
        target = PERTURBATIONS[name].target
        if target is None:
            continue
        for end in (value if isinstance(value, list) else [value]):
            ended = {t: dict(kv) for t, kv in tables.items()}
            _set(ended, target, end)
            try:
                _check_engine(_load(config, ended, files), engine)
            except ValueError as e:
                raise SpecError(f"[perturb] {name} = {json.dumps(value)}{where}: {e}") from None
    return cfg, engine


def plan(spec: dict[str, Any], keep_logs: bool = False, points: list[dict[str, Any]] | None = None,
         seeds: list[int] | None = None) -> list[Task]:
    """Every run of the spec: configs x grid points x seeds, in that order (``points``/``seeds`` override the
    spec's, for tuning trials)."""
    points = grid_points(spec["grid"]) if points is None else points
    seeds = spec["seeds"] if seeds is None else seeds
    tasks = []
    files = {snapshot_path(p): text for p, text in spec["config_files"].items()}
    for config, as_written in zip(spec["configs"], spec["configs_as_written"]):
        for point in points:
            cfg, engine = _resolved(config, point, spec, files)
            for seed in seeds:
                tables: dict = {}
                for key, value in point.items():
                    _set(tables, tuple(key.split(".")), value)
                drawn = draw_perturbations(spec["perturb"], seed, list(cfg.initial_phi))
                for name, value in drawn.items():
                    target = PERTURBATIONS[name].target if name in PERTURBATIONS else None
                    if target is not None:
                        _set(tables, target, value)
                if "initial_phi_delta" in drawn:
                    phi = [a + d for a, d in zip(cfg.initial_phi, drawn["initial_phi_delta"])]
                    _set(tables, INITIAL_PHI_KEY, phi)
                _set(tables, SEED_KEY, seed)
                if spec["duration"] is not None:
                    _set(tables, DURATION_KEY, spec["duration"])
                tasks.append(Task(run_id=make_run_id(as_written, point, seed), config=config,
                                  config_as_written=as_written, seed=seed, grid=dict(point), perturb=drawn,
                                  engine=engine, config_toml=config_text(snapshot_path(config), tables),
                                  files=files, keep_logs=keep_logs))
    ids = [t.run_id for t in tasks]
    if len(set(ids)) != len(ids):  # two configs with the same stem and tag cannot happen, but never run twice
        dup = next(i for i in ids if ids.count(i) > 1)
        raise SpecError(f"two runs share the id {dup}: list each config once")
    return tasks
