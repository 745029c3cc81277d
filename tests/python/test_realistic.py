"""identune.fit with the defaults (auto) on recordings that look like real drives, made by the
one generator the C++ tests use (tests/support/realistic_recording.h, written to CSV by
identune_realistic_recordings), and on the real recordings of ../shared/datasets/real.

IDENTUNE_RECORDINGS_EXE names the generator (default: beside the identune executable's
build folder). Under CI=true a missing real recording is a failure, elsewhere a skip.
"""
import json
import os
import subprocess
from pathlib import Path

import pytest

import identune

ROOT = Path(__file__).resolve().parents[2]
REAL = ROOT.parent / "shared" / "datasets" / "real"


@pytest.fixture(scope="module")
def recordings(exe, tmp_path_factory):
    default = Path(exe).parents[1] / "tests" / "support" / "identune_realistic_recordings"
    generator = Path(os.environ.get("IDENTUNE_RECORDINGS_EXE", default))
    if not generator.is_file():
        pytest.fail(f"{generator}: the recording generator is not built")
    folder = tmp_path_factory.mktemp("realistic")
    subprocess.run([str(generator), str(folder), "1"], check=True)
    return folder


def truth(folder, name):
    return json.loads((folder / f"{name}.json").read_text())


@pytest.mark.parametrize("name", ["dead_zone_motor", "position_staircase", "short_hold_stable",
                                  "closed_loop_position", "fleet_drive_p1d"])
def test_auto_recommends_the_generating_family(recordings, name):
    expected = truth(recordings, name)
    result = identune.fit(str(recordings / f"{name}.csv"))
    model = result.selected
    assert model.structure == expected["family"], result.recommendation
    assert ((model.input or {}).get("deadzone") is not None) == expected["dead_zone"]
    assert model.fit_percent >= 85.0
    # Every structure without a zero is a candidate: fitted, or screened out with a reason.
    considered = {m.structure for m in result.models}
    for out in result.screened_out:
        assert out["reason"]
        considered.add(out["structure"])
    assert {"P1D", "P2D", "P3D", "P0DI", "P1DI", "P2DI"} <= considered
    # The gain within 3 % (10 % in closed loop): K for P1D and P1DI, b0/a0 for P2D.
    p = model.parameters
    gain = p["K"] if "K" in p else p["b0"] / p["a0"]
    true_gain = expected["truth"][0] if expected["family"] != "P2D" else \
        expected["truth"][0] / expected["truth"][2]
    tolerance = 0.10 if name == "closed_loop_position" else 0.03
    assert gain == pytest.approx(true_gain, rel=tolerance)


@pytest.mark.parametrize("name,structure,dead_zone,floor", [
    ("dcmotor-l298n-staircase", "P1D", True, 91.15),
    ("daisy-dryer", "P2D", False, 85.7),
    ("motoshield-r1-aprbs", "P1D", False, 83.1),
])
def test_auto_on_the_real_recordings(name, structure, dead_zone, floor):
    path = REAL / name / "data.csv"
    if not path.is_file():
        if os.environ.get("CI") == "true":
            pytest.fail(f"{path} is missing under CI")
        pytest.skip(f"{path} is not beside the clone")
    model = identune.fit(str(path)).selected
    assert model.structure == structure
    assert ((model.input or {}).get("deadzone") is not None) == dead_zone
    assert model.fit_percent >= floor


def test_a_failing_candidate_prints_no_solver_log(recordings, capfd):
    # The position staircase makes the all-pole candidates fail evaluations (their poles
    # run off to the caps): nothing of Ceres' log reaches the interpreter's stderr.
    identune.fit(str(recordings / "position_staircase.csv"))
    captured = capfd.readouterr()
    assert "ResidualBlock" not in captured.err
    assert "InitGoogleLogging" not in captured.err
    assert captured.err == ""
