#!/usr/bin/env bash
# The whole test suite: C++ unit tests (ctest), then the Python tests (pytest). Does its own set-up.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
export CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-2}"
# MuJoCo renders offscreen through EGL on the CPU (no display on CI).
export MUJOCO_GL="${MUJOCO_GL:-egl}"
# The apps are built (and installed) by pip above; here only the tests.
cmake -S . -B build/cpp -DSNAKECPP_BUILD_TESTS=ON -DSNAKECPP_BUILD_PYTHON=OFF -DSNAKECPP_BUILD_APPS=OFF -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/cpp
ctest --test-dir build/cpp --output-on-failure --timeout 600
# python/ is not on sys.path, so `import snakecpp` is the installed package (with its compiled _core).
python3 -m pytest -ra tests
