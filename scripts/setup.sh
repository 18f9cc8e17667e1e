#!/usr/bin/env bash
# Set-up on Debian 12 as root, idempotent and quick when there is nothing to do:
#   scripts/setup.sh          what the main job needs (scripts/run_tracking.sh): the build's system packages, the package
#   scripts/setup.sh --test   and what the test suite needs (scripts/run_tests.sh): GoogleTest, EGL, clang's sanitizer
#                             runtimes (the quick ASan+UBSan set), the test extras
#   scripts/setup.sh --fuzz   the same as --test: libFuzzer comes with clang's runtimes (scripts/fuzz.sh)
# The builds use clang++ (scripts/compiler.sh): it compiles this code 3-5x faster than g++.
# The package is built and installed only when its sources changed since the last install by this script (a stamp of
# their contents under the interpreter's prefix); the build directory (build/) is kept, so a rebuild is incremental.
set -euo pipefail
cd "$(dirname "$0")/.."
with_tests=0
[[ "${1:-}" == "--test" ]] && with_tests=1
[[ "${1:-}" == "--fuzz" ]] && with_tests=1

apt_packages=(build-essential cmake pkg-config
              clang-14             # the compiler of the builds (scripts/compiler.sh)
              libeigen3-dev        # the core
              libtomlplusplus-dev  # the TOML config parser shared by the C++ apps and Python
              libceres-dev)        # calibration
if ((with_tests)); then
  apt_packages+=(libgtest-dev                             # C++ unit tests
                 libegl1 libegl-mesa0 libgl1-mesa-dri     # MuJoCo's offscreen rendering (MUJOCO_GL=egl) on the CPU
                 libclang-rt-14-dev)                      # -fsanitize=address,undefined[,fuzzer]: run_sanitizers.sh, fuzz.sh
fi
missing=()
for p in "${apt_packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -qq
  apt-get install -y -qq "${missing[@]}" >/dev/null
fi

source scripts/compiler.sh
# Two cores on the reference machine.
export CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-2}"
pip=(python3 -m pip install -q --disable-pip-version-check)

if ((with_tests)); then  # the test extras alone (no build): they are listed in pyproject.toml
  mapfile -t test_deps < <(python3 -c 'import tomllib; print("\n".join(tomllib.load(open("pyproject.toml", "rb"))["project"]["optional-dependencies"]["test"]))')
  "${pip[@]}" "${test_deps[@]}"
fi

# The package: rebuilt only when a source file of the build changed (or it is not importable).
stamp_dir="$(python3 -c 'import sys; print(sys.prefix)')/share/snakecpp"
stamp_file="$stamp_dir/source.sha256"
stamp="$( { find cpp python third_party -type f ! -path '*/__pycache__/*' ! -name '*.so' ! -name '*.pyc' -print0 \
            | sort -z | xargs -0 sha256sum; sha256sum CMakeLists.txt pyproject.toml README.md; } | sha256sum | cut -d' ' -f1)"
if [[ -f "$stamp_file" && "$(cat "$stamp_file")" == "$stamp" ]] \
   && (cd /tmp && python3 -c "import snakecpp._core" 2>/dev/null); then
  echo "setup: snakecpp is installed and up to date (sources unchanged)" >&2
else
  echo "setup: building and installing snakecpp" >&2
  "${pip[@]}" .
  mkdir -p "$stamp_dir"
  echo "$stamp" > "$stamp_file"
fi
