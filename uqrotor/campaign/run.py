"""Run a campaign end to end: validate, sample (checkpointed), statistics, write."""

from __future__ import annotations

import hashlib
import os
from pathlib import Path
from typing import Any

import xarray as xr

from uqrotor.campaign.config import Campaign, load_campaign
from uqrotor.campaign.statistics import campaign_statistics
from uqrotor.errors import ConfigError
from uqrotor.storage.netcdf import ChunkStore, write_dataset
from uqrotor.storage.provenance import provenance_attrs
from uqrotor.storage.schema import validate_dataset
from uqrotor.uq.runner import run_samples


def model_description(campaign: Campaign, model: Any) -> str:
    """What identifies the model of a run (part of the resume fingerprint): its name, its
    merged config and the SHA-256 of the *content* of every file the config reads
    (``model.input_files``: ``{path: text}``, e.g. the rig file), so an edited rig between a
    kill and ``--resume`` is refused instead of mixing two models."""
    files = getattr(model, "input_files", None) or {}
    digests = sorted(hashlib.sha256(str(text).encode()).hexdigest()[:16]
                     for text in files.values())
    return (f"{campaign.model_name}:{sorted(campaign.model_config.items())}"
            + (f"|files:{','.join(digests)}" if digests else ""))


def remove_orphans(output: Path) -> list[Path]:
    """Delete the temporary files a killed final write left beside ``output``
    (``.<name>.*.tmp``, :func:`uqrotor.storage.netcdf.write_dataset`); returns them."""
    output = Path(output)
    if not output.parent.is_dir():
        return []
    gone = []
    for p in output.parent.glob(f".{output.name}.*.tmp"):
        try:
            p.unlink()
            gone.append(p)
        except OSError:
            pass
    return gone


def run_campaign(campaign: Campaign | str | os.PathLike, *, resume: bool = False,
                 progress: bool = True, workers: int | None = None,
                 scheduler: Any = None, output: str | None = None,
                 keep_chunks: bool = False) -> xr.Dataset:
    """Run a campaign end to end and write its dataset.

    Parameters
    ----------
    campaign : Campaign or path-like
        A loaded campaign or a TOML file (validated first, before any sample runs).
    resume : bool
        Reuse the checkpoint chunks of an interrupted run (``<output>.chunks/``).
    progress : bool
        Show the progress bar.
    workers, scheduler, output
        Override the config (``scheduler``: an address, ``"local:N"`` or a
        ``distributed.Client``; a ``[campaign] scheduler`` of a config file is used only
        when loaded with ``trust_config_scheduler=True``, see :func:`load_campaign`).
    keep_chunks : bool
        Keep the checkpoint folder after the final file is written.

    Returns
    -------
    xarray.Dataset
        The ``campaign/1`` dataset, also written to ``campaign.output`` (netCDF4, zlib).
    """
    if not isinstance(campaign, Campaign):
        campaign = load_campaign(campaign, output=output, workers=workers,
                                 scheduler=scheduler if isinstance(scheduler, str) else None,
                                 scheduler_option="scheduler")
    elif output is not None:
        campaign.output = Path(output)
    n_workers = workers if workers is not None else campaign.workers
    sched = scheduler if scheduler is not None else campaign.scheduler
    store = ChunkStore(campaign.chunk_dir)
    if not resume and store.completed_chunks():
        raise ConfigError(f"checkpoint folder {str(store.directory)!r} holds chunks of an "
                          "earlier run: resume it (--resume) or delete the folder",
                          file=campaign.file, key="campaign.output")
    remove_orphans(campaign.output)
    inert = "inert: not passed to the model"
    attrs = {p.name: {"units": p.units, "long_name": f"{p.name} ({p.path or inert})"}
             for p in campaign.space.parameters}
    model = campaign.build_model()
    ds = run_samples(model, campaign.inputs(), seed_entropy=campaign.seed, workers=n_workers,
                     scheduler=sched, store=store, chunk_size=campaign.chunk_size,
                     resume=resume, progress=progress, input_attrs=attrs,
                     sample_timeout=campaign.sample_timeout,
                     model_description=model_description(campaign, model.inner))
    ds = campaign_statistics(ds, campaign)
    ds.attrs.update(provenance_attrs(campaign.config_text, campaign.seed))
    validate_dataset(ds, "campaign")
    campaign.output.parent.mkdir(parents=True, exist_ok=True)
    write_dataset(ds, campaign.output)
    if not keep_chunks:
        store.clear()
        try:
            store.directory.rmdir()
        except OSError:
            pass
    return ds
