"""The campaign spec: parsing and validation of SPEC.toml (docs/campaigns.md, "The spec").

Every check names the offending key and what is allowed, because a campaign refused after an hour of runs (or a
resumed campaign that silently differs from the first half) costs far more than a strict parser.
"""
from __future__ import annotations

import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any

#: "hil": snake-controller on the MuJoCo plant (snakecpp.hil), one run at a time per worker.
ENGINES = ("kinematic", "mujoco", "hil")


@dataclass(frozen=True)
class Perturbation:
    """One [perturb] key: the config key it writes, or None when the campaign applies it itself.

    A perturbation that writes a config key has no bounds of its own: the core's schema checks the key (its range is
    the one ``snakecpp keys`` prints), and the planner loads the config with both ends of the range before any run.
    Only what the campaign applies itself carries ``bounds``.
    """

    target: tuple[str, str] | None
    unit: str
    meaning: str
    bounds: tuple[float, float] | None = None  # closed; only for target None


#: THE mapping of perturbations to config keys (the one table; engines refuse keys they cannot apply).
PERTURBATIONS: dict[str, Perturbation] = {
    "mocap_noise": Perturbation(("mocap", "noise_position"), "m", "1 sigma on the measured head position"),
    "mocap_latency": Perturbation(("mocap", "latency"), "s", "age of the measured head pose"),
    "friction_scale": Perturbation(("engine", "friction_scale"), "-", "tyre friction, times the config's"),
    "mass_scale": Perturbation(("engine", "mass_scale"), "-", "every link and wheel, times the config's"),
    "link_length_error": Perturbation(("engine", "link_length_error"), "m",
                                      "the robot's true link length minus the controller's"),
    "initial_phi_noise": Perturbation(None, "rad", "1 sigma per joint on [initial] phi", (0.0, math.pi / 2)),
}


def allowed(name: str) -> str:
    """What a perturbation allows, as text: the core schema's range of its config key, or its own bounds."""
    p = PERTURBATIONS[name]
    if p.target is None:
        assert p.bounds is not None
        return f"[{p.bounds[0]:g}, {p.bounds[1]:g}] {p.unit}"
    from .. import _core

    info = next(k for k in _core.config_schema() if (k.section, k.key) == p.target)
    return f"{info.allowed} {p.unit} ([{p.target[0]}] {p.target[1]})"


#: The run's seed goes to the engines' noise seed.
SEED_KEY = ("mocap", "seed")
#: [campaign] duration shortens (or lengthens) every run.
DURATION_KEY = ("control", "duration")
#: Where the campaign writes [initial] phi when initial_phi_noise is drawn.
INITIAL_PHI_KEY = ("initial", "phi")

CAMPAIGN_KEYS = {"configs": "a list of config paths", "engine": "\"kinematic\", \"mujoco\" or \"hil\"",
                 "seeds": "an int N (seeds 0..N-1) or a list of ints", "duration": "a number of seconds > 0"}
TUNE_KEYS = {"trials": "an int 1..100000", "seeds_per_trial": "an int 1..1000",
             "objective": "\"success_rate\" or a summary metric name",
             "statistic": "\"median\", \"mean\", \"q95\" or \"max\"", "direction": "\"minimize\" or \"maximize\"",
             "sampler_seed": "an int >= 0"}
SECTIONS = ("campaign", "perturb", "grid", "criteria", "search", "tune")
MAX_SEED = 2**32 - 1
MAX_RUNS = 1_000_000


class SpecError(ValueError):
    """A spec that is refused; the message names the key and the allowed values."""


def config_files(path: Path, seen: dict[str, str] | None = None) -> dict[str, str]:
    """The text of a config and of every file it includes (recursively), by absolute path.

    Campaigns run from this snapshot, not from the files: a base config edited during a campaign (or before a
    resume or rerun) cannot change its runs silently, and Ray workers on other machines need no shared folder.
    """
    seen = {} if seen is None else seen
    key = str(path)
    if key in seen:
        return seen
    text = path.read_text()
    seen[key] = text
    try:
        includes = tomllib.loads(text).get("include", [])
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"{path}: not valid TOML: {e}") from None
    for inc in includes if isinstance(includes, list) else [includes]:
        if not isinstance(inc, str):
            continue  # the core's parser names a bad include when the run loads it
        p = Path(inc) if Path(inc).is_absolute() else path.parent / inc
        if p.resolve().is_file():
            config_files(p.resolve(), seen)
    return seen


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _check_perturb(name: str, value: Any) -> float | list[float]:
    """The shape of a [perturb] value (a number or [low, high]); the range is checked by the core (see Perturbation),
    except for what the campaign applies itself."""
    p = PERTURBATIONS[name]

    def in_range(x: float) -> bool:
        return p.bounds is None or p.bounds[0] <= x <= p.bounds[1]

    if _is_number(value):
        if not in_range(value):
            raise SpecError(f"[perturb] {name} = {value!r} is out of range: need a value in {allowed(name)}")
        return float(value)
    if isinstance(value, list) and len(value) == 2 and all(_is_number(x) for x in value):
        lo, hi = float(value[0]), float(value[1])
        if lo > hi:
            raise SpecError(f"[perturb] {name} = {value!r}: need low <= high")
        if not (in_range(lo) and in_range(hi)):
            raise SpecError(f"[perturb] {name} = {value!r} is out of range: need low and high in {allowed(name)}")
        return [lo, hi]
    raise SpecError(f"[perturb] {name} = {value!r}: need a number or [low, high] in {allowed(name)}")


