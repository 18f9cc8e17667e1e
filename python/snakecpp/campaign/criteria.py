"""Success of a run: every bound of [criteria] holds on its summary.json metrics."""
from __future__ import annotations

import math
from typing import Any


class MissingMetric(ValueError):
    """A criterion names a metric that the run's summary does not have (a spec error found only by running)."""


def check(criteria: dict[str, dict[str, float]], metrics: dict[str, Any]) -> dict[str, bool]:
    """Each criterion's verdict; a metric that is null or not finite fails its bound (no evidence of success)."""
    out = {}
    for name, bound in criteria.items():
        if name not in metrics:
            there = sorted(k for k, v in metrics.items() if isinstance(v, (int, float, type(None)))
                           and not isinstance(v, bool))
            raise MissingMetric(f"[criteria] {name}: the run's summary.json has no such metric; metrics there: "
                                + ", ".join(there))
        v = metrics[name]
        if isinstance(v, bool) or not isinstance(v, (int, float, type(None))):
            raise MissingMetric(f"[criteria] {name}: the metric is {type(v).__name__}, not a number")
        ok = v is not None and math.isfinite(v)
        if ok and "max" in bound:
            ok = v <= bound["max"]
        if ok and "min" in bound:
            ok = v >= bound["min"]
        out[name] = bool(ok)
    return out


def judge(criteria: dict[str, dict[str, float]], record: dict[str, Any]) -> None:
    """Adds ``success`` (all criteria hold; None without criteria) and ``criteria`` (each verdict) to a record.
    A failed run is not a success."""
    if record["status"] != "ok":
        record["success"] = False if criteria else None
        record["criteria"] = None
        return
    verdicts = check(criteria, record["metrics"])
    record["criteria"] = verdicts
    record["success"] = all(verdicts.values()) if criteria else None
