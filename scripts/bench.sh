#!/usr/bin/env bash
# Builds the release preset and prints the Google Benchmark figures. Extra arguments go to
# the benchmark program (e.g. --benchmark_filter=Csv).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
identune_install_packages
cmake --preset release >/dev/null
cmake --build --preset release --target identune_bench -j "$(identune_jobs)" >/dev/null
build/release/bench/identune_bench "$@"