def _check_seeds(value: Any) -> list[int]:
    if isinstance(value, int) and not isinstance(value, bool):
        if not 1 <= value <= 100_000:
            raise SpecError(f"[campaign] seeds = {value}: need an int 1..100000 (seeds 0..N-1) or a list of ints")
        return list(range(value))
    if isinstance(value, list) and value and all(isinstance(s, int) and not isinstance(s, bool) for s in value):
        bad = [s for s in value if not 0 <= s <= MAX_SEED]
        if bad:
            raise SpecError(f"[campaign] seeds: {bad[0]} is out of range: need 0..{MAX_SEED}")
        if len(set(value)) != len(value):
            dup = next(s for s in value if value.count(s) > 1)
            raise SpecError(f"[campaign] seeds lists {dup} twice: each seed once")
        return list(value)
    raise SpecError(f"[campaign] seeds = {value!r}: need an int 1..100000 (seeds 0..N-1) or a non-empty list of "
                    f"ints 0..{MAX_SEED}")


def _split_dotted(section: str, key: str) -> tuple[str, ...]:
    parts = tuple(key.split("."))
    if len(parts) < 2 or any(not p.strip() for p in parts):
        raise SpecError(f"[{section}] {key!r}: need a dotted config key \"table.key\", e.g. \"control.Kp\"")
    return parts


def _check_criteria(table: Any) -> dict[str, dict[str, float]]:
    if not isinstance(table, dict):
        raise SpecError("[criteria] must be a table of metric = {max = x} / {min = x}")
    out: dict[str, dict[str, float]] = {}
    for metric, bound in table.items():
        if not isinstance(bound, dict) or not bound or set(bound) - {"min", "max"}:
            raise SpecError(f"[criteria] {metric} = {bound!r}: need {{max = x}}, {{min = x}} or {{min = a, max = b}}")
        for k, v in bound.items():
            if not _is_number(v):
                raise SpecError(f"[criteria] {metric}.{k} = {v!r}: need a finite number")
        if "min" in bound and "max" in bound and bound["min"] > bound["max"]:
            raise SpecError(f"[criteria] {metric}: min = {bound['min']} > max = {bound['max']}")
        out[metric] = {k: float(v) for k, v in sorted(bound.items())}
    return out


def _check_search(table: Any) -> dict[str, dict[str, Any]]:
    if not isinstance(table, dict) or not table:
        raise SpecError("[search] is empty: give at least one \"table.key\" = {low = a, high = b} (or {choices = [..]})")
    out: dict[str, dict[str, Any]] = {}
    for key, rng in table.items():
        _split_dotted("search", key)
        if not isinstance(rng, dict):
            raise SpecError(f"[search] {key} = {rng!r}: need {{low = a, high = b}} (optional log, step, int) or "
                            "{choices = [...]}")
        if "choices" in rng:
            if set(rng) != {"choices"} or not isinstance(rng["choices"], list) or not rng["choices"]:
                raise SpecError(f"[search] {key}: choices must be a non-empty list, alone")
            out[key] = {"choices": rng["choices"]}
            continue
        extra = set(rng) - {"low", "high", "log", "step", "int"}
        if extra:
            raise SpecError(f"[search] {key}: unknown key {sorted(extra)[0]!r}; allowed: low, high, log, step, int, "
                            "choices")
        if not (_is_number(rng.get("low")) and _is_number(rng.get("high"))) or not rng["low"] < rng["high"]:
            raise SpecError(f"[search] {key}: need numbers low < high, got low = {rng.get('low')!r}, "
                            f"high = {rng.get('high')!r}")
        if rng.get("log", False) and rng["low"] <= 0:
            raise SpecError(f"[search] {key}: log = true needs low > 0")
        if "step" in rng and not (_is_number(rng["step"]) and rng["step"] > 0):
            raise SpecError(f"[search] {key}: step must be > 0")
        for flag in ("log", "int"):
            if flag in rng and not isinstance(rng[flag], bool):
                raise SpecError(f"[search] {key}: {flag} must be true or false")
        out[key] = dict(sorted(rng.items()))
    return out


