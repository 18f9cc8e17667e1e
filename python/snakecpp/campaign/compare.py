"""``snakecpp campaign compare DIR_A DIR_B``: did a metric move between two campaigns?

Groups are matched by config file name and grid point, so two campaigns of the same spec (before and after a code
change, say) compare group by group. Per metric: the medians, median(B) - median(A) with a bootstrap 95 % interval,
and the two-sided Mann-Whitney U p-value; per success rate, Fisher's exact test.
"""
from __future__ import annotations

import json
import math
from pathlib import Path
from typing import Any

from . import stats, store
from .report import _values, error_metric, fmt, group_label


def _key(record: dict[str, Any]) -> tuple[str, str]:
    return Path(record["config"]).name, json.dumps(record.get("grid") or {}, sort_keys=True)


def _label(key: tuple[str, str]) -> str:
    return group_label(key)  # the report's label: file name and grid point


def compare(dir_a: str | Path, dir_b: str | Path, metrics: list[str] | None = None, alpha: float = 0.05,
            pooled: bool = False) -> tuple[str, bool]:
    """The comparison table (markdown) and whether anything moved at level ``alpha``."""
    recs = {}
    crit: dict[str, Any] = {}
    for name, d in (("A", Path(dir_a)), ("B", Path(dir_b))):
        stored = store.read_campaign(d)
        crit.update(stored["spec"].get("criteria", {}))
        recs[name] = store.read_runs(d / store.RUNS)
        if not recs[name]:
            raise ValueError(f"{d}: no runs recorded")
    key = (lambda r: ("all runs", "{}")) if pooled else _key
    ga: dict = {}
    gb: dict = {}
    for r in recs["A"]:
        ga.setdefault(key(r), []).append(r)
    for r in recs["B"]:
        gb.setdefault(key(r), []).append(r)
    common = [k for k in ga if k in gb]
    if not common:
        raise ValueError("no group (config file name and grid point) is in both campaigns; compare them as a whole "
                         "with --pooled")
    if not metrics:
        metrics = list(dict.fromkeys(list(crit) + [m for m in [error_metric(recs["A"] + recs["B"], crit)] if m]))
    present = {k for r in recs["A"] + recs["B"] for k in (r.get("metrics") or {})}
    missing = [m for m in metrics if m not in present]
    if missing:
        raise ValueError(f"--metric {missing[0]}: no run has it; metrics there: " + ", ".join(sorted(present)))
    lines = [f"A = {dir_a}, B = {dir_b}; difference = B - A; intervals: bootstrap 95 % of the difference of "
             f"medians; p: two-sided Mann-Whitney U (metrics), Fisher exact (success); moved: p < {alpha:g}.", "",
             "| group | metric | n A | n B | A median | B median | B - A | 95 % interval | p | moved |",
             "|---|---|---:|---:|---:|---:|---:|---|---:|---|"]
    moved = False
    for k in common:
        a, b = ga[k], gb[k]
        if crit:
            ka, kb = sum(bool(r.get("success")) for r in a), sum(bool(r.get("success")) for r in b)
            p = stats.fisher_exact(ka, len(a), kb, len(b))
            hit = not math.isnan(p) and p < alpha
            moved |= hit
            lines.append(f"| {_label(k)} | success rate | {len(a)} | {len(b)} | {fmt(ka / len(a))} | "
                         f"{fmt(kb / len(b))} | {fmt(kb / len(b) - ka / len(a))} | | {fmt(p)} | "
                         f"{'yes' if hit else 'no'} |")
        for m in metrics:
            va, vb = _values(a, m), _values(b, m)
            d, lo, hi = stats.bootstrap_median_diff(va, vb)
            p = stats.mann_whitney(va, vb)
            hit = not math.isnan(p) and p < alpha
            moved |= hit
            sa, sb = stats.summary(va), stats.summary(vb)
            lines.append(f"| {_label(k)} | {m} | {sa['n']} | {sb['n']} | {fmt(sa['median'])} | {fmt(sb['median'])} | "
                         f"{fmt(d)} | [{fmt(lo)}, {fmt(hi)}] | {fmt(p)} | {'yes' if hit else 'no'} |")
    only = [k for k in ga if k not in gb] + [k for k in gb if k not in ga]
    if only:
        lines += ["", "Groups in one campaign only: " + "; ".join(_label(k) for k in only)]
    return "\n".join(lines), moved
