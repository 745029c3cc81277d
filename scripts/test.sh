#!/usr/bin/env bash
# The README's test command: installs what is missing, builds and runs the whole suite in
# the release preset, then again under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
# chromium: the browser test of report.html (tests/report); clang-14 and its runtime: the
# libFuzzer targets (fuzz/).
identune_install_packages chromium clang-14 libclang-rt-14-dev
jobs=$(identune_jobs)
for preset in release asan-ubsan; do
  echo "=== $preset ==="
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
done
echo "=== fuzz (a short, fixed number of runs per target; scripts/fuzz.sh runs longer) ==="
identune_build_fuzz
for target in csv model gains dims; do
  echo "fuzz $target"
  identune_run_fuzz "$target" -runs=20000 -seed=1
done
