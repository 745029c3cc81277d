#!/usr/bin/env bash
# The README's test command: installs what is missing, builds and runs the whole suite in
# the release preset, runs clang-tidy on the libraries and the CLI (when clang-tidy is
# installed; it is on a fresh machine), installs the Python package with pip into a venv
# and runs its tests (pytest), runs scripts/demo.sh in a fresh clone and checks what it
# prints (tests/scripts/demo_in_fresh_clone.sh), runs the C++ suite again under AddressSanitizer +
# UndefinedBehaviorSanitizer, then each fuzz target for a fixed number of inputs.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
# chromium: the browser test of report.html (tests/report); clang-14 and its runtime: the
# libFuzzer targets (fuzz/).
# ccache: a compiler cache that survives between runs on the same machine (a cold run only
# fills it); the tidy target keeps a cache of its own (scripts/tidy-cache).
identune_install_packages chromium clang-14 libclang-rt-14-dev ccache \
  "${IDENTUNE_PYTHON_TEST_PACKAGES[@]}"
identune_use_ccache
jobs=$(identune_jobs)
for preset in release asan-ubsan; do
  echo "=== $preset ==="
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
  if [ "$preset" = release ]; then
    if command -v clang-tidy >/dev/null; then
      echo "=== tidy (no findings allowed on analysis/ ident/ design/ workflow/ cli/ python/) ==="
      cmake --build --preset tidy
    else
      echo "=== tidy: skipped, clang-tidy is not installed ==="
    fi
    echo "=== python (pip install into build/venv, then pytest tests/python) ==="
    identune_python_tests
    echo "=== the demo in a fresh clone of HEAD (its build reuses this one's through ccache) ==="
    tests/scripts/demo_in_fresh_clone.sh
  fi
done
echo "=== fuzz (a short, fixed number of runs per target; scripts/fuzz.sh runs longer) ==="
identune_build_fuzz
for target in csv mat model gains dims; do
  echo "fuzz $target"
  identune_run_fuzz "$target" -runs=20000 -seed=1
done
