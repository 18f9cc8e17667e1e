"""The redesign's behaviour check: every example on the current build against the same example on an older build.

    # once: the older build in its own virtualenv (here 88de503, the last commit before the one-loop redesign)
    git worktree add /tmp/old 88de503
    python3 -m venv /tmp/old-venv && /tmp/old-venv/bin/pip install /tmp/old
    # the check: runs each case with both interpreters, then bench/studies/compare_logs.py on the pair
    python3 bench/studies/behaviour_check.py --old-python /tmp/old-venv/bin/python --out /tmp/behaviour
    python3 bench/studies/behaviour_check.py --old-runs /tmp/behaviour/old --out /tmp/behaviour   # reuse old runs

Kinematic cases run the whole example and must agree to 1e-9 rad/s in u with the same mode at every selection
(issue 12's criterion). MuJoCo cases run 6 s and compare the first 5 s to 1e-6; after that the slip bursts make the
runs chaotic (docs/mujoco.md, "Sensitivity"). The old command line is `snakecpp simulate CONFIG --out DIR
[--engine mujoco]` without `--set`, so the shortened runs are configs that `include` the example. The old 3D
handcart on MuJoCo was `examples/handcart.toml --engine mujoco` (its weights of eq. (17) were `[engine] km` then);
it is `examples/handcart_mujoco.toml` now. Exits 1 if a case fails its tolerance.
"""
from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"

# name, old config, new config, engine, duration [s] (None: the example's), compared t < t_max, tolerance on |du|
CASES = [
    ("tracking", "tracking.toml", "tracking.toml", "kinematic", None, float("inf"), 1e-9),
    ("tracking_paper", "tracking_paper.toml", "tracking_paper.toml", "kinematic", None, float("inf"), 1e-9),
    ("tracking_limits", "tracking_limits.toml", "tracking_limits.toml", "kinematic", None, float("inf"), 1e-9),
    ("tracking_ring", "tracking_ring.toml", "tracking_ring.toml", "kinematic", None, float("inf"), 1e-9),
    ("caging", "caging.toml", "caging.toml", "kinematic", None, float("inf"), 1e-9),
    ("mujoco_tracking", "tracking.toml", "tracking.toml", "mujoco", 6.0, 5.0, 1e-6),
    ("mujoco_tracking_paper", "tracking_paper.toml", "tracking_paper.toml", "mujoco", 6.0, 5.0, 1e-6),
    ("mujoco_caging", "caging.toml", "caging.toml", "mujoco", 6.0, 5.0, 1e-6),
    ("mujoco_handcart", "handcart.toml", "handcart_mujoco.toml", "mujoco", 6.0, 5.0, 1e-6),
]


def _run(python: str, example: str, engine: str, duration: float | None, out: Path, tmp: Path) -> None:
    config = EXAMPLES / example
    if duration is not None:
        config = tmp / f"{out.name}.toml"
        config.write_text(f'include = ["{EXAMPLES / example}"]\n[control]\nduration = {duration}\n')
    cmd = [python, "-m", "snakecpp", "simulate", str(config), "--out", str(out), "--quiet"]
    if engine == "mujoco":
        cmd += ["--engine", "mujoco"]
    # Run outside the repository so that each interpreter imports its own installed package, not python/.
    subprocess.run(cmd, check=True, cwd=tmp, stdout=subprocess.DEVNULL)


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    src = p.add_mutually_exclusive_group(required=True)
    src.add_argument("--old-python", help="interpreter with the older build installed")
    src.add_argument("--old-runs", type=Path, help="runs of the older build made before (OUT/old of an earlier call)")
    p.add_argument("--out", type=Path, required=True, help="writes OUT/old/CASE and OUT/new/CASE")
    p.add_argument("--cases", nargs="*", default=[c[0] for c in CASES], choices=[c[0] for c in CASES])
    args = p.parse_args(argv)
    sys.path.insert(0, str(Path(__file__).parent))
    import compare_logs

    old_dir = args.old_runs or args.out / "old"
    failed = []
    with tempfile.TemporaryDirectory() as tmp:
        for name, old_cfg, new_cfg, engine, duration, t_max, tol in CASES:
            if name not in args.cases:
                continue
            if args.old_python:
                _run(args.old_python, old_cfg, engine, duration, old_dir / name, Path(tmp))
            _run(sys.executable, new_cfg, engine, duration, args.out / "new" / name, Path(tmp))
            print(f"{name}: ", end="", flush=True)
            if compare_logs.main([str(old_dir / name), str(args.out / "new" / name),
                                  "--t-max", str(t_max), "--tol", str(tol)]) != 0:
                failed.append(name)
    print("behaviour_check: " + (f"FAILED {failed}" if failed else "all cases within tolerance"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
