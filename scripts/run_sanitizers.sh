#!/usr/bin/env bash
# The C++ tests under the sanitizers, each in a build directory of its own (the normal build is not touched):
#
#   scripts/run_sanitizers.sh [all | quick | asan | tsan]      (default: all)
#     asan   every test of cpp/tests built with -fsanitize=address,undefined, then ctest; all but test_firmware_alloc,
#            which interposes malloc (cpp/tests/CMakeLists.txt)
#     tsan   the threaded parts built with -fsanitize=thread: the log ring (firmware/log_ring.hpp) and the selection
#            hand-off (control/selection_thread.hpp), through their gtests (TSAN_FILTERS below)
#     all    asan, then tsan
#     quick  asan on the outside-data parsers, the bus, the log, the config and the pose source only (a few gtest
#            executables and the fuzz drivers, below): what scripts/run_tests.sh adds with SNAKECPP_TEST_SANITIZERS=1
#
# Environment: SAN_BUILD (default build/san; the directories are $SAN_BUILD-asan and $SAN_BUILD-tsan), CXX for ASan
# (default clang++ when installed, else g++), TSAN_CXX for TSan (default g++, see below), CMAKE_BUILD_PARALLEL_LEVEL
# (default 2).
# Exits non-zero when a test fails or a sanitizer reports anything: every report aborts its test
# (-fno-sanitize-recover=all, halt_on_error=1), so no report can scroll past as a warning.
set -euo pipefail
cd "$(dirname "$0")/.."
mode="${1:-all}"
case "$mode" in all | quick | asan | tsan) ;; *) echo "usage: $0 [all | quick | asan | tsan]" >&2; exit 2 ;; esac
san_build="${SAN_BUILD:-build/san}"
if [[ -z "${CXX:-}" ]]; then
  if command -v clang++ >/dev/null; then CXX=clang++; elif command -v clang++-14 >/dev/null; then CXX=clang++-14; else CXX=g++; fi
fi
export CMAKE_BUILD_PARALLEL_LEVEL="${CMAKE_BUILD_PARALLEL_LEVEL:-2}"

# `quick` builds the target snakecpp_hostile_input_tests of cpp/tests/CMakeLists.txt: the packet parser, the bus,
# the NatNet readers, the config, the UDP pose source, the calibration readers (Motive CSV, joint log) and the fuzz
# drivers.
# The gtests of the threaded parts run under TSan: the selection thread's of test_control_loop, and all of
# test_firmware_loop (its loops write log.csv through the ring by default, [bus] log_thread = true, beside the
# selection thread, the emulated bus and the stop flag).
TSAN_TARGETS=(test_control_loop test_firmware_loop)
TSAN_FILTERS=('*Thread*:*Ring*' '*')

# TSan is built with g++ by default (TSAN_CXX): clang links its TSan runtime statically, with an operator new that
# clashes with the counting one of the allocation tests (allocation_counter.hpp, in test_control_loop), and its
# shared TSan runtime crashes at start; g++'s libtsan is shared, so the test's operator new replaces it.
TSAN_CXX="${TSAN_CXX:-g++}"

# -O1 keeps the sanitized tests fast enough; Debug keeps assert() and Eigen's index checks on; frame pointers give
# whole stacks in the reports.
configure() {  # DIR SANITIZER_FLAGS [COMPILER]
  cmake -S . -B "$1" -DCMAKE_CXX_COMPILER="${3:-$CXX}" -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG="-O1 -g" \
    -DCMAKE_CXX_FLAGS="$2 -fno-omit-frame-pointer -fno-sanitize-recover=all" \
    -DCMAKE_EXE_LINKER_FLAGS="$2" \
    -DSNAKECPP_BUILD_TESTS=ON -DSNAKECPP_BUILD_PYTHON=OFF -DSNAKECPP_BUILD_APPS=OFF -DSNAKECPP_SANITIZER_BUILD=ON >/dev/null
}

# A report is fatal (halt_on_error) and exits with a status no test uses; leaks are reported too.
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:exitcode=77:detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1${ASAN_OPTIONS:+:$ASAN_OPTIONS}"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1:exitcode=78${UBSAN_OPTIONS:+:$UBSAN_OPTIONS}"
export TSAN_OPTIONS="halt_on_error=1:exitcode=66:second_deadlock_stack=1${TSAN_OPTIONS:+:$TSAN_OPTIONS}"

run_asan() {  # [TARGET]: none = everything
  local dir="$san_build-asan"
  configure "$dir" "-fsanitize=address,undefined"
  if (($#)); then
    cmake --build "$dir" --target "$1"
  else
    cmake --build "$dir"
  fi
  # The executables not built (quick) leave a placeholder test NAME_NOT_BUILT each, which is not run.
  ctest --test-dir "$dir" --output-on-failure --timeout 1200 -E "_NOT_BUILT$"
}

run_tsan() {
  local dir="$san_build-tsan"
  configure "$dir" "-fsanitize=thread" "$TSAN_CXX"
  cmake --build "$dir" --target "${TSAN_TARGETS[@]}"
  local i
  for i in "${!TSAN_TARGETS[@]}"; do
    echo "tsan: ${TSAN_TARGETS[$i]} --gtest_filter=${TSAN_FILTERS[$i]}"
    "$dir/cpp/tests/${TSAN_TARGETS[$i]}" --gtest_filter="${TSAN_FILTERS[$i]}" --gtest_brief=1
  done
}

echo "run_sanitizers: $mode with $CXX (TSan: $TSAN_CXX) in $san_build-*" >&2
case "$mode" in
  all) run_asan; run_tsan ;;
  quick) run_asan snakecpp_hostile_input_tests ;;
  asan) run_asan ;;
  tsan) run_tsan ;;
esac
echo "run_sanitizers: $mode: no sanitizer report, every test passed" >&2
