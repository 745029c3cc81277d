#!/usr/bin/env bash
# The README's first command: installs what is missing, builds the release preset and runs
# the main job on the shipped default recording.
set -euo pipefail
cd "$(dirname "$0")/.."
source scripts/common.sh
identune_install_packages
identune_build_release identune
echo "identune: built build/release/cli/identune" >&2
# --force: the demo may be run again; it replaces the files of its previous run.
build/release/cli/identune run --force "$@"
