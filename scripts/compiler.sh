# Sourced by scripts/setup.sh and scripts/run_tests.sh: the C++ compiler of the package and test builds.
# clang++ when it is installed (setup.sh installs clang-14), else the system's c++. The core is template-heavy (Eigen
# solvers instantiated per matrix size): on the reference machine clang++ 14 compiles its largest files 3-5x faster
# than g++ 12 (cpp/tests/test_controller.cpp 51 s against 248 s, cpp/bindings/bind_control.cpp 77 s against 231 s;
# docs/testing.md, "Build time"). A CXX set by the caller wins. CMake reads CXX only when a build directory is
# first configured, so an existing one keeps its compiler.
if [[ -z "${CXX:-}" ]]; then
  if command -v clang++-14 >/dev/null; then export CXX=clang++-14
  elif command -v clang++ >/dev/null; then export CXX=clang++
  fi
fi
