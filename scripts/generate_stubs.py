"""Writes the type stubs of the extension modules (python/snakecpp/_core/*.pyi) with pybind11-stubgen.

The stubs are generated from the installed build, never written by hand, so they cannot drift from the bindings;
tests/test_stubs.py regenerates them and fails if the checked-in files differ. After changing a binding:

    python3 scripts/generate_stubs.py          # needs the package installed (scripts/setup.sh) and pybind11-stubgen

A binding whose signature names a C++ type (a type bound after the function that uses it) makes pybind11-stubgen
report an error, and this script fails with it.
"""
from __future__ import annotations

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
TARGET = ROOT / "python" / "snakecpp" / "_core"
MODULE = "snakecpp._core"


def generate(out: Path | None) -> dict[str, str]:
    """Runs pybind11-stubgen on the installed module; returns {relative path: text} of the stubs."""
    with tempfile.TemporaryDirectory() as tmp:
        # Run outside the repository so that the installed package is imported, not python/snakecpp.
        r = subprocess.run([sys.executable, "-m", "pybind11_stubgen", MODULE, "--exit-code", "-o", tmp],
                           cwd=tmp, capture_output=True, text=True)
        if r.returncode != 0:
            raise RuntimeError(f"pybind11-stubgen failed:\n{r.stdout}{r.stderr}")
        folder = Path(tmp) / "snakecpp" / "_core"
        stubs = {p.relative_to(folder).as_posix(): p.read_text() for p in sorted(folder.rglob("*.pyi"))}
    if out is not None:
        if out.exists():
            shutil.rmtree(out)
        out.mkdir(parents=True)
        for rel, text in stubs.items():
            (out / rel).parent.mkdir(parents=True, exist_ok=True)
            (out / rel).write_text(text)
    return stubs


if __name__ == "__main__":
    written = generate(TARGET)
    print(f"generate_stubs: wrote {', '.join(written)} into {TARGET.relative_to(ROOT)}")
