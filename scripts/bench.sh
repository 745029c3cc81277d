#!/usr/bin/env bash
# Builds the release preset and prints the Google Benchmark figures. Extra arguments go to
# the benchmark program (e.g. --benchmark_filter=Csv).
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
identune_install_packages
identune_build_release identune_bench
build/release/bench/identune_bench "$@"
