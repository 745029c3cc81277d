"""identune.fleet.fit_many on a local Dask cluster against `identune batch` on the same files.

A fleet of 20 generated recordings (first- and second-order plants with deadtime, seeded
noise, 2001 samples at 1 ms) and one corrupt file is fitted by `identune batch --jobs 2`
and by fit_many on a LocalCluster of 2 worker processes: the tables must agree column for
column and number for number (the same doubles), also when a worker is killed mid-run.

Run: PYTHONPATH=build/release/python /usr/bin/python3 -m pytest tests/python/test_fleet.py
(IDENTUNE_EXE: the identune executable, default build/release/cli/identune).
"""
import json
import math
import os
import re
import signal
import subprocess
import threading
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

distributed = pytest.importorskip("distributed")

import identune  # noqa: E402
from identune.fleet import fit_many  # noqa: E402

ROOT = Path(__file__).resolve().parents[2]
EXE = Path(os.environ.get("IDENTUNE_EXE", ROOT / "build/release/cli/identune"))
COUNT = 20
TS = 0.001
# Cheap fits and a tiny GA: the point is the agreement, not the quality.
FIT = {"structures": ["P1D", "P2D"]}
TUNE = {"population": 12, "generations": 6, "horizon_s": 0.4}


def batch_arguments(options):
    """The CLI form of fit_many's options, as the test passes them to `identune batch`."""
    arguments = []
    for name, value in options.items():
        value = ",".join(value) if isinstance(value, list) else str(value)
        arguments += ["--" + name.replace("_", "-"), value]
    return arguments


