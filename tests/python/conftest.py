"""Shared fixtures of the Python tests: the repository, the CLI executable (the tests
compare the package with it number for number and byte for byte) and the paper's data.

IDENTUNE_EXE names the executable (default: build/release/cli/identune); the package
under test is whichever `import identune` finds (scripts/test.sh installs it into a venv
with pip and runs these tests with that venv's interpreter).
"""
import os
import subprocess
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def root():
    return ROOT


@pytest.fixture(scope="session")
def exe():
    path = Path(os.environ.get("IDENTUNE_EXE", ROOT / "build" / "release" / "cli" / "identune"))
    if not path.is_file():
        pytest.fail(f"{path}: the identune executable is not built (set IDENTUNE_EXE)")
    return str(path)


@pytest.fixture(scope="session")
def paper_csv():
    return str(ROOT / "datasets" / "paper-servo" / "data.csv")


@pytest.fixture(scope="session")
def cli(exe):
    """cli("fit", FILE, "--out", OUT): runs the command, returns the completed process;
    fails the test on a non-zero exit unless check=False."""
    def run(*args, check=True):
        done = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and done.returncode != 0:
            pytest.fail(f"identune {' '.join(map(str, args))}: exit {done.returncode}: {done.stderr}")
        return done
    return run
