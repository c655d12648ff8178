"""Run a model over the samples of a design: locally (joblib/loky) or on Dask, with checkpoints.

The runner sees a model only through the :class:`Model` protocol::

    model.evaluate(params: dict[str, float], rng: numpy.random.Generator)
        -> dict[str, float | numpy.ndarray]

``params`` holds every parameter by name (fixed ones included); ``rng`` is built from the
sample's own ``SeedSequence(entropy, spawn_key=(i,))`` (docs/design/rng.md), so a sample's
result does not depend on the number of workers or on the order samples finish. A model may
also have an ``outputs`` attribute, ``{name: OutputSpec}``, giving units, long names and the
extra dimensions of array QoIs (without it every QoI is a scalar of units ``"1"``).

Failures are data, not crashes. The status of a sample (:data:`uqrotor.storage.schema.
STATUS_CODES`) is taken from what the model raises:

=========================================  =====  ==========================================
raised by ``evaluate``                     code   meaning
=========================================  =====  ==========================================
nothing                                    0      ok (or the ``status`` key it returned)
``ConvergenceError`` (``EquilibriumError``)  1    a solve did not converge
``ContactError``                           2      journal contact
``TimeoutError``                           3      the sample's wall-clock budget ran out
any other ``Exception``                    4      other error (type and text in ``message``)
=========================================  =====  ==========================================

A model that handles failures itself may return ``"status"`` (int) and ``"message"`` (str)
entries. Failed samples keep NaN QoIs; the campaign goes on.

Execution backends (:func:`run_samples`): ``workers=1`` runs in-process; ``workers>1`` uses
joblib's loky process pool; ``scheduler=<address or distributed.Client>`` sends samples to a
Dask cluster, unchanged code. Completed samples are written in chunks (:class:`uqrotor.storage.
netcdf.ChunkStore`, atomic renames) as they finish; with ``resume=True`` only the chunks not on
disk are computed, and the merged dataset equals an uninterrupted run.
"""

from __future__ import annotations

import hashlib
import math
import time
import traceback
from collections.abc import Iterator, Mapping, Sequence
from dataclasses import dataclass
from typing import Any, Protocol, runtime_checkable

import numpy as np
import xarray as xr

from uqrotor.errors import ContactError, ConvergenceError, InvalidInputError
from uqrotor.storage.netcdf import ChunkStore, merge_chunks
from uqrotor.storage.schema import SCHEMA_CAMPAIGN, STATUS_CODES, variable_attrs
from uqrotor.validation import check_int, check_positive

__all__ = ["Model", "OutputSpec", "SampleResult", "evaluate_sample", "sample_rng",
           "run_samples", "status_from_exception", "inputs_table", "parse_scheduler",
           "check_scheduler"]


@runtime_checkable
class Model(Protocol):
    """Anything with ``evaluate(params, rng) -> {qoi name: float or array}``."""

    def evaluate(self, params: dict[str, float],
                 rng: np.random.Generator) -> Mapping[str, Any]:  # pragma: no cover
        ...


@dataclass(frozen=True)
class OutputSpec:
    """Description of one quantity of interest of a model.

    Attributes
    ----------
    units : str
        CF units string (``"m"``, ``"rad/s"``, ``"1"``).
    long_name : str
        Human-readable name for plots and reports.
    dims : tuple of str
        Dimensions after ``sample`` (``()`` for a scalar QoI).
    shape : tuple of int
        Sizes of ``dims`` (used to fill failed samples with NaN).
    """

    units: str = "1"
    long_name: str = ""
    dims: tuple[str, ...] = ()
    shape: tuple[int, ...] = ()


@dataclass(frozen=True)
class SampleResult:
    """Outcome of one sample: QoI values (empty on failure), status code, message, wall time (s)."""

    index: int
    outputs: dict[str, Any]
    status: int
    message: str
    wall_time: float


def sample_rng(entropy: int, index: int) -> np.random.Generator:
    """Generator of sample ``index``: ``SeedSequence(entropy, spawn_key=(index,))``."""
    return np.random.default_rng(np.random.SeedSequence(entropy, spawn_key=(int(index),)))


def status_from_exception(exc: BaseException) -> int:
    """Status code of a failed sample (see the module docstring)."""
    if isinstance(exc, ConvergenceError):
        return 1
    if isinstance(exc, ContactError):
        return 2
    if isinstance(exc, TimeoutError):
        return 3
    return 4


