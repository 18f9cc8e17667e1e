"""DIR/report.md and DIR/figures/: a campaign's runs grouped by config and grid point (``campaign report``)."""
from __future__ import annotations

import json
import math
from collections import Counter
from pathlib import Path
from typing import Any

from . import stats, store

#: Planar and 3D headline errors, in the order the "max error" of a group is looked for.
ERROR_METRICS = ("max_position_error_after_settle", "max_position_error_after_grip")
#: Shown first (when present) after the criteria metrics.
HEADLINE = ("max_orientation_error_after_settle", "max_true_position_error_after_settle", "max_abs_phi",
            "longest_stop", "fraction_stopped", "max_lag", "object_travel", "caged_fraction", "cart_travel",
            "held_fraction_after_grip", "wall_time")


def group_key(record: dict[str, Any]) -> tuple[str, str]:
    return record["config"], json.dumps(record.get("grid") or {}, sort_keys=True)


def group_label(key: tuple[str, str]) -> str:
    grid = json.loads(key[1])
    point = ", ".join(f"{k} = {v:.6g}" if isinstance(v, float) else f"{k} = {v}" for k, v in grid.items())
    return Path(key[0]).name + (f" [{point}]" if point else "")


def groups(records: list[dict[str, Any]]) -> dict[tuple[str, str], list[dict[str, Any]]]:
    out: dict[tuple[str, str], list[dict[str, Any]]] = {}
    for r in records:
        out.setdefault(group_key(r), []).append(r)
    return out


def error_metric(records: list[dict[str, Any]], criteria: dict[str, Any]) -> str | None:
    """The metric the ECDF and the worst-run list use: the first criterion on an error, else the headline error."""
    present = {k for r in records if r.get("metrics") for k in r["metrics"]}
    for name in criteria:
        if "error" in name and name in present:
            return name
    return next((m for m in ERROR_METRICS if m in present), next(iter(criteria), None))


def fmt(v: Any) -> str:
    if v is None or (isinstance(v, float) and math.isnan(v)):
        return "–"
    if isinstance(v, float):
        return f"{v:.4g}"
    return str(v)


def _values(runs: list[dict[str, Any]], metric: str) -> list[float]:
    out = []
    for r in runs:
        v = (r.get("metrics") or {}).get(metric)
        if isinstance(v, (int, float)) and not isinstance(v, bool):
            out.append(float(v))
    return out


def _ecdf_figure(path: Path, grouped: dict, metric: str, bound: dict[str, float] | None) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.2))
    lo, hi = math.inf, -math.inf
    for key, runs in grouped.items():
        x, y = stats.ecdf(_values(runs, metric))
        if x.size:
            ax.step([x[0], *x], [0.0, *y], where="post", label=f"{group_label(key)} (n = {x.size})")
            lo, hi = min(lo, x[0]), max(hi, x[-1])
    for side, value in (bound or {}).items():
        ax.axvline(value, color="k", ls="--", lw=1, label=f"criterion {side} = {value:g}")
        lo, hi = min(lo, value), max(hi, value)
    if lo > 0 and hi / lo > 20:  # errors span decades (and a bound far above them would squash a linear axis)
        ax.set_xscale("log")
    ax.set_xlabel(metric)
    ax.set_ylabel("fraction of runs <= x")
    ax.set_ylim(0, 1.02)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)


