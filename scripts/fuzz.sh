#!/usr/bin/env bash
# Runs one libFuzzer target for longer than the test suite does:
#   scripts/fuzz.sh csv|mat|model|gains|dims SECONDS
# New interesting inputs go to build/fuzz/corpus/TARGET (the committed seeds in
# fuzz/corpus/TARGET are read, never written); a crash leaves its input in
# build/fuzz/artifacts/. Keep such an input in fuzz/regressions/TARGET/ once fixed.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
target=${1:?usage: scripts/fuzz.sh csv|mat|model|gains|dims SECONDS}
seconds=${2:?usage: scripts/fuzz.sh csv|mat|model|gains|dims SECONDS}
identune_install_packages clang-14 libclang-rt-14-dev
identune_build_fuzz
identune_run_fuzz "$target" "-max_total_time=$seconds"
