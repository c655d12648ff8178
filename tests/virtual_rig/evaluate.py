"""Diagnose a virtual-rig case with uqrotor and score the result against its labels.

:func:`diagnose_case` runs the whole user path: truth file -> measurement layer -> run files
on disk (the case's file form) -> :func:`uqrotor.diagnosis.run_diagnosis.diagnose_runs` with
the virtual rig's rig TOML. :func:`score` compares the verdict, the cause, the parameters and
the gain with the case's labels (the acceptance criteria of issue 9 sec. 7).

Parameter criterion ("within 20 %"): the error is measured against the size of the departure
from the nominal, ``|p_fit - p_true| <= 0.2 |p_true - p_nominal|`` (log scale for a factor:
``|ln(p_fit / p_true)| <= 0.2 |ln p_true|``); for the pedestal frequency ``sqrt(k_x / m)``,
whose nominal is rigid, the relative error ``<= 0.2``.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path

import xarray as xr
from cases import RIGS, Case
from make_truths import truth_path
from measure import measured_runs, write_case_runs

TOLERANCE = 0.2
GAIN_MIN = 0.5


@dataclass
class Outcome:
    case: str
    rig: str
    expected: str
    verdict: str
    cause: str | None
    correct: bool
    parameters_ok: bool | None
    parameter_errors: dict = field(default_factory=dict)
    gain: float | None = None
    gain_ok: bool | None = None
    seconds: float = 0.0
    summary: str = ""
    ambiguous_with: list = field(default_factory=list)

    def line(self) -> str:
        pe = ", ".join(f"{k} {v:+.2f}" for k, v in self.parameter_errors.items())
        g = "-" if self.gain is None else f"{self.gain:.2f}"
        return (f"{self.case:32s} expected {self.expected:12s} got {self.verdict:9s} "
                f"{str(self.cause):28s} {'OK ' if self.correct else 'BAD'} gain {g:>5s} "
                f"params [{pe}] {self.seconds:5.1f} s")


def load_truth(case: Case) -> xr.Dataset:
    path = truth_path(case.truth_name)
    if not path.is_file():
        raise FileNotFoundError(f"truth {path.name} missing: python tests/virtual_rig/"
                                f"make_truths.py --rigs {case.rig} --causes {case.cause}")
    with xr.open_dataset(path) as ds:
        return ds.load()


def diagnose_case(case: Case, directory: Path, *, workers: int = 1, runs=None, **kwargs):
    """Measurement layer + files + ``diagnose_runs``; returns (result, seconds)."""
    from uqrotor.diagnosis.run_diagnosis import diagnose_runs

    if runs is None:
        runs = measured_runs(load_truth(case), case)
    files = write_case_runs(runs, case, Path(directory))
    t = time.time()
    result = diagnose_runs(str(RIGS[case.rig]["file"]), [str(f) for f in files],
                           workers=workers, **kwargs)
    return result, time.time() - t


def _kind(name: str | None) -> str | None:
    return None if name is None else name.split("[")[0]


def _param(result, name: str) -> float | None:
    for p in result.parameters:
        if p["name"] == name:
            return float(p["value"])
    return None


def score(case: Case, result, seconds: float = 0.0) -> Outcome:
    """Compare a diagnosis with the case's labels."""
    expected = case.cause
    if expected in ("none", "unknown"):
        correct = result.verdict == expected
    else:
        correct = result.verdict == "cause" and _kind(result.cause) == expected
        if correct and expected == "probe_angle":
            correct = result.cause == f"probe_angle[{case.measurement['angle_error_probe']}]"
    errors: dict[str, float] = {}
    params_ok = None
    if correct and case.checks:
        params_ok = True
        for name, chk in case.checks.items():
            true, nom = float(chk["true"]), float(chk["nominal"])
            if name == "pedestal_frequency_x":
                suffix = ""
                kx, m = _param(result, "pedestal_stiffness_x"), _param(result, "pedestal_mass")
                if kx is None:       # a per-bearing support cause
                    b = result.cause.split("[")[1].rstrip("]") if "[" in result.cause else ""
                    suffix = f"[{b}]"
                    kx = _param(result, f"pedestal_stiffness_x{suffix}")
                    m = _param(result, f"pedestal_mass{suffix}")
                fit = math.sqrt(kx / m) / (2 * math.pi) if kx and m else math.nan
                err = (fit - true) / true
            else:
                fit = _param(result, name)
                if fit is None:
                    errors[name] = math.nan
                    params_ok = False
                    continue
                if chk["scale"] == "log":
                    err = math.log(fit / true) / abs(math.log(true / nom))
                else:
                    err = (fit - true) / abs(true - nom)
            errors[name] = err
            if not abs(err) <= TOLERANCE:
                params_ok = False
    gain = None
    gain_ok = None
    if result.gain and result.verdict == "cause":
        gain = result.gain.get("fraction")
        gain_ok = gain is not None and gain >= GAIN_MIN
    return Outcome(case=case.name, rig=case.rig, expected=expected, verdict=result.verdict,
                   cause=result.cause, correct=correct, parameters_ok=params_ok,
                   parameter_errors=errors, gain=gain, gain_ok=gain_ok, seconds=seconds,
                   summary=result.summary, ambiguous_with=list(result.ambiguous_with))


