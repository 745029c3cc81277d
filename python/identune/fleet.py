"""identune.fleet: many recordings fitted (and tuned) as ``identune batch`` does, on Dask.

``fit_many`` sends one task per recording to a Dask distributed cluster, a local one by
default. Each task is the very computation of ``identune batch`` for one recording (the
C++ of workflow/batch_recording.h, on one thread, without the GIL), so the table
it returns has ``summary.csv``'s columns and numbers::

    from identune.fleet import fit_many
    table = fit_many("fleet/", max_delay_s=0.2)             # a folder, as batch reads it
    table = fit_many("fleet.csv", tune=True, ms=1.3)       # a manifest, with its overrides
    table, results = fit_many(paths, return_results=True)  # a list of files

On a cluster of several machines, start ``dask scheduler`` on one and
``dask worker tcp://HOST:8786`` on the others (each with identune installed), put the
recordings on a path every worker sees, and pass ``client=distributed.Client("tcp://HOST:8786")``.
"""
from __future__ import annotations

import json
import os
import uuid
import warnings
from pathlib import PurePath
from typing import Any, Dict, List, Optional, Sequence, Tuple, Union

from . import _core

__all__ = ["fit_many", "local_cluster"]

# A task that raised (after its retries) rather than returning its row, e.g. a worker that
# kept dying or could not import identune: the row says so with batch's exit code for an
# internal error.
_INTERNAL_ERROR = 70


def _arguments(tune: bool, options: Dict[str, Any]) -> List[str]:
    """batch's command-line arguments for fit_many's keyword options (fit_many keeps
    batch's option names, so that a fleet's options are the manifest's columns).

    ``max_delay_s=0.2`` is ``--max-delay-s=0.2`` (underscores become dashes, the case is
    kept: ``data_Ts`` is ``--data-Ts``); a list is joined by commas, True is the bare flag,
    False and None are left out (batch's default), and a float is spelt in its shortest
    round-trip form, so that batch parses the very same double.
    """
    def text(value: Any) -> str:
        if isinstance(value, bool):
            raise TypeError("a flag is given as True, not as a value")
        return repr(value) if isinstance(value, float) else str(value)

    args = ["--tune"] if tune else []
    for name, value in options.items():
        flag = "--" + name.replace("_", "-")
        if value is None or value is False:
            continue
        if value is True:
            args.append(flag)
        elif isinstance(value, (list, tuple)):
            args.append(f"{flag}={','.join(text(v) for v in value)}")
        else:
            args.append(f"{flag}={text(value)}")
    return args


def _worker_environment() -> Dict[str, Any]:
    """The environment Dask's Nannies give the workers they start, without
    MALLOC_TRIM_THRESHOLD_. Dask sets it (65536) to return freed memory to the system
    sooner; but setting it also turns off glibc's adaptive mmap threshold, so every large
    buffer of a fit becomes a fresh mapping whose pages are touched afresh, which made each
    recording 45 % slower than in `identune batch` (127 against 88 ms at 10^4 samples, on
    a machine where a first touch costs 10 us per page). Without it the workers fit as fast
    as batch."""
    import dask

    environ = dict(dask.config.get("distributed.nanny.pre-spawn-environ", default={}) or {})
    environ.pop("MALLOC_TRIM_THRESHOLD_", None)
    return environ


def local_cluster(n_workers: Optional[int] = None, **kwargs: Any):
    """A ``distributed.LocalCluster`` of worker processes for identune: ``n_workers``
    (default: one per core), one thread each, no dashboard port of its own, and the workers'
    environment without MALLOC_TRIM_THRESHOLD_ (see _worker_environment); ``kwargs`` go to
    LocalCluster. fit_many(client=None) uses one; start one yourself to keep it across
    calls: ``with local_cluster() as c, distributed.Client(c) as client: ...``."""
    import dask
    from distributed import LocalCluster

    # The Nannies read the environment when they are made (a worker they restart gets it
    # too), so the setting need only hold while the cluster starts.
    with dask.config.set({"distributed.nanny.pre-spawn-environ": _worker_environment()}):
        return LocalCluster(n_workers=n_workers or os.cpu_count() or 1, threads_per_worker=1,
                            processes=True, **{"dashboard_address": ":0", **kwargs})


def _is_path(value: Any) -> bool:
    return isinstance(value, (str, os.PathLike))


def _tasks(recordings: Any, arguments: List[str]) -> List[Tuple[str, Any, List[str]]]:
    """(id, file or Recording, the recording's own arguments) for each recording, in order."""
    if _is_path(recordings):
        plan = _core._plan(os.fspath(recordings), arguments)
        for note in plan["notes"]:
            warnings.warn(note, stacklevel=3)
        return [(r["id"], r["file"], r["arguments"]) for r in plan["recordings"]]
    items = list(recordings)
    for i, item in enumerate(items):
        if not _is_path(item) and not hasattr(item, "Ts"):
            raise _core.InvalidInputError(
                f"fit_many: recordings[{i}]: {type(item).__name__} is neither a path nor an "
                "identune.Recording")
    names = [os.fspath(item) if _is_path(item) else item.name for item in items]
    stems = [PurePath(name).stem for name in names]
    if "<array>" in names or len(set(stems)) != len(stems):
        stems = [str(i) for i in range(len(items))]
    own = _core._arguments(arguments)  # checked once, as batch checks its options
    return [(stem, os.fspath(item) if _is_path(item) else item, own)
            for stem, item in zip(stems, items)]


def _compute(task: Tuple[str, Any, List[str]], with_results: bool) -> Dict[str, Any]:
    """One recording on a worker: its summary.jsonl line, and the files' texts on request."""
    recording_id, source, arguments = task
    if isinstance(source, str):
        return _core._compute_file(recording_id, source, arguments, results=with_results)
    return _core._compute_recording(recording_id, source, arguments, results=with_results)