class _Alarm:
    """Raise ``TimeoutError`` in the main thread after ``seconds`` (Unix ``SIGALRM``).

    Elsewhere (a Dask worker thread, Windows) it does nothing: the model must then enforce
    its own budget. Compiled (numba) code is interrupted only when it returns to Python.
    """

    def __init__(self, seconds: float | None):
        self.seconds = seconds
        self.active = False

    def __enter__(self):
        import signal
        import threading

        if (self.seconds and hasattr(signal, "setitimer")
                and threading.current_thread() is threading.main_thread()):
            def _raise(signum, frame):
                raise TimeoutError(f"sample exceeded its wall-clock budget of "
                                   f"{self.seconds:g} s")

            self.previous = signal.signal(signal.SIGALRM, _raise)
            signal.setitimer(signal.ITIMER_REAL, self.seconds)
            self.active = True
        return self

    def __exit__(self, *exc):
        if self.active:
            import signal

            signal.setitimer(signal.ITIMER_REAL, 0)
            signal.signal(signal.SIGALRM, self.previous)
        return False


def evaluate_sample(model: Model, index: int, params: dict[str, float],
                    entropy: int, timeout: float | None = None) -> SampleResult:
    """Evaluate one sample, catching failures into a status (runs on the workers).

    ``timeout`` (s) is enforced with ``SIGALRM`` where possible (see :class:`_Alarm`).
    """
    t0 = time.perf_counter()
    try:
        with _Alarm(timeout):
            out = dict(model.evaluate(dict(params), sample_rng(entropy, index)))
    except Exception as exc:  # noqa: BLE001 - every failure becomes a recorded status
        last = traceback.extract_tb(exc.__traceback__)[-1:] or None
        where = f" (at {_source_name(last[0].filename)}:{last[0].lineno})" if last else ""
        return SampleResult(index, {}, status_from_exception(exc),
                            f"{type(exc).__name__}: {exc}{where}", time.perf_counter() - t0)
    status = int(out.pop("status", 0))
    message = str(out.pop("message", STATUS_CODES.get(status, "")))
    if status not in STATUS_CODES:
        status, message = 4, f"model returned unknown status {status}: {message}"
    return SampleResult(index, out, status, message, time.perf_counter() - t0)


def _source_name(filename: str) -> str:
    """A source file as ``uqrotor/...`` (``numpy/...``: from its package's parent folder)
    instead of an absolute path that differs between machines and workers."""
    import os
    import sys

    path = os.path.abspath(filename)
    package_parent = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
    roots = sorted({package_parent}
                   | {os.path.abspath(p) for p in sys.path if p}, key=len, reverse=True)
    for root in roots:
        if path.startswith(root + os.sep):
            return os.path.relpath(path, root).replace(os.sep, "/")
    return os.path.basename(path)


def _evaluate_batch(model: Model, items: list[tuple[int, dict[str, float]]],
                    entropy: int, timeout: float | None = None) -> list[SampleResult]:
    return [evaluate_sample(model, i, p, entropy, timeout) for i, p in items]


def inputs_table(inputs: Mapping[str, Sequence[float]] | Sequence[Mapping[str, float]],
                 ) -> list[dict[str, float]]:
    """Normalise ``{name: (n,) values}`` or ``[{name: value}, ...]`` to a list of dicts."""
    if isinstance(inputs, Mapping):
        arrays = {k: np.asarray(v, dtype=float).reshape(-1) for k, v in inputs.items()}
        sizes = {a.size for a in arrays.values()}
        if len(sizes) != 1:
            raise InvalidInputError(f"inputs must have the same length for every parameter, "
                                    f"got lengths {sorted(sizes)}")
        n = sizes.pop()
        return [{k: float(a[i]) for k, a in arrays.items()} for i in range(n)]
    return [{k: float(v) for k, v in row.items()} for row in inputs]


# ---------------------------------------------------------------------------------------------
# executors: each yields SampleResults in any order
# ---------------------------------------------------------------------------------------------
def _batches(items: list, size: int) -> list[list]:
    return [items[k:k + size] for k in range(0, len(items), size)]


def _run_serial(model, items, entropy, timeout) -> Iterator[SampleResult]:
    for i, p in items:
        yield evaluate_sample(model, i, p, entropy, timeout)


def _run_joblib(model, items, entropy, workers, batch, timeout) -> Iterator[SampleResult]:
    from joblib import Parallel, delayed

    par = Parallel(n_jobs=workers, backend="loky", return_as="generator_unordered")
    for results in par(delayed(_evaluate_batch)(model, b, entropy, timeout)
                       for b in _batches(items, batch)):
        yield from results


