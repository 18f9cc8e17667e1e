#!/usr/bin/env bash
# The whole test suite: C++ unit tests (ctest), then the Python tests (pytest). Does its own set-up.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/setup.sh --test
source scripts/compiler.sh
export CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-2}"
# MuJoCo renders offscreen through EGL on the CPU (no display on CI).
export MUJOCO_GL="${MUJOCO_GL:-egl}"
# The apps are built (and installed) by pip above; here only the tests.
cmake -S . -B build/cpp -DSNAKECPP_BUILD_TESTS=ON -DSNAKECPP_BUILD_PYTHON=OFF -DSNAKECPP_BUILD_APPS=OFF -DCMAKE_BUILD_TYPE=Release >/dev/null
cmake --build build/cpp
# The fuzz smoke is in there: every fuzz driver (cpp/tests/fuzz_*.cpp) is a ctest of 5 s on its seed corpus.
ctest --test-dir build/cpp --output-on-failure --timeout 600
# ASan + UBSan on the readers of outside data, the bus, the log, the config and the pose source (a few gtest
# executables and the fuzz drivers, in build/san-asan; docs/testing.md has its time). SNAKECPP_TEST_SANITIZERS=0
# skips it for a quicker local run; CI runs it. The whole suite, and TSan: scripts/run_sanitizers.sh.
if [[ "${SNAKECPP_TEST_SANITIZERS:-1}" == 1 ]]; then
  san_start=$SECONDS
  SAN_BUILD=build/san bash scripts/run_sanitizers.sh quick
  echo "run_tests: sanitizers quick: $((SECONDS - san_start)) s" >&2
fi
# python/ is not on sys.path, so `import snakecpp` is the installed package (with its compiled _core).
python3 -m pytest -ra tests
