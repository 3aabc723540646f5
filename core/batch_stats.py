"""Standard errors from independent batches (the batch-means estimator).

A run of N photons is split into B independent batches of nearly N/B photons. With y_b the
batch's contribution to a tallied total X = Σ y_b, Var(X) = Σ Var(y_b), estimated without bias by
B/(B-1) · Σ (y_b - ȳ)² (each y_b first rescaled to exactly N/B photons). See e.g. Kalos &
Whitlock, "Monte Carlo Methods" (2008), section 3.3. Deviations are taken from the first batch
(a shifted sum of squares) so that tiny variances of large totals are not lost to cancellation.
"""

from __future__ import annotations

import numpy as np


class BatchStatistics:
    """Running totals and shifted sums of squares per named array of figures, in float64."""

    def __init__(self, photons: int, batches: int):
        self.photons, self.batches = int(photons), int(batches)
        self._sum: dict[str, np.ndarray] = {}
        self._shift: dict[str, np.ndarray] = {}
        self._dev: dict[str, np.ndarray] = {}
        self._dev_sq: dict[str, np.ndarray] = {}
        self.seen = 0

    def add(self, batch_photons: int, **figures: np.ndarray):
        """Add one batch's contributions (already in the units of the final total)."""
        scale = (self.photons / self.batches) / batch_photons
        for name, y in figures.items():
            y = np.asarray(y, dtype=np.float64)
            if name not in self._sum:
                self._sum[name] = np.zeros_like(y)
                self._shift[name] = y * scale
                self._dev[name] = np.zeros_like(y)
                self._dev_sq[name] = np.zeros_like(y)
            self._sum[name] += y
            d = y * scale - self._shift[name]
            self._dev[name] += d
            self._dev_sq[name] += d * d
        self.seen += 1

    def total(self, name: str) -> np.ndarray:
        return self._sum[name]

    def stderr(self, name: str) -> np.ndarray:
        """1-sigma standard error of ``total(name)``."""
        b = self.seen
        mean = self._dev[name] / b
        var_between = np.maximum(self._dev_sq[name] / b - mean * mean, 0.0)
        return np.sqrt(var_between * b * b / (b - 1))
