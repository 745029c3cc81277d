#!/usr/bin/env bash
# The README's first command: installs what is missing, builds the release preset and runs
# the main job on the shipped default recording.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
identune_install_packages
identune_build_release identune
echo "identune: built build/release/cli/identune" >&2
if cmake --build --preset release --target help | grep -q identune_python_package; then
  cmake --build --preset release --target identune_python_package -j "$(identune_jobs)" >/dev/null
  echo "identune: built the Python package: PYTHONPATH=build/release/python $(identune_python)" >&2
fi
# --force: the demo may be run again; it replaces the files of its previous run.
build/release/cli/identune run --force "$@"