def _check_tune(table: Any) -> dict[str, Any]:
    if not isinstance(table, dict):
        raise SpecError("[tune] must be a table")
    unknown = set(table) - set(TUNE_KEYS)
    if unknown:
        key = sorted(unknown)[0]
        raise SpecError(f"[tune] {key}: unknown key; allowed: " + "; ".join(f"{k} ({v})" for k, v in TUNE_KEYS.items()))
    t = {"trials": 20, "seeds_per_trial": 5, "objective": "success_rate", "statistic": "median", "sampler_seed": 0}
    t.update(table)
    for key, lo, hi in (("trials", 1, 100_000), ("seeds_per_trial", 1, 1000), ("sampler_seed", 0, MAX_SEED)):
        v = t[key]
        if not (isinstance(v, int) and not isinstance(v, bool) and lo <= v <= hi):
            raise SpecError(f"[tune] {key} = {v!r}: need an int {lo}..{hi}")
    if not isinstance(t["objective"], str) or not t["objective"]:
        raise SpecError(f"[tune] objective = {t['objective']!r}: need \"success_rate\" or a summary metric name")
    if t["statistic"] not in ("median", "mean", "q95", "max"):
        raise SpecError(f"[tune] statistic = {t['statistic']!r}: need one of median, mean, q95, max")
    default_dir = "maximize" if t["objective"] == "success_rate" else "minimize"
    t.setdefault("direction", default_dir)
    if t["direction"] not in ("minimize", "maximize"):
        raise SpecError(f"[tune] direction = {t['direction']!r}: need \"minimize\" or \"maximize\"")
    return dict(sorted(t.items()))


