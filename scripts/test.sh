#!/usr/bin/env bash
# The README's test command: installs what is missing, builds and runs the whole suite in
# the release preset, then again under AddressSanitizer + UndefinedBehaviorSanitizer.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
# chromium: the browser test of report.html (tests/report).
identune_install_packages chromium
jobs=$(identune_jobs)
for preset in release asan-ubsan; do
  echo "=== $preset ==="
  cmake --preset "$preset" >/dev/null
  cmake --build --preset "$preset" -j "$jobs"
  ctest --preset "$preset" -j "$jobs"
done