_SCHEMES = ("tcp", "tls", "ws", "wss")


def parse_scheduler(address: Any, name: str = "--scheduler") -> tuple[str, Any]:
    """``("local", n_workers)`` for ``local:N``, else ``("remote", "scheme://host:port")``.

    Accepted: ``local:N`` (a ``dask.distributed.LocalCluster`` of N worker processes started
    for the run), ``tcp://host:port`` (also ``tls``, ``ws``, ``wss``) or ``host:port`` (tcp).
    A malformed address raises :class:`InvalidInputError` naming ``name``.
    """
    import re

    text = str(address).strip() if isinstance(address, str) else None
    allowed = ("local:N (N worker processes on this machine), tcp://HOST:PORT or HOST:PORT "
               "(a running Dask scheduler)")
    if not text:
        raise InvalidInputError(f"{name} must be {allowed}, got {address!r}")
    if text.startswith("local:"):
        n = text[6:]
        if not n.isdigit() or int(n) < 1:
            raise InvalidInputError(f"{name} local:N must have an integer N >= 1 (worker "
                                    f"processes), got {address!r}")
        return "local", int(n)
    scheme, _, rest = text.rpartition("://")
    scheme = scheme or "tcp"
    if scheme == "inproc" and rest:  # a cluster in this process (LocalCluster(processes=False))
        return "remote", text
    m = re.fullmatch(r"(\[[0-9A-Fa-f:.]+\]|[A-Za-z0-9_.-]+):(\d{1,5})", rest)
    if scheme not in _SCHEMES or m is None or not 0 < int(m.group(2)) < 65536:
        raise InvalidInputError(f"{name} must be {allowed}, got {address!r}")
    return "remote", f"{scheme}://{m.group(1)}:{int(m.group(2))}"


def check_scheduler(address: Any, name: str = "--scheduler", timeout: float = 3.0) -> None:
    """Fail fast (``timeout`` s) when a remote scheduler address is unreachable.

    Opens and closes one TCP connection to the scheduler's host and port; a refused or
    timed-out connection raises :class:`InvalidInputError` naming ``name`` (a Dask client
    would retry for 30 s and then raise an internal ``OSError``). ``local:N`` and
    ``distributed.Client`` objects pass.
    """
    import socket

    if not isinstance(address, str):
        return
    kind, addr = parse_scheduler(address, name)
    if kind == "local" or addr.startswith("inproc://"):
        return
    host, port = addr.split("://", 1)[1].rsplit(":", 1)
    try:
        with socket.create_connection((host.strip("[]"), int(port)), timeout=timeout):
            pass
    except OSError as exc:
        reason = "timed out" if isinstance(exc, TimeoutError) else (exc.strerror or str(exc))
        raise InvalidInputError(f"{name} must be the address of a running Dask scheduler, got "
                                f"{address!r}: connecting to {host}:{port} failed ({reason}); "
                                "start one (dask scheduler) or use local:N") from None


def _run_dask(model, items, entropy, scheduler, batch, timeout) -> Iterator[SampleResult]:
    from distributed import Client, LocalCluster, as_completed

    own = not isinstance(scheduler, Client)
    cluster = None
    if own:
        kind, addr = parse_scheduler(scheduler, "scheduler")
        if kind == "local":
            cluster = LocalCluster(n_workers=addr, threads_per_worker=1, processes=True,
                                   dashboard_address=None)
            addr = cluster
        try:
            client = Client(addr, timeout=10)
        except (OSError, TimeoutError) as exc:
            if cluster is not None:
                cluster.close()
            raise InvalidInputError(f"scheduler must be reachable, got {scheduler!r}: "
                                    f"{type(exc).__name__}: {exc}") from None
    else:
        client = scheduler
    try:
        model_future = client.scatter(model, broadcast=True, hash=False)
        futures = [client.submit(_evaluate_batch, model_future, b, entropy, timeout,
                                 pure=False)
                   for b in _batches(items, batch)]
        for fut in as_completed(futures):
            yield from fut.result()
    finally:
        if own:
            client.close()
        if cluster is not None:
            cluster.close()


