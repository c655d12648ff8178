"""Confusion matrix of the run-level diagnosis over the virtual rig's case set (not a timed
test): every case of ``tests/virtual_rig`` whose truth is precomputed is measured (seeded
measurement layer), written in its file form and diagnosed with
``uqrotor.diagnosis.run_diagnosis.diagnose_runs``; the script prints one line per case
(expected, verdict, cause, parameter errors relative to the departure, gain, seconds), the
confusion matrix over causes and the acceptance rates of issue 9 sec. 7.

    python benchmarks/bench_diagnosis.py [--rigs laval ...] [--causes ...] [--seeds 0 1]
                                         [--workers 2] [--json out.json]

Truths: ``python tests/virtual_rig/make_truths.py --seeds 0 1`` (cases without a truth are
listed and skipped).
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from dataclasses import asdict
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tests" / "virtual_rig"))

from cases import EFFECTS, RIGS, case_set  # noqa: E402
from evaluate import confusion, rates, run_cases  # noqa: E402
from make_truths import truth_path  # noqa: E402


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="virtual-rig confusion matrix of uqrotor diagnose")
    p.add_argument("--rigs", nargs="*", default=list(RIGS))
    p.add_argument("--causes", nargs="*", default=list(EFFECTS))
    p.add_argument("--seeds", nargs="*", type=int, default=[0, 1])
    p.add_argument("--workers", type=int, default=2, help="cases diagnosed in parallel")
    p.add_argument("--json", help="write the outcomes and rates to this file")
    a = p.parse_args(argv)
    cases = case_set(a.rigs, a.causes, a.seeds)
    have = [c for c in cases if truth_path(c.truth_name).is_file()]
    for c in cases:
        if c not in have:
            print(f"no truth for {c.name} (make_truths.py --rigs {c.rig} --causes {c.cause} "
                  f"--seeds {c.seed})")
    t = time.time()
    outcomes = run_cases(have, workers=a.workers)
    wall = time.time() - t
    for o in outcomes:
        print(o.line())
        if not o.correct:
            print(f"    {o.summary}")
    print()
    print(confusion(outcomes))
    r = rates(outcomes)
    print()
    for k, v in r.items():
        print(f"{k:24s} {v:.3f}" if isinstance(v, float) else f"{k:24s} {v}")
    print(f"wall time {wall:.0f} s for {len(outcomes)} cases ({a.workers} workers); "
          f"per case {sum(o.seconds for o in outcomes) / max(1, len(outcomes)):.1f} s")
    if a.json:
        Path(a.json).write_text(json.dumps({"rates": r, "outcomes": [asdict(o) for o in
                                                                     outcomes]}, indent=1,
                                           default=str))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
