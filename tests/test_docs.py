"""Every code block of the README and of docs/ runs as written, from the repository's root; the config key tables
of docs/configuration.md are the schema's; every document the project cites exists.

Blocks are fenced with a language: ``python`` blocks run in one interpreter each, ``sh`` / ``bash`` blocks in bash
with ``set -e``, ``toml`` blocks must parse as configs (a fragment of the schema), ``cpp`` blocks must compile
against the headers. Blocks without a language (usage lines, file layouts) are text. The one exception is the
README's two commands: `run_tests.sh` would run this very test, so that line is checked to name an existing
script, not run.
"""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

import pytest

import snakecpp as sc
from snakecpp import schema

ROOT = Path(__file__).resolve().parents[1]
DOCS = [ROOT / "README.md"] + sorted((ROOT / "docs").glob("*.md"))
FENCE = re.compile(r"^```(\w*)[^\n]*\n(.*?)^```", re.M | re.S)


def blocks(language: str):
    for page in DOCS:
        for i, m in enumerate(FENCE.finditer(page.read_text())):
            lang = m.group(1)
            if lang == language or (language == "sh" and lang in ("sh", "bash")):
                yield pytest.param(page, m.group(2), id=f"{page.relative_to(ROOT)}#{i}")


@pytest.mark.slow
@pytest.mark.parametrize("page, code", list(blocks("python")))
def test_python_blocks_run(page, code, tmp_path):
    r = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True, timeout=900)
    assert r.returncode == 0, f"{page.name}:\n{code}\n--- stderr ---\n{r.stderr[-3000:]}"


@pytest.mark.slow
@pytest.mark.parametrize("page, code", list(blocks("sh")))
def test_shell_blocks_run(page, code, tmp_path):
    lines = []
    for line in code.splitlines():
        if re.match(r"\s*bash scripts/run_tests\.sh\b", line):
            assert (ROOT / "scripts" / "run_tests.sh").is_file()  # running it here would run this test again
            continue
        lines.append(line)
    script = "set -euo pipefail\n" + "\n".join(lines) + "\n"
    r = subprocess.run(["bash", "-c", script], cwd=ROOT, capture_output=True, text=True, timeout=1800)
    assert r.returncode == 0, f"{page.name}:\n{code}\n--- stderr ---\n{r.stderr[-3000:]}"


#: How a user's program builds against the header-only core: the include folder, Eigen and toml++ (system packages,
#: as third_party/cmake/SnakecppDependencies.cmake finds them), threads for the pty emulator.
CXX_FLAGS = ["-std=c++17", "-O1", f"-I{ROOT / 'cpp' / 'include'}", "-I/usr/include/eigen3", "-pthread"]


@pytest.mark.slow
@pytest.mark.parametrize("page, code", list(blocks("cpp")))
def test_cpp_blocks_compile_and_run(page, code, tmp_path):
    """A block with main() is a program: it compiles and exits with 0. Any other block compiles as a translation
    unit (fragments belong in ```text)."""
    src = tmp_path / "block.cpp"
    src.write_text(code)
    program = "int main(" in code
    out = tmp_path / ("block" if program else "block.o")
    cmd = ["c++", *CXX_FLAGS, str(src), "-o", str(out)] if program else ["c++", *CXX_FLAGS, "-c", str(src), "-o",
                                                                            str(out)]
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=600)
    assert r.returncode == 0, f"{page.name}:\n{code}\n--- compiler ---\n{r.stderr[-3000:]}"
    if program:
        r = subprocess.run([str(out)], capture_output=True, text=True, timeout=300)
        assert r.returncode == 0, f"{page.name}: the program exited with {r.returncode}\n{r.stdout[-2000:]}{r.stderr[-2000:]}"


@pytest.mark.parametrize("page, code", list(blocks("toml")))
def test_toml_blocks_are_configs(page, code):
    sc.parse_config(code, str(page))  # ValueError names the key that the schema does not know


def test_configuration_page_is_the_schema():
    text = (ROOT / "docs" / "configuration.md").read_text()
    start = text.index("<!-- generated: snakecpp keys --markdown -->") + len("<!-- generated: snakecpp keys --markdown -->")
    end = text.index("<!-- end of generated -->")
    assert text[start:end].strip() == schema.markdown().strip(), (
        "docs/configuration.md is out of date: run `snakecpp keys --markdown` and paste it between the markers")


def test_every_cited_document_exists():
    cited = set()
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True).stdout.split()
    for f in files:
        p = ROOT / f
        if p.suffix in (".png", ".json") or f.startswith("third_party") or not p.is_file():
            continue
        for m in re.finditer(r"\bdocs/[A-Za-z0-9_./-]+\.md\b", p.read_text(errors="ignore")):
            cited.add(m.group(0))
    missing = sorted(c for c in cited if not (ROOT / c).is_file())
    assert not missing, f"cited but missing: {missing}"
    outside = "DESIGN" + ".md"  # the starting notes live outside the repository; nothing may cite them
    citing = [f for f in files if (ROOT / f).is_file() and not f.endswith((".png", ".json"))
              and outside in (ROOT / f).read_text(errors="ignore")]
    assert not citing, f"{citing} cite {outside}, which the repository does not contain"