# ---------------------------------------------------------------------------------------------
# chunk datasets
# ---------------------------------------------------------------------------------------------
def _chunk_dataset(results: list[SampleResult], rows: list[dict[str, float]],
                   specs: Mapping[str, OutputSpec], input_attrs: Mapping[str, Mapping[str, str]],
                   fingerprint: str) -> xr.Dataset:
    results = sorted(results, key=lambda r: r.index)
    idx = np.array([r.index for r in results], dtype=np.int64)
    data: dict[str, Any] = {}
    for name in rows[0]:
        attrs = {"units": "1", "long_name": f"input {name}"}
        attrs.update(input_attrs.get(name, {}))
        data[f"input_{name}"] = ("sample", np.array([rows[k][name] for k in range(len(rows))]),
                                 attrs)
    names = list(specs)
    for r in results:
        names += [n for n in r.outputs if n not in names]
    for name in names:
        spec = specs.get(name)
        ok = [np.asarray(r.outputs[name], dtype=float) for r in results if name in r.outputs]
        if spec is None:
            shape = ok[0].shape if ok else ()
            spec = OutputSpec(dims=tuple(f"{name}_dim{k}" for k in range(len(shape))),
                              shape=shape)
        vals = np.full((len(results), *spec.shape), np.nan)
        for k, r in enumerate(results):
            if name in r.outputs:
                v = np.asarray(r.outputs[name], dtype=float)
                if v.shape != tuple(spec.shape):
                    raise InvalidInputError(f"model output {name!r} must have shape "
                                            f"{tuple(spec.shape)}, got {v.shape} (sample "
                                            f"{r.index})")
                vals[k] = v
        data[name] = (("sample", *spec.dims), vals,
                      {"units": spec.units, "long_name": spec.long_name or name})
    data["status"] = ("sample", np.array([r.status for r in results], dtype=np.int32),
                      variable_attrs("campaign", "status"))
    data["message"] = ("sample", np.array([r.message for r in results], dtype=object),
                       variable_attrs("campaign", "message"))
    return xr.Dataset(data, coords={"sample": ("sample", idx, {"units": "1",
                                                               "long_name": "sample index"})},
                      attrs={"uqrotor_schema": SCHEMA_CAMPAIGN, "run_fingerprint": fingerprint})


def _check_chunks(store: ChunkStore, firsts: list[int], fingerprint: str, chunk_size: int,
                  n: int) -> None:
    """Every chunk on disk is readable, of this run, and holds exactly its samples: checked
    before any sample is computed (a corrupt chunk found after hours of work is worse)."""
    from uqrotor.errors import DataFileError

    for first in firsts:
        path = store.chunk_path(first)
        try:
            ds = store.read_chunk(first)
        except DataFileError as exc:
            raise DataFileError(f"checkpoint chunk {str(path)!r} must be a readable netCDF "
                                f"file, got an unreadable one ({exc}): delete it and resume "
                                "again to recompute its samples") from None
        found = ds.attrs.get("run_fingerprint")
        if found != fingerprint:
            raise InvalidInputError(
                f"checkpoint folder {str(store.directory)!r} must hold chunks of this "
                f"campaign (fingerprint {fingerprint}), got {found!r} in {path.name}: the "
                "config, a file it reads, the seed or the samples changed; delete the folder "
                "to start again")
        expected = np.arange(first, min(n, first + chunk_size))
        got = np.asarray(ds["sample"].values) if "sample" in ds else np.zeros(0)
        if first % chunk_size or got.shape != expected.shape or np.any(got != expected):
            raise DataFileError(f"checkpoint chunk {str(path)!r} must hold samples "
                                f"{expected[0] if expected.size else first}.."
                                f"{expected[-1] if expected.size else first}, got "
                                f"{got.size} samples: delete it and resume again")


def run_fingerprint(rows: list[dict[str, float]], entropy: int, extra: str = "") -> str:
    """Hash of the inputs, seed and ``extra`` (model description): resume refuses a mismatch."""
    h = hashlib.sha256()
    h.update(str(int(entropy)).encode())
    h.update(extra.encode())
    for row in rows:
        h.update(repr(sorted(row.items())).encode())
    return h.hexdigest()[:16]


