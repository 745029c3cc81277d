#!/usr/bin/env bash
# The README's first command: installs what is missing, builds the release preset and runs
# the main job on the shipped default recording.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
identune_install_packages
identune_build_release identune
echo "identune: built build/release/cli/identune" >&2
# The target list is read whole before it is searched: `grep -q` in a pipe closes it at the
# first match, and under pipefail the build tool's SIGPIPE would make the test false.
targets=$(cmake --build --preset release --target help)
if grep -q identune_python_package <<<"$targets"; then
  cmake --build --preset release --target identune_python_package -j "$(identune_jobs)" >/dev/null
  echo "identune: built the Python package: PYTHONPATH=build/release/python $(identune_python)" >&2
fi
# --force: the demo may be run again; it replaces the files of its previous run.
build/release/cli/identune run --force "$@"
