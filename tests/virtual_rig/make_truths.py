"""Precompute the virtual rig's noise-free truths (nonlinear run-ups, order-tracked).

    python tests/virtual_rig/make_truths.py [--tables] [--rigs laval ...] [--causes ...]
                                            [--seeds 0 1 2] [--workers 1] [--force]

Writes ``tests/virtual_rig/truths/<rig>-<cause>-<seed>.nc`` (``virtual_truth/1``, with the
case labels) for every case not already there. The cases are deterministic in
``(rig, cause, seed)`` (:func:`cases.make_case`); the measurement layer is applied at test
time (:mod:`measure`). ``--tables`` first builds the missing film tables (minutes for the
grooved bearing).
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))

from cases import CONFOUND, EFFECTS, RIGS, case_set, make_case, rig_document  # noqa: E402

TRUTH_DIR = HERE / "truths"


def truth_path(case_name: str) -> Path:
    return TRUTH_DIR / f"{case_name}.nc"


def make_truth(case) -> Path:
    """Simulate one case and write its truth file."""
    from runs import run_case

    from uqrotor.storage.netcdf import write_dataset

    setup = RIGS[case.rig]
    ds = run_case(rig_document(case.rig), case.spec, planes=setup["planes"],
                  speed_bins=setup["bins"], runs=case.runs, labels=case.labels(),
                  run_options=setup["run"])
    TRUTH_DIR.mkdir(exist_ok=True)
    return write_dataset(ds, truth_path(case.truth_name))


def _one(case) -> str:
    t = time.time()
    make_truth(case)
    return f"{case.name}: {time.time() - t:.0f} s"


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--tables", action="store_true", help="build missing film tables first")
    p.add_argument("--rigs", nargs="*", default=list(RIGS))
    p.add_argument("--causes", nargs="*", default=[*EFFECTS, CONFOUND])
    p.add_argument("--seeds", nargs="*", type=int, default=[0])
    p.add_argument("--workers", type=int, default=1)
    p.add_argument("--force", action="store_true", help="recompute existing truths")
    a = p.parse_args(argv)
    if a.tables:
        from film_table import load_table

        for rig in a.rigs:
            b = rig_document(rig)["bearings"][0]
            load_table(b.get("layout", "full"), float(b["length"]) / float(b["diameter"]),
                       float(b.get("groove_width_deg", 20.0)), build=True)
    todo, names = [], set()
    extra = [make_case("laval", CONFOUND, s) for s in a.seeds] if "laval" in a.rigs and \
        CONFOUND in a.causes else []
    for c in case_set(a.rigs, [x for x in a.causes if x != CONFOUND], a.seeds) + extra:
        if c.truth_name in names or (not a.force and truth_path(c.truth_name).is_file()):
            continue
        names.add(c.truth_name)
        todo.append(c)
    print(f"{len(todo)} truths to compute", flush=True)
    if a.workers > 1:
        from joblib import Parallel, delayed

        for msg in Parallel(n_jobs=a.workers, return_as="generator")(
                delayed(_one)(c) for c in todo):
            print(msg, flush=True)
    else:
        for c in todo:
            print(_one(c), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