def run_samples(model: Model, inputs, *, seed_entropy: int, workers: int = 1,
                scheduler: Any = None, store: ChunkStore | None = None, chunk_size: int = 64,
                resume: bool = False, progress: bool = True,
                input_attrs: Mapping[str, Mapping[str, str]] | None = None,
                model_description: str = "",
                sample_timeout: float | None = None) -> xr.Dataset:
    """Evaluate ``model`` on every sample and return the ``campaign/1`` dataset.

    Parameters
    ----------
    model : Model
        Picklable (cloudpickle) object with ``evaluate(params, rng)``.
    inputs : mapping of str to array or sequence of mappings
        The samples' parameter values (fixed parameters included), by name.
    seed_entropy : int
        Entropy of the campaign's root ``SeedSequence`` (>= 0).
    workers : int
        Local processes (1: in-process, no pool). Ignored when ``scheduler`` is given.
    scheduler : str or distributed.Client, optional
        Address of a Dask scheduler (``"tcp://host:8786"``), ``"local:N"`` (a local cluster
        of N worker processes for this run) or a client; samples run there. Results are
        unpickled from it: use only a scheduler you trust.
    store : ChunkStore, optional
        Checkpoint folder; without it chunks stay in memory.
    chunk_size : int
        Samples per checkpoint chunk.
    resume : bool
        Keep the chunks already in ``store`` (they must come from the same inputs and seed)
        and compute only the others. Without ``resume`` a non-empty store is an error.
    progress : bool
        Show a tqdm progress bar with ETA (on stderr).
    input_attrs : mapping, optional
        ``{name: {"units": ..., "long_name": ...}}`` of the inputs.
    model_description : str
        Text identifying the model (part of the resume fingerprint).
    sample_timeout : float, optional
        Wall-clock budget per sample (s); an overrun is status 3. Enforced with ``SIGALRM``
        in the serial and loky backends (Unix), not in Dask worker threads.

    Returns
    -------
    xarray.Dataset
        ``campaign/1`` over ``sample`` (no provenance attributes: the caller adds them).

    Raises
    ------
    InvalidInputError
        Bad arguments, a non-empty store without ``resume``, chunks of another run.
    """
    rows = inputs_table(inputs)
    n = len(rows)
    check_int("samples", n, minimum=1)
    entropy = check_int("seed_entropy", seed_entropy, minimum=0)
    workers = check_int("workers", workers, minimum=1)
    chunk_size = check_int("chunk_size", chunk_size, minimum=1)
    if sample_timeout is not None:
        sample_timeout = check_positive("sample_timeout", sample_timeout, "s")
    specs = dict(getattr(model, "outputs", None) or {})
    input_attrs = dict(input_attrs or {})
    fingerprint = run_fingerprint(rows, entropy, f"{model_description}|chunk={chunk_size}")
    chunks: dict[int, xr.Dataset] = {}
    done_chunks: set[int] = set()
    if store is not None:
        existing = store.completed_chunks()
        if existing and not resume:
            raise InvalidInputError(
                f"checkpoint folder {str(store.directory)!r} must be empty unless resuming, "
                f"got {len(existing)} chunk files (use resume, or delete the folder)")
        if existing:
            _check_chunks(store, existing, fingerprint, chunk_size, n)
            done_chunks = {f // chunk_size for f in existing}
    n_chunks = math.ceil(n / chunk_size)
    todo = [k for k in range(n_chunks) if k not in done_chunks]
    items = [(i, rows[i]) for k in todo for i in range(k * chunk_size,
                                                       min(n, (k + 1) * chunk_size))]
    n_workers = workers if scheduler is None else 8
    batch = max(1, min(chunk_size, math.ceil(len(items) / (4 * n_workers)) if items else 1))
    if scheduler is not None:
        stream = _run_dask(model, items, entropy, scheduler, batch, sample_timeout)
    elif workers > 1 and len(items) > 1:
        stream = _run_joblib(model, items, entropy, workers, batch, sample_timeout)
    else:
        stream = _run_serial(model, items, entropy, sample_timeout)
    from tqdm.auto import tqdm

    pending: dict[int, list[SampleResult]] = {k: [] for k in todo}
    bar = tqdm(total=n, initial=n - len(items), unit="sample", desc="campaign",
               disable=not progress, mininterval=0.5, smoothing=0.1)
    n_failed = 0
    try:
        for res in stream:
            k = res.index // chunk_size
            pending[k].append(res)
            n_failed += res.status != 0
            bar.update(1)
            if n_failed:
                bar.set_postfix(failed=n_failed, refresh=False)
            lo, hi = k * chunk_size, min(n, (k + 1) * chunk_size)
            if len(pending[k]) == hi - lo:
                ds = _chunk_dataset(pending.pop(k), rows[lo:hi], specs, input_attrs,
                                    fingerprint)
                if store is not None:
                    store.write_chunk(ds)
                else:
                    chunks[k] = ds
    finally:
        bar.close()
    if store is not None:
        out = store.merged()
    else:
        out = merge_chunks(chunks[k] for k in sorted(chunks))
    out.attrs["uqrotor_schema"] = SCHEMA_CAMPAIGN
    out.attrs["run_fingerprint"] = fingerprint
    return out