def _run_one(case: Case, root: str, kwargs: dict) -> Outcome:
    import tempfile

    with tempfile.TemporaryDirectory(dir=root) as d:
        try:
            result, sec = diagnose_case(case, Path(d), **kwargs)
        except Exception as exc:  # noqa: BLE001 - a crash is a recorded failure of the case
            return Outcome(case=case.name, rig=case.rig, expected=case.cause,
                           verdict="error", cause=None, correct=False, parameters_ok=None,
                           summary=f"{type(exc).__name__}: {exc}")
    return score(case, result, sec)


def run_cases(cases, *, workers: int = 1, root: str | None = None, **kwargs) -> list[Outcome]:
    """Diagnose many cases (in parallel processes over the cases, one worker each)."""
    import tempfile

    root = root or tempfile.gettempdir()
    if workers <= 1:
        return [_run_one(c, root, kwargs) for c in cases]
    from joblib import Parallel, delayed

    return Parallel(n_jobs=workers)(delayed(_run_one)(c, root, kwargs) for c in cases)


def rates(outcomes: list[Outcome]) -> dict:
    """The acceptance rates of issue 9 sec. 7 over a list of outcomes."""
    effect = [o for o in outcomes if o.expected not in ("none", "unknown")]
    nominal = [o for o in outcomes if o.expected == "none"]
    unknown = [o for o in outcomes if o.expected == "unknown"]
    checked = [o for o in effect if o.correct and o.parameters_ok is not None]
    gained = [o for o in effect if o.correct and o.gain_ok is not None]

    def frac(items, pred):
        return (sum(1 for o in items if pred(o)) / len(items)) if items else float("nan")

    return {"n_effect": len(effect), "right_cause": frac(effect, lambda o: o.correct),
            "n_nominal": len(nominal), "none": frac(nominal, lambda o: o.correct),
            "n_unknown": len(unknown), "unknown": frac(unknown, lambda o: o.correct),
            "n_parameter_checked": len(checked),
            "parameter_within_20pct": frac(checked, lambda o: o.parameters_ok),
            "n_gain": len(gained), "gain_at_least_50pct": frac(gained, lambda o: o.gain_ok)}


def confusion(outcomes: list[Outcome]) -> str:
    """Text confusion matrix: rows the hidden cause, columns the verdict / named cause."""
    def col(o):
        if o.verdict == "cause":
            return _kind(o.cause)
        return o.verdict
    rows = sorted({o.expected for o in outcomes})
    cols = sorted({col(o) for o in outcomes} | set(rows))
    width = max(12, *(len(c) for c in cols))
    lines = ["hidden \\ found".ljust(14) + "".join(c.rjust(width) for c in cols)]
    for r in rows:
        cnt = {c: 0 for c in cols}
        for o in outcomes:
            if o.expected == r:
                cnt[col(o)] += 1
        lines.append(r.ljust(14) + "".join(str(cnt[c]).rjust(width) for c in cols))
    return "\n".join(lines)
