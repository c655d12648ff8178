"""Datasets on disk: one schema, compressed netCDF4, provenance.

==================================  =========================================================
module                              job
==================================  =========================================================
:mod:`uqrotor.storage.schema`       every dimension, variable and unit, once;
                                    :func:`validate_dataset` (raises ``SchemaError``)
:mod:`uqrotor.storage.netcdf`       atomic compressed writes, :func:`open_results` (a file
                                    or a campaign's chunk folder, merged), ``ChunkStore``
:mod:`uqrotor.storage.provenance`   versions, UTC time, git commit, config text, seed
==================================  =========================================================
"""

from uqrotor.storage.netcdf import ChunkStore, merge_chunks, open_results, write_dataset
from uqrotor.storage.provenance import provenance_attrs
from uqrotor.storage.schema import DIMENSIONS, STATUS_CODES, VARIABLES, validate_dataset

__all__ = ["open_results", "write_dataset", "merge_chunks", "ChunkStore", "provenance_attrs",
           "validate_dataset", "DIMENSIONS", "VARIABLES", "STATUS_CODES"]
