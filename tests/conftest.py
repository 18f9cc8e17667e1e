"""Shared fixtures: the repository root and the paper's setting."""
from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
EXAMPLES = ROOT / "examples"


@pytest.fixture
def paper_phi() -> np.ndarray:
    a = math.pi / 6
    return np.array([a, -a, -a, 0, 0, a, a, 0, 0])


@pytest.fixture
def paper_head() -> np.ndarray:
    return np.array([0.0, 0.0, math.pi])


def installed_program(name: str) -> str:
    """Path of a program that `pip install .` installs (next to the interpreter, or on PATH)."""
    import shutil
    import sys

    here = Path(sys.executable).parent / name
    if here.exists():
        return str(here)
    found = shutil.which(name)
    if not found:
        raise RuntimeError(f"{name} is not installed (pip install . puts it next to python)")
    return found


# One of bench/studies/robustness.py's random targets (seed 1, number 0): reachable as a pose, with a large turn on
# the way. Under the paper's eq. (20) on examples/tracking.toml it latches (tests/test_reselect_on_stop.py).
RANDOM_TARGET_0 = ("[target]\ntype = \"linear\"\nt_end = 120.0\nw_e = [0.009457299760205373, 0.3603709570607483, "
                   "-1.1179055465305456, -1.0569703118405809, 0.8605921513130079, 0.09881376047136808]\n")


def file_size_limit(limit: int):
    """A preexec_fn: files of the child may grow to `limit` bytes; a write past it writes up to the limit and then
    fails with EFBIG, as a disk that fills up mid-row fails with ENOSPC. SIGXFSZ is ignored (it would end the
    child), which an exec keeps."""
    import resource
    import signal

    def apply():
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, resource.RLIM_INFINITY))
    return apply


def tracking_variant(tmp_path: Path, name: str, control: str, target: str = RANDOM_TARGET_0):
    """Configuration A of docs/joint_limits.md, which these kinematic scenarios were measured with: the paper's
    settings (examples/tracking_paper.toml) with the predictive selection and reselect_on_stop, as
    examples/tracking.toml was before it took a smaller K_p, the scaling rule and the support margin for physics
    (docs/robustness.md). Then `control` lines in [control] and `target`, simulated in kinematics into tmp_path/name:
    (summary, log)."""
    from snakecpp.experiment import simulate
    from snakecpp.logs import read_log

    base = tmp_path / "configuration_a.toml"
    base.write_text(f'include = ["{EXAMPLES / "tracking_paper.toml"}"]\n[control]\nhorizon = 2.0\n'
                    'predict_joint_weight = 1.0\npredict_stop_weight = 10.0\nreselect_on_stop = true\n')
    path = tmp_path / f"{name}.toml"
    path.write_text(f'include = ["{base}"]\n[control]\n{control}\n{target}')
    return simulate(path, tmp_path / name, progress=False).summary, read_log(tmp_path / name)
