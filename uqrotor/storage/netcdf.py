"""netCDF4 files: compressed, atomic writes and chunked campaign stores.

==========================  ================================================================
function                    job
==========================  ================================================================
:func:`write_dataset`       write a dataset (zlib level 4 on numeric variables) to a temporary
                            file in the target folder, then ``os.replace`` it (atomic)
:func:`open_results`        open a results file, or a chunk folder merged along ``sample``,
                            fully loaded (the file is closed on return)
:func:`merge_chunks`        concatenate chunk datasets along ``sample`` in index order
:class:`ChunkStore`         the checkpoint folder of a campaign: one file per completed chunk
==========================  ================================================================

A crash (even ``kill -9``) leaves either a complete chunk file or none: chunks are written
under a temporary name and renamed. xarray's ``mode="a"`` cannot append along a dimension,
which is why a campaign keeps one file per chunk and merges at the end.
"""

from __future__ import annotations

import os
import re
import tempfile
from collections.abc import Iterable
from pathlib import Path

import numpy as np
import xarray as xr

from uqrotor.errors import DataFileError

__all__ = ["write_dataset", "open_results", "merge_chunks", "ChunkStore"]

_CHUNK_RE = re.compile(r"^chunk_(\d{8})\.nc$")


def _encoding(ds: xr.Dataset, level: int) -> dict:
    enc = {}
    for name, var in ds.variables.items():
        if np.issubdtype(var.dtype, np.number) or var.dtype == bool:
            enc[name] = {"zlib": True, "complevel": level}
    return enc


def write_dataset(ds: xr.Dataset, path: str | os.PathLike, *, complevel: int = 4) -> Path:
    """Write ``ds`` to netCDF4 with zlib compression, atomically.

    Parameters
    ----------
    ds : xarray.Dataset
    path : path-like
        Target file; its folder must exist and be writable.
    complevel : int
        zlib level 1-9.

    Returns
    -------
    pathlib.Path
        The written file.
    """
    path = Path(path)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        ds.to_netcdf(tmp, engine="netcdf4", format="NETCDF4", encoding=_encoding(ds, complevel))
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def _load(path: Path) -> xr.Dataset:
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            return ds.load()
    except (OSError, ValueError) as exc:
        raise DataFileError(f"results file {str(path)!r} could not be read: {exc}") from None


def merge_chunks(chunks: Iterable[xr.Dataset]) -> xr.Dataset:
    """Concatenate campaign chunks along ``sample``, sorted by sample index.

    Variables missing from some chunks (a QoI first seen later) are filled with NaN. The
    attributes of the first chunk are kept.
    """
    chunks = list(chunks)
    if not chunks:
        raise DataFileError("no chunk to merge")
    names = []
    for c in chunks:
        names += [n for n in c.data_vars if n not in names]
    filled = []
    for c in chunks:
        for n in names:
            if n not in c.data_vars:
                ref = next(k[n] for k in chunks if n in k.data_vars)
                shape = [c.sizes["sample"] if d == "sample" else ref.sizes[d] for d in ref.dims]
                c = c.assign({n: (ref.dims, np.full(shape, np.nan), ref.attrs)})
        filled.append(c)
    out = xr.concat(filled, dim="sample", data_vars="minimal", coords="minimal",
                    compat="override", join="outer", combine_attrs="override")
    return out.sortby("sample")


def open_results(path: str | os.PathLike, kind: str | None = None) -> xr.Dataset:
    """Open a uqrotor results file, or a campaign chunk folder (chunks merged).

    Parameters
    ----------
    path : path-like
        A ``.nc`` file, or a folder of ``chunk_*.nc`` files (a campaign's checkpoint).
    kind : str, optional
        Schema kind the dataset must follow (``"campaign"``, ...), checked by
        :func:`uqrotor.storage.schema.validate_dataset`; a mismatch names the file.

    Returns
    -------
    xarray.Dataset
        Loaded into memory; no file stays open.

    Raises
    ------
    DataFileError
        The path does not exist, is not netCDF, the folder holds no chunk, or the dataset is
        not a uqrotor dataset of ``kind`` (the message names the file).
    """
    path = Path(path)
    if path.is_dir():
        ds = ChunkStore(path).merged()
    elif not path.exists():
        raise DataFileError(f"results path must be an existing .nc file or chunk folder, "
                            f"got {str(path)!r}")
    else:
        ds = _load(path)
    if kind is not None:
        from uqrotor.errors import SchemaError
        from uqrotor.storage.schema import validate_dataset

        try:
            validate_dataset(ds, kind)
        except SchemaError as exc:
            found = ds.attrs.get("uqrotor_schema")
            what = (f"a {found!r} dataset" if found else "not a uqrotor dataset (no "
                    "uqrotor_schema attribute)")
            raise DataFileError(f"{str(path)!r} must be a uqrotor {kind} dataset, got "
                                f"{what}: {exc}") from None
    return ds


class ChunkStore:
    """Checkpoint folder of a campaign: ``chunk_<first sample:08d>.nc`` per completed chunk.

    Parameters
    ----------
    directory : path-like
        Created if missing.
    chunk_size : int
        Samples per chunk; chunk ``k`` holds samples ``k*chunk_size .. (k+1)*chunk_size-1``.
    """

    def __init__(self, directory: str | os.PathLike, chunk_size: int | None = None):
        self.directory = Path(directory)
        self.chunk_size = chunk_size

    def ensure(self) -> None:
        """Create the folder (and parents)."""
        self.directory.mkdir(parents=True, exist_ok=True)

    def chunk_path(self, first: int) -> Path:
        """File of the chunk starting at sample ``first``."""
        return self.directory / f"chunk_{first:08d}.nc"

    def completed_chunks(self) -> list[int]:
        """First sample index of every chunk on disk, ascending."""
        if not self.directory.is_dir():
            return []
        firsts = []
        for p in self.directory.iterdir():
            m = _CHUNK_RE.match(p.name)
            if m:
                firsts.append(int(m.group(1)))
        return sorted(firsts)

    def completed_samples(self) -> np.ndarray:
        """Sample indices stored in the chunks on disk (sorted)."""
        done = [np.asarray(_load(self.chunk_path(f))["sample"].values)
                for f in self.completed_chunks()]
        return np.sort(np.concatenate(done)) if done else np.zeros(0, dtype=np.int64)

    def read_chunk(self, first: int) -> xr.Dataset:
        """The chunk starting at sample ``first``, loaded."""
        return _load(self.chunk_path(first))

    def write_chunk(self, ds: xr.Dataset) -> Path:
        """Write one chunk atomically (named after its first sample)."""
        self.ensure()
        first = int(np.min(ds["sample"].values))
        return write_dataset(ds, self.chunk_path(first))

    def merged(self) -> xr.Dataset:
        """All chunks concatenated along ``sample``."""
        firsts = self.completed_chunks()
        if not firsts:
            raise DataFileError(f"chunk folder {str(self.directory)!r} holds no chunk_*.nc")
        return merge_chunks(_load(self.chunk_path(f)) for f in firsts)

    def clear(self) -> None:
        """Delete every chunk file (and temporary leftovers) of the folder."""
        if not self.directory.is_dir():
            return
        for p in self.directory.iterdir():
            if _CHUNK_RE.match(p.name) or (p.name.startswith(".chunk_") and
                                           p.name.endswith(".tmp")):
                p.unlink()
