"""Small picklable models for the runner tests (importable by worker processes)."""

from __future__ import annotations

import time

import numpy as np

from uqrotor.errors import ContactError, ConvergenceError
from uqrotor.uq.runner import OutputSpec


class NoisyLinear:
    """``y = 2 a + b + noise`` (noise from the sample's rng) and a 3-vector ``curve``."""

    outputs = {"y": OutputSpec("m", "response"),
               "curve": OutputSpec("m", "curve", ("point",), (3,))}

    def __init__(self, delay: float = 0.0):
        self.delay = delay

    def evaluate(self, params, rng):
        if self.delay:
            time.sleep(self.delay)
        a, b = params["a"], params["b"]
        return {"y": 2 * a + b + rng.normal(), "curve": a * np.arange(3.0)}


class Failing:
    """Fails in each recorded way depending on ``k`` (0..5)."""

    def evaluate(self, params, rng):
        k = int(params["k"])
        if k == 1:
            raise ConvergenceError("Newton did not converge", iterations=50, residual=1e-3)
        if k == 2:
            raise ContactError("eccentricity ratio 1.0 reached")
        if k == 3:
            raise TimeoutError("wall-clock budget of 1 s exceeded")
        if k == 4:
            raise ZeroDivisionError("division by zero")
        if k == 5:
            return {"y": np.nan, "status": 1, "message": "SOR stopped at 2000 iterations"}
        return {"y": float(k) + params["x"]}