def parse_spec(text: str, base_dir: Path, mode: str = "campaign") -> dict[str, Any]:
    """Checks a spec's TOML text and returns it normalised: absolute config paths, seeds as a list, defaults filled.

    ``mode`` is "campaign" (``campaign run``: no [search]/[tune]) or "tune" (``snakecpp tune``: [search] needed, no
    [grid] and no [campaign] seeds). The result is plain JSON data: it is stored in DIR/campaign.json and compared
    key by key on ``--resume``.
    """
    try:
        doc = tomllib.loads(text)
    except tomllib.TOMLDecodeError as e:
        raise SpecError(f"spec is not valid TOML: {e}") from None
    unknown = set(doc) - set(SECTIONS)
    if unknown:
        raise SpecError(f"unknown table [{sorted(unknown)[0]}]; allowed tables: " + ", ".join(f"[{s}]" for s in SECTIONS))
    for name in SECTIONS:
        if name in doc and not isinstance(doc[name], dict):
            raise SpecError(f"{name} must be a table [{name}]")
    camp = doc.get("campaign", {})
    unknown = set(camp) - set(CAMPAIGN_KEYS)
    if unknown:
        raise SpecError(f"[campaign] {sorted(unknown)[0]}: unknown key; allowed: "
                        + "; ".join(f"{k} ({v})" for k, v in CAMPAIGN_KEYS.items()))
    if "configs" not in camp:
        raise SpecError("[campaign] configs is required: a list of config paths (relative to the spec file)")
    configs = camp["configs"]
    if isinstance(configs, str):
        configs = [configs]
    if not isinstance(configs, list) or not configs or not all(isinstance(c, str) and c for c in configs):
        raise SpecError(f"[campaign] configs = {configs!r}: need a non-empty list of config paths")
    if len(set(configs)) != len(configs):
        raise SpecError("[campaign] configs lists " + next(c for c in configs if configs.count(c) > 1) + " twice")
    resolved = []
    for c in configs:
        p = Path(c) if Path(c).is_absolute() else (base_dir / c)
        p = p.resolve()
        if not p.is_file():
            raise SpecError(f"[campaign] configs: {c} not found (looked for {p}; paths are relative to the spec file)")
        resolved.append(str(p))
    engine = camp.get("engine")
    if engine is not None and engine not in ENGINES:
        raise SpecError(f"[campaign] engine = {engine!r}: need one of {', '.join(ENGINES)} (or leave it out: the "
                        "config's own)")
    duration = camp.get("duration")
    if duration is not None and not (_is_number(duration) and 0 < duration <= 1e6):
        raise SpecError(f"[campaign] duration = {duration!r}: need a number of seconds in (0, 1e6]")

    perturb = {}
    for name, value in doc.get("perturb", {}).items():
        if name not in PERTURBATIONS:
            raise SpecError(f"[perturb] {name}: unknown perturbation; allowed: " + "; ".join(
                f"{k} ({allowed(k)})" for k in PERTURBATIONS))
        perturb[name] = _check_perturb(name, value)

    # Keys the campaign writes itself; a grid or search key on one of them would be overwritten or fight it.
    written = {".".join(SEED_KEY): "the run's seed"}
    if duration is not None:
        written[".".join(DURATION_KEY)] = "[campaign] duration"
    for name in perturb:
        target = PERTURBATIONS[name].target or INITIAL_PHI_KEY
        written[".".join(target)] = f"[perturb] {name}"

    grid: dict[str, list] = {}
    if "grid" in doc:
        if not doc["grid"]:
            raise SpecError("[grid] is empty: give at least one \"table.key\" = [values], or leave [grid] out")
        for key, values in doc["grid"].items():
            _split_dotted("grid", key)
            if not isinstance(values, list) or not values:
                raise SpecError(f"[grid] {key!r} = {values!r}: need a non-empty list of values")
            if key in written:
                raise SpecError(f"[grid] {key!r}: this key is written by {written[key]}; drop one of them")
            grid[key] = values
    n_points = math.prod(len(v) for v in grid.values()) if grid else 1

    criteria = _check_criteria(doc.get("criteria", {}))

    files: dict[str, str] = {}
    for c in resolved:
        config_files(Path(c), files)
    spec: dict[str, Any] = {"configs": resolved, "configs_as_written": list(configs), "config_files": files,
                            "engine": engine,
                            "duration": float(duration) if duration is not None else None, "perturb": perturb,
                            "grid": grid, "criteria": criteria}
    if mode == "campaign":
        for name in ("search", "tune"):
            if name in doc:
                raise SpecError(f"[{name}] belongs to `snakecpp tune`; `campaign run` takes [campaign], [perturb], "
                                "[grid] and [criteria]")
        spec["seeds"] = _check_seeds(camp.get("seeds", 1))
        n_runs = len(resolved) * len(spec["seeds"]) * n_points
        if n_runs > MAX_RUNS:
            raise SpecError(f"the spec makes {n_runs} runs: at most {MAX_RUNS} (configs x seeds x grid points)")
    elif mode == "tune":
        if grid:
            raise SpecError("[grid] cannot be combined with `snakecpp tune`: give the ranges in [search]")
        if "seeds" in camp:
            raise SpecError("[campaign] seeds: `snakecpp tune` runs seeds 0..K-1 per trial; set [tune] "
                            "seeds_per_trial = K instead")
        if "search" not in doc:
            raise SpecError("[search] is required by `snakecpp tune`: \"table.key\" = {low = a, high = b}")
        spec["search"] = _check_search(doc["search"])
        for key in spec["search"]:
            if key in written:
                raise SpecError(f"[search] {key!r}: this key is written by {written[key]}; drop one of them")
        spec["tune"] = _check_tune(doc.get("tune", {}))
        if spec["tune"]["objective"] == "success_rate" and not criteria:
            raise SpecError("[tune] objective = \"success_rate\" needs [criteria]; or set objective to a metric name")
        spec["seeds"] = list(range(spec["tune"]["seeds_per_trial"]))
    else:
        raise ValueError(f"mode = {mode!r}: need \"campaign\" or \"tune\"")
    return spec


def load_spec(path: str | Path, mode: str = "campaign") -> dict[str, Any]:
    """Reads and checks SPEC.toml (config paths are relative to the spec file's folder)."""
    path = Path(path)
    if not path.is_file():
        raise FileNotFoundError(f"spec file not found: {path}")
    return parse_spec(path.read_text(), path.resolve().parent, mode)


def _short(v: Any) -> str:
    text = repr(v)
    return text if len(text) <= 80 else text[:77] + "..."


def spec_changes(old: dict[str, Any], new: dict[str, Any], prefix: str = "") -> list[str]:
    """What differs between two normalised specs, one line per key (for the ``--resume`` refusal)."""
    out = []
    for key in sorted(set(old) | set(new), key=str):
        name = f"{prefix}{key}"
        if prefix == "config_files." and key in old and key in new and old[key] != new[key]:
            out.append(f"{key}: the config file changed since the campaign started")
        elif key not in old:
            out.append(f"{name}: added ({_short(new[key])})")
        elif key not in new:
            out.append(f"{name}: removed (was {_short(old[key])})")
        elif isinstance(old[key], dict) and isinstance(new[key], dict):
            out.extend(spec_changes(old[key], new[key], f"{name}."))
        elif old[key] != new[key]:
            out.append(f"{name}: {_short(old[key])} -> {_short(new[key])}")
    return out
