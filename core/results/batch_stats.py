"""Standard errors from independent batches (the batch-means estimator).

A run of N photons is split into B independent batches of nearly N/B photons. With y_b the
batch's contribution to a tallied total X = Σ y_b, Var(X) = Σ Var(y_b), estimated without bias by
B/(B-1) · Σ (y_b - ȳ)² (each y_b first rescaled to exactly N/B photons). See e.g. Kalos &
Whitlock, "Monte Carlo Methods" (2008), section 3.3. Deviations are taken from the first batch
(a shifted sum of squares) so that tiny variances of large totals are not lost to cancellation,
and in units of ``unit`` (the emitted power, rounded to a power of two) so that their squares
neither overflow at 1e200 W nor underflow at 1e-200 W; a power of two scales exactly, so the
errors are those of unscaled arithmetic bit for bit wherever that did not overflow.
"""

from __future__ import annotations

import math

import numpy as np


class BatchStatistics:
    """Running totals and shifted sums of squares per named array of figures, in float64."""

    def __init__(self, photons: int, batches: int, unit: float = 1.0):
        self.photons, self.batches = int(photons), int(batches)
        # Deviations are kept in units of 2^k ≈ ``unit`` (figures of order 1 or less).
        self._unit = math.ldexp(1.0, math.frexp(unit)[1]) if math.isfinite(unit) and unit > 0.0 else 1.0
        self._sum: dict[str, np.ndarray] = {}
        self._shift: dict[str, np.ndarray] = {}
        self._dev: dict[str, np.ndarray] = {}
        self._dev_sq: dict[str, np.ndarray] = {}
        self.seen = 0

    def add(self, batch_photons: int, **figures: np.ndarray):
        """Add one batch's contributions (already in the units of the final total)."""
        scale = (self.photons / self.batches) / batch_photons / self._unit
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
        return np.sqrt(var_between * b * b / (b - 1)) * self._unit


# Objects absorbing less than this share of the scene's absorbed total do not hold up a
# target-accuracy run on the "objects" figure (their relative error stays large for long).
NEGLIGIBLE_SHARE = 1e-3


def relative_errors(total: np.ndarray, stderr: np.ndarray) -> np.ndarray:
    """stderr / |total| elementwise; inf where the total is zero (its error is not yet known)."""
    total, stderr = np.abs(np.asarray(total, dtype=np.float64)), np.asarray(stderr, dtype=np.float64)
    return np.divide(stderr, total, out=np.full(total.shape, np.inf), where=total > 0.0)


def figure_relative_error(stats: BatchStatistics, target, object_index: dict | None = None) -> float:
    """Relative standard error of a run's stopping figure (see TraceSettings.target), from the
    batch-means errors of the batches seen: ``"objects"``, ``"total"``, ``"faces95"`` or a tuple
    of object names (``object_index`` maps names to rows), or ``"sensors"``. nan before two
    batches; inf while the figure is still zero."""
    if stats.seen < 2:
        return float("nan")
    if target == "total":  # row 1 of the ledger is the absorbed total
        return float(relative_errors(stats.total("ledger_total")[1], stats.stderr("ledger_total")[1]))
    if target == "sensors":  # PPFD of the cells: column 1 of the per-batch plant tallies (core/results/result_plant.py)
        ppf, err = stats.total("sensor_plant")[:, 1], stats.stderr("sensor_plant")[:, 1]
        lit = ppf >= NEGLIGIBLE_SHARE * ppf.max() if ppf.max() > 0 else np.zeros(len(ppf), bool)
        return float(np.max(relative_errors(ppf[lit], err[lit]))) if np.any(lit) else float("inf")
    if target == "faces95":
        total = stats.total("face_total")
        hit = total > 0.0  # faces never hit (shadowed, or too small to resolve) are left out
        if not np.any(hit):
            return float("inf")
        # The nearest rank at or above 95 %: at least 95 % of the faces are at or below the figure.
        rel = relative_errors(total[hit], stats.stderr("face_total")[hit])
        return float(np.percentile(rel, 95.0, method="higher"))
    # measured objects only: a shared row of blockers (measured=False) may follow them
    rows_measured = len(object_index) if object_index is not None else None
    total, stderr = stats.total("object_total")[:rows_measured], stats.stderr("object_total")[:rows_measured]
    if target == "objects":
        rows = total >= NEGLIGIBLE_SHARE * total.sum()
        if total.sum() <= 0.0:
            return float("inf")
    else:
        rows = [object_index[name] for name in target]
    return float(np.max(relative_errors(total[rows], stderr[rows])))