def write_report(out: str | Path, worst: int = 10) -> Path:
    """Writes DIR/report.md and its figures from runs.jsonl and the stored spec; returns the report's path."""
    out = Path(out)
    stored = store.read_campaign(out)
    spec = stored["spec"]
    criteria: dict[str, dict[str, float]] = spec.get("criteria", {})
    records = store.read_runs(out / store.RUNS)
    grouped = groups(records)
    figdir = out / "figures"
    figdir.mkdir(exist_ok=True)
    err = error_metric(records, criteria)
    lines = [f"# Campaign report: {out.name}", "",
             f"Spec: `{stored['spec_file']}` (copy in `spec.toml`), started {stored['created']}. "
             f"{len(records)} runs recorded in `runs.jsonl`, {sum(r['status'] != 'ok' for r in records)} failed; "
             f"engine {spec.get('engine') or 'of each config'}; "
             f"perturbations: {', '.join(f'{k} = {v}' for k, v in spec.get('perturb', {}).items()) or 'none'}.",
             f"Rewrite this report with `snakecpp campaign report {out}`.", ""]
    vers = Counter(json.dumps(r.get("versions"), sort_keys=True) for r in records)
    if len(vers) > 1:
        lines += ["**Runs come from different versions** (numbers may not be comparable):", ""]
        lines += [f"- {n} runs: `{v}`" for v, n in vers.most_common()] + [""]
    elif vers:
        lines += [f"Versions: `{next(iter(vers))}`", ""]

    # Success rates
    lines += ["## Success", ""]
    if criteria:
        lines += ["A run succeeds when every criterion holds: " + ", ".join(
            f"{m} {' and '.join(('<= ' if s == 'max' else '>= ') + f'{v:g}' for s, v in b.items())}"
            for m, b in criteria.items()) + ". A failed run (an error) counts as no success. Intervals: Wilson 95 %.",
            "", "| group | runs | failed | successes | rate | 95 % interval |" + "".join(
                f" {m} holds |" for m in criteria), "|---|---:|---:|---:|---:|---|" + "---:|" * len(criteria)]
        for key, runs in grouped.items():
            n = len(runs)
            k = sum(bool(r.get("success")) for r in runs)
            lo, hi = stats.wilson(k, n)
            per = "".join(f" {sum(bool((r.get('criteria') or {}).get(m)) for r in runs)}/{n} |" for m in criteria)
            lines.append(f"| {group_label(key)} | {n} | {sum(r['status'] != 'ok' for r in runs)} | {k} | "
                         f"{fmt(k / n if n else math.nan)} | [{fmt(lo)}, {fmt(hi)}] |{per}")
    else:
        lines.append("The spec has no [criteria]: no success rates.")
    lines.append("")

    # Metrics
    numeric = sorted({k for r in records for k, _ in store.iter_numeric(r.get("metrics"))})
    varying = [m for m in numeric if len({round(v, 12) for v in stats.finite(
        [v for r in records for k, v in store.iter_numeric(r.get("metrics")) if k == m])}) > 1]
    order = [m for m in list(criteria) + ([err] if err else []) + list(HEADLINE) if m in numeric]
    order = list(dict.fromkeys(order)) + [m for m in varying if m not in order]
    lines += ["## Metrics", "", "Median and 5 % / 95 % quantiles over the ok runs of each group (n: runs with a "
              "finite value).", "", "| metric | group | n | median | 5 % | 95 % | min | max |",
              "|---|---|---:|---:|---:|---:|---:|---:|"]
    for m in order:
        for key, runs in grouped.items():
            s = stats.summary(_values(runs, m))
            lines.append(f"| {m} | {group_label(key)} | {s['n']} | {fmt(s['median'])} | {fmt(s['q05'])} | "
                         f"{fmt(s['q95'])} | {fmt(s['min'])} | {fmt(s['max'])} |")
    constant = [m for m in numeric if m not in order]
    if constant:
        lines += ["", "The same in every run (or never finite): " + ", ".join(constant) + "."]
    lines.append("")

    # Runs that differ in nothing: the seed and the perturbations did not reach the engine.
    same = []
    for key, runs in grouped.items():
        ok = [r for r in runs if r["status"] == "ok"]
        if len(ok) >= 2:
            blobs = {json.dumps({k: v for k, v in r["metrics"].items() if k not in store.VOLATILE_METRICS},
                                sort_keys=True) for r in ok}
            if len(blobs) == 1:
                same.append(f"{group_label(key)} ({len(ok)} runs)")
    if same:
        lines += ["**Identical runs.** Every ok run of these groups has the same metrics, whatever its seed and "
                  "drawn perturbations, so the engine ignored them (the quantiles above are one sample): "
                  + "; ".join(same) + ".", ""]

    # Figures
    figs = list(dict.fromkeys(([err] if err else []) + list(criteria)))
    if figs:
        lines += ["## Distributions", ""]
        for m in figs:
            if not any(_values(runs, m) for runs in grouped.values()):
                continue
            name = f"ecdf_{m}.png"
            _ecdf_figure(figdir / name, grouped, m, criteria.get(m))
            lines += [f"![ECDF of {m}](figures/{name})", ""]

    # Worst runs and failures
    failed = [r for r in records if r["status"] != "ok"]
    lines += ["## Worst runs", ""]
    if err:
        def badness(r: dict[str, Any]) -> float:
            v = (r.get("metrics") or {}).get(err)
            return math.inf if v is None or not math.isfinite(v) else v

        ok = sorted((r for r in records if r["status"] == "ok"), key=badness, reverse=True)[:worst]
        lines += [f"The ok runs with the largest {err} (null counts as largest); reproduce one with its command.", "",
                  f"| run | group | seed | {err} | success | rerun |", "|---|---|---:|---:|---|---|"]
        for r in ok:
            lines.append(f"| {r['run_id']} | {group_label(group_key(r))} | {r['seed']} | "
                         f"{fmt((r['metrics'] or {}).get(err))} | {fmt(r.get('success'))} | "
                         f"`snakecpp campaign rerun {out} {r['run_id']} --out {out}/rerun/{r['run_id']}` |")
        lines.append("")
    if failed:
        lines += [f"## Failed runs ({len(failed)})", "", "| error | runs | e.g. |", "|---|---:|---|"]
        by_error = Counter((r.get("error") or "").splitlines()[0] if r.get("error") else "" for r in failed)
        for e, n in by_error.most_common():
            example = next(r["run_id"] for r in failed if (r.get("error") or "").startswith(e))
            lines.append(f"| {e.replace('|', '/')} | {n} | {example} |")
        lines += ["", "Each record in runs.jsonl has the traceback.", ""]
    path = out / "report.md"
    path.write_text("\n".join(lines) + "\n")
    return path