def write_recording(path, i):
    """K e^(-theta s) / ((tau1 s + 1)(tau2 s + 1)) (tau2 = 0 for the odd ones), sampled
    exactly (zero-order hold) under multi-level steps, with seeded noise."""
    rng = np.random.default_rng(i + 1)
    n = 2001
    K, tau1, theta = 1.0 + 0.05 * i, 0.04 + 0.002 * i, 0.015 + 0.0005 * (i % 7)
    tau2 = 0.0 if i % 2 else 0.01
    hold = 200
    levels = rng.uniform(0.0, 5.0, size=n // hold + 1)
    u = np.repeat(levels, hold)[:n]
    u[:50] = 0.0
    delay = int(round(theta / TS))
    v = np.concatenate([np.zeros(delay), u[:-delay]])
    x1 = np.zeros(n)
    a1 = math.exp(-TS / tau1)
    for k in range(n - 1):
        x1[k + 1] = a1 * x1[k] + (1 - a1) * K * v[k]
    y = x1
    if tau2 > 0:
        a2 = math.exp(-TS / tau2)
        y = np.zeros(n)
        for k in range(n - 1):
            y[k + 1] = a2 * y[k] + (1 - a2) * x1[k]
    y = y + rng.normal(0.0, 0.02, size=n)
    t = np.arange(n) * TS
    np.savetxt(path, np.column_stack([t, u, y]), delimiter=",", header="time,u,y",
               comments="", fmt=["%.3f", "%.9g", "%.9g"])


def run_batch(source, out, *options):
    result = subprocess.run([str(EXE), "batch", str(source), "--out", str(out), "--jobs", "2",
                             *options], capture_output=True, text=True)
    assert result.returncode in (0, 2), result.stderr
    return result


@pytest.fixture(scope="module")
def fleet(tmp_path_factory):
    """A folder of COUNT recordings and one corrupt file (absolute paths: the workers read
    them), and batch's summary of it."""
    if not EXE.exists():
        pytest.skip(f"{EXE} not built (set IDENTUNE_EXE)")
    base = tmp_path_factory.mktemp("fleet")
    folder = base / "recordings"
    folder.mkdir()
    for i in range(COUNT):
        write_recording(folder / f"drive-{i:02}.csv", i)
    (folder / "drive-bad.csv").write_text("time,u,y\n0,0,0\n0.001,1,x\n")
    result = run_batch(folder, base / "out", *batch_arguments(FIT))
    assert "1 failed" in result.stdout
    return folder, base / "out"


@pytest.fixture(scope="module")
def client():
    with identune.fleet.local_cluster(2) as cluster:
        with distributed.Client(cluster) as c:
            yield c


def canonical(frame):
    """The table's rows with every absent value (NaN, None, the CSV's empty field) as None
    and every number as a float: what both tables can be compared in."""
    def value(v):
        if v is None or v == "" or (isinstance(v, float) and math.isnan(v)):
            return None
        if isinstance(v, (int, float, np.integer, np.floating)) and not isinstance(v, bool):
            return float(v)
        return v
    return [{k: value(v) for k, v in row.items()} for row in frame.to_dict("records")]


def read_summary(out):
    # round_trip: the exact double of each shortest round-trip number batch wrote.
    return pd.read_csv(out / "summary.csv", float_precision="round_trip")


def assert_same_table(table, summary):
    assert list(table.columns) == list(summary.columns)
    assert len(table) == len(summary)
    for got, want in zip(canonical(table), canonical(summary)):
        assert got == want, f"row {want['id']}"


def test_fit_many_on_a_folder_gives_batchs_summary(fleet, client):
    folder, out = fleet
    table = fit_many(folder, client=client, **FIT)
    assert_same_table(table, read_summary(out))
    assert (table["status"] == "ok").sum() == COUNT
    bad = table[table["id"] == "drive-bad"].iloc[0]
    assert bad["status"] == "failed"
    assert bad["exit_code"] == 2
    assert bad["error"].endswith("drive-bad.csv:3: column 'y': 'x' is not a number")
    assert table["samples"].max() == 2001


def test_fit_many_on_a_list_of_files_names_them_by_stem(fleet, client):
    folder, out = fleet
    files = sorted(str(p) for p in folder.glob("drive-*.csv"))
    table, results = fit_many(files, client=client, return_results=True, **FIT)
    assert_same_table(table, read_summary(out))
    models = json.loads((out / "drive-03" / "models.json").read_text())
    assert results["drive-03"] == {"models": models, "gains": None}
    assert results["drive-bad"] == {"models": None, "gains": None}


def test_fit_many_survives_a_worker_killed_mid_run(fleet):
    folder, out = fleet
    with identune.fleet.local_cluster(2) as cluster, distributed.Client(cluster) as client:
        pids = client.run(os.getpid)  # worker address -> its process id

        def state(dask_scheduler):
            """Our tasks' states, and the workers with one of them in progress."""
            tasks = {str(k): ts.state for k, ts in dask_scheduler.tasks.items()
                     if str(k).startswith("identune-fit-")}
            busy = [ws.address for ws in dask_scheduler.workers.values()
                    if any(str(ts.key).startswith("identune-fit-") for ts in ws.processing)]
            return tasks, busy

        killed = []
        stop = threading.Event()

        def killer():
            # Once a first recording is done, kill a worker that has one in progress.
            seen = set()
            while not stop.is_set():
                tasks, busy = client.run_on_scheduler(state)
                finished = [k for k in seen if tasks.get(k, "memory") == "memory"]
                seen |= tasks.keys()
                if finished and busy and busy[0] in pids:
                    os.kill(pids[busy[0]], signal.SIGKILL)
                    killed.append(pids[busy[0]])
                    return
                stop.wait(0.002)

        thread = threading.Thread(target=killer)
        thread.start()
        try:
            table = fit_many(folder, client=client, **FIT)
        finally:
            stop.set()
            thread.join()
        assert killed, "the fleet finished before a worker could be killed mid-recording"
        assert killed[0] not in client.run(os.getpid).values(), "the killed worker is gone"
    assert_same_table(table, read_summary(out))


def test_fit_many_tunes_as_batch_tune_does(tmp_path, client):
    recordings = tmp_path / "recordings"
    recordings.mkdir()
    for i in range(3):
        write_recording(recordings / f"r{i}.csv", i)
    # A manifest with an override on one row: fit_many reads it as batch does.
    manifest = tmp_path / "fleet.csv"
    manifest.write_text("id,file,ms\nr0,recordings/r0.csv,\nr1,recordings/r1.csv,1.6\n"
                        "r2,recordings/r2.csv,\n")
    out = tmp_path / "out"
    run_batch(manifest, out, "--tune", *batch_arguments({**FIT, **TUNE}))
    table, results = fit_many(str(manifest), client=client, tune=True, return_results=True,
                              **FIT, **TUNE)
    summary = read_summary(out)
    assert_same_table(table, summary)
    assert table["Kp"].notna().all()
    for recording_id in ("r0", "r1", "r2"):
        gains = json.loads((out / recording_id / "gains.json").read_text())
        # gains.json names its models.json by path: out/ID/ there, ID/ here.
        assert gains["model"].pop("file") == str(out / recording_id / "models.json")
        assert results[recording_id]["gains"]["model"].pop("file") == f"{recording_id}/models.json"
        assert results[recording_id]["gains"] == gains
    assert results["r1"]["gains"]["ms_limit"] == 1.6


@pytest.mark.skipif(not hasattr(identune, "read"), reason="needs identune.read (bind_core)")
def test_fit_many_on_recordings_in_memory(fleet, client):
    folder, out = fleet
    files = sorted(str(p) for p in folder.glob("drive-0*.csv"))
    table = fit_many([identune.read(f) for f in files], client=client, **FIT)
    summary = read_summary(out)
    summary = summary[summary["id"].isin([Path(f).stem for f in files])].reset_index(drop=True)
    assert table["sha256"].isna().all(), "a recording in memory has no SHA-256"
    assert_same_table(table.drop(columns="sha256"), summary.drop(columns="sha256"))


def test_fit_many_refuses_a_bad_manifest_with_batchs_message(tmp_path):
    manifest = tmp_path / "fleet.csv"
    manifest.write_text("id,file,colour\nr0,r0.csv,red\n")
    result = subprocess.run([str(EXE), "batch", str(manifest), "--out", str(tmp_path / "out")],
                            capture_output=True, text=True)
    message = result.stderr.strip().removeprefix("identune: ")
    assert "unknown column 'colour'" in message
    with pytest.raises(identune.InvalidInputError, match=re.escape(message)):
        fit_many(str(manifest))


def test_fit_many_refuses_an_invalid_option_before_sending_work(fleet):
    folder, _ = fleet
    with pytest.raises(identune.InvalidInputError, match="--max-delay-s"):
        fit_many(folder, max_delay_s=-1)


def test_local_cluster_workers_keep_glibcs_adaptive_mmap_threshold(client):
    # Dask's default sets MALLOC_TRIM_THRESHOLD_ in its workers, which fixes glibc's mmap
    # threshold and made every recording 45 % slower (fleet._worker_environment).
    assert set(client.run(lambda: os.environ.get("MALLOC_TRIM_THRESHOLD_")).values()) == {None}
    assert len(client.run(os.getpid)) == 2