def _run(client: Any, tasks: Sequence[Tuple[str, Any, List[str]]], retries: int,
         with_results: bool) -> List[Dict[str, Any]]:
    """Each task's output, in the order of ``tasks``.

    The tasks are impure (``pure=False``: each call computes) with keys unique to this call.
    A worker that dies mid-task is replaced by its Nanny and the scheduler runs its tasks
    again elsewhere; a task that raises is retried ``retries`` times, then becomes a failed
    row, so that one lost recording never loses the others' results.
    """
    from distributed import as_completed

    token = uuid.uuid4().hex
    keys = [f"identune-fit-{token}-{i}" for i in range(len(tasks))]
    futures = client.map(_compute, list(tasks), key=keys, pure=False, retries=retries,
                         with_results=with_results)
    index = {future.key: i for i, future in enumerate(futures)}
    outputs: List[Optional[Dict[str, Any]]] = [None] * len(tasks)
    # with_results: the results come back in batches as they finish, not in one round trip
    # per future; raise_errors=False: a task that failed yields its exception.
    for future, result in as_completed(futures, with_results=True, raise_errors=False):
        i = index[future.key]
        if future.status == "error":
            recording_id, source, _ = tasks[i]
            file = source if isinstance(source, str) else source.name
            row = {"id": recording_id, "file": file, "status": "failed",
                   "exit_code": _INTERNAL_ERROR,
                   "error": f"dask: {type(result).__name__}: {result}",
                   "warnings": []}
            outputs[i] = {"row": json.dumps(row), "failed": True}
        else:
            outputs[i] = result
        future.release()
    return outputs  # type: ignore[return-value]


def fit_many(recordings: Union[str, "os.PathLike[str]", Sequence[Any]], client: Any = None,
             tune: bool = False, return_results: bool = False, retries: int = 3,
             **options: Any):
    """Fits (with ``tune=True`` also tunes) many recordings on Dask, as ``identune batch``.

    Parameters
    ----------
    recordings
        A manifest CSV or a folder, read exactly as ``identune batch SOURCE`` reads it (the
        manifest's ids, files relative to its folder and per-row overrides; a folder's
        ``*.csv`` and ``*.mat`` sorted by name, each id its name without the extension). Or a
        list of recording files and/or ``identune.Recording`` objects: the ids are their
        names' stems (a file's name without folder and extension, a Recording's ``name``
        likewise) when those are unique and no Recording is unnamed (``"<array>"``),
        otherwise the positions ``"0"``, ``"1"``, ... A Recording's row has its name as
        ``file`` and no ``sha256``.
        Relative paths are read from each worker's current folder: on a cluster, give
        absolute paths on a file system every worker sees.
    client
        A ``distributed.Client`` to send the work to. None: a ``distributed.LocalCluster``
        of worker processes on this machine (one per core, one thread each) is started and
        closed afterwards.
    tune
        Also tune each recording's recommended model (``batch --tune``): the table has the
        tuning's columns too.
    return_results
        Also return, by id, ``{"models": ..., "gains": ...}``: the parsed ``models.json`` and
        ``gains.json`` that batch writes into ``DIR/ID/`` (None where the recording did not
        make one; gains.json names its model file ``ID/models.json``).
    retries
        How often a task that raised is retried (Dask's ``retries``). A worker that dies is
        replaced and its recordings run again regardless.
    **options
        batch's options by their long names in snake_case: ``max_delay_s=0.2`` is
        ``--max-delay-s=0.2``, ``data_Ts=0.001`` is ``--data-Ts=0.001``; a list is joined by
        commas (``structures=["P1D", "P2D"]``); True gives a flag (``robust=True``); None
        and False leave an option out.

    Returns
    -------
    pandas.DataFrame
        One row per recording, in order, with exactly ``summary.csv``'s columns in its order
        and the same numbers (the same doubles). Absent values are NaN (numbers) or None;
        ``error`` is ``""`` for a recording that succeeded; ``warnings`` is the text
        ``summary.csv`` has: the warnings joined by ``"; "`` (``""`` for none). A recording
        that fails is a row with ``status`` ``"failed"``, its ``exit_code`` (2 invalid
        data, 3 numerical failure, 70 a task Dask could not complete) and ``error``; it
        never raises. With ``return_results=True``: ``(table, results)``.

    Raises
    ------
    identune.InvalidInputError
        An invalid option, manifest or folder, with ``identune batch``'s message (before any
        work is sent).
    """
    import pandas as pd

    tasks = _tasks(recordings, _arguments(tune, options))
    if client is None:
        from distributed import Client

        with local_cluster() as cluster, Client(cluster) as local:
            outputs = _run(local, tasks, retries, return_results)
    else:
        outputs = _run(client, tasks, retries, return_results)
    columns = _core._summary_columns(tune)
    rows = []
    for output in outputs:
        row = json.loads(output["row"])
        row["warnings"] = "; ".join(row.get("warnings") or [])
        rows.append(row)
    table = pd.DataFrame.from_records(rows, columns=columns)
    # A column of numbers and absent values is numeric (NaN where absent), as pandas reads
    # summary.csv: an integer column stays integral where no value is absent.
    for column in columns:
        values = [v for v in table[column] if v is not None]
        if all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in values):
            table[column] = pd.to_numeric(table[column])
    if not return_results:
        return table

    def parsed(text: Optional[str]) -> Any:
        return None if text is None else json.loads(text)

    results = {row["id"]: {"models": parsed(output.get("models")),
                           "gains": parsed(output.get("gains"))}
               for row, output in zip(rows, outputs)}
    return table, results
