"""Tabulated direction distributions: a photometric file's candela table, a sky's radiance.

A table gives a non-negative value f at the nodes of a (polar θ, azimuth φ) grid around an axis;
between nodes f is bilinear in (φ, θ) — the interpolation photometric software applies between
measured angles (CIE 121-1996, section 5). Directions are drawn with density proportional to
f(φ, θ) dω = f sin θ dθ dφ, exactly for that bilinear model:

1. a row [θ_j, θ_j+1] by the inverse of its CDF, then a cell [φ_k, φ_k+1] of the row by the
   inverse of its CDF; cell weights are the exact integrals of bilinear f times sin θ, in float64;
2. inside the cell, (t, s) from the bilinear f alone by inverting its marginal in t and its
   conditional in s (both linear densities, closed form), accepted with probability
   sin θ(t) / max sin θ over the cell (rejection makes the density f·sin θ exactly).

The same steps run in shaders/direction_table.glsl; :meth:`DirectionTable.sample` is the numpy
version the tests compare against.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError


def linear_inverse(u, a, b):
    """t in [0, 1] with ∫0^t ((1-x)a + xb) dx = u · (a+b)/2: the inverse CDF of a linear density.

    Written as u(a+b) / (a + sqrt(a²(1-u) + u b²)), which has no cancellation for a ≈ b, a = 0 or b = 0.
    """
    u, a, b = (np.asarray(x, dtype=np.float64) for x in (u, a, b))
    denom = a + np.sqrt(a * a * (1.0 - u) + u * b * b)
    with np.errstate(invalid="ignore", divide="ignore"):
        t = np.where(denom > 0.0, u * (a + b) / np.where(denom > 0.0, denom, 1.0), u)
    return np.clip(t, 0.0, 1.0)


class DirectionTable:
    """Values ``values[k, j]`` at azimuths ``phi_deg[k]`` (0 .. 360, both ends) and polar angles
    ``theta_deg[j]`` (ascending within 0 .. 180). ``label`` names the table in errors."""

    def __init__(self, phi_deg, theta_deg, values, label="table"):
        phi, theta = (np.asarray(a, dtype=np.float64) for a in (phi_deg, theta_deg))
        f = np.asarray(values, dtype=np.float64)
        if phi.ndim != 1 or theta.ndim != 1 or len(phi) < 2 or len(theta) < 2:
            raise InputError(f"{label}: needs at least 2 azimuths and 2 polar angles")
        if f.shape != (len(phi), len(theta)):
            raise InputError(f"{label}: values must have shape {(len(phi), len(theta))}, got {f.shape}")
        if np.any(np.diff(phi) <= 0) or np.any(np.diff(theta) <= 0):
            raise InputError(f"{label}: angles must be strictly ascending")
        if phi[0] != 0.0 or phi[-1] != 360.0:
            raise InputError(f"{label}: azimuths must run from 0 to 360 degrees, got {phi[0]:g}..{phi[-1]:g}")
        if theta[0] < 0.0 or theta[-1] > 180.0:
            raise InputError(f"{label}: polar angles must lie within 0..180 degrees")
        if not np.all(np.isfinite(f)) or np.any(f < 0.0):
            raise InputError(f"{label}: values must be finite and >= 0")
        self.label = label
        self.phi_deg, self.theta_deg, self.values = phi, theta, f
        self.phi_rad, self.theta_rad = np.radians(phi), np.radians(theta)
        self.cell_weights = self._cell_integrals()
        self.total = float(self.cell_weights.sum())
        if not self.total > 0.0:
            raise InputError(f"{label}: the distribution is zero everywhere")
        row = self.cell_weights.sum(axis=0)                       # (rows,)
        self.row_cdf = _cdf(row)
        self.cell_cdf = np.stack([_cdf(self.cell_weights[:, j]) for j in range(len(row))])  # (rows, cells)

    def _cell_integrals(self) -> np.ndarray:
        """(n_phi-1, n_theta-1) exact ∫∫ f sin θ dθ dφ of bilinear f over each cell (sr × value)."""
        f, th = self.values, self.theta_rad
        t0, t1 = th[:-1], th[1:]
        d = t1 - t0
        s0 = np.cos(t0) - np.cos(t1)                               # ∫ sin θ dθ
        s1 = (np.sin(t1) - np.sin(t0)) / d - np.cos(t1)            # ∫ t sin θ dθ, t = (θ-θ0)/Δθ
        a0 = 0.5 * (f[:-1, :-1] + f[1:, :-1])                      # φ-mean on the cell's θ0 edge
        a1 = 0.5 * (f[:-1, 1:] + f[1:, 1:])
        dphi = np.diff(self.phi_rad)[:, None]
        return dphi * (a0 * (s0 - s1) + a1 * s1)

    def integral(self) -> float:
        """∫ f dω over the sphere of the bilinear model (value × sr): for candela, lumens."""
        return self.total

    def value(self, phi_deg, theta_deg) -> np.ndarray:
        """Bilinear f at (φ, θ), degrees; φ modulo 360, zero outside the θ range."""
        phi = np.mod(np.asarray(phi_deg, dtype=np.float64), 360.0)
        theta = np.asarray(theta_deg, dtype=np.float64)
        k = np.clip(np.searchsorted(self.phi_deg, phi, side="right") - 1, 0, len(self.phi_deg) - 2)
        j = np.clip(np.searchsorted(self.theta_deg, theta, side="right") - 1, 0, len(self.theta_deg) - 2)
        s = (phi - self.phi_deg[k]) / (self.phi_deg[k + 1] - self.phi_deg[k])
        t = (theta - self.theta_deg[j]) / (self.theta_deg[j + 1] - self.theta_deg[j])
        f = self.values
        out = ((1 - s) * (1 - t) * f[k, j] + s * (1 - t) * f[k + 1, j] + (1 - s) * t * f[k, j + 1]
               + s * t * f[k + 1, j + 1])
        inside = (theta >= self.theta_deg[0]) & (theta <= self.theta_deg[-1])
        return np.where(inside, out, 0.0)

    def sample(self, rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
        """n directions as (φ, θ) in radians, drawn as the shader draws them (module docstring)."""
        j = _search(self.row_cdf, rng.random(n))
        k = _search_rows(self.cell_cdf, j, rng.random(n))
        t = np.empty(n)
        todo = np.arange(n)
        f = self.values
        th = self.theta_rad
        sin_max = self.sin_max()
        while len(todo):
            jj, kk = j[todo], k[todo]
            a0 = 0.5 * (f[kk, jj] + f[kk + 1, jj])
            a1 = 0.5 * (f[kk, jj + 1] + f[kk + 1, jj + 1])
            tt = linear_inverse(rng.random(len(todo)), a0, a1)
            theta = th[jj] + tt * (th[jj + 1] - th[jj])
            ok = rng.random(len(todo)) * sin_max[jj] <= np.sin(theta)
            t[todo[ok]] = tt[ok]
            todo = todo[~ok]
        big_a = (1 - t) * f[k, j] + t * f[k, j + 1]
        big_b = (1 - t) * f[k + 1, j] + t * f[k + 1, j + 1]
        s = linear_inverse(rng.random(n), big_a, big_b)
        phi = self.phi_rad[k] + s * (self.phi_rad[k + 1] - self.phi_rad[k])
        return phi, th[j] + t * (th[j + 1] - th[j])

    def sin_max(self) -> np.ndarray:
        """Largest sin θ over each row: the rejection bound."""
        t0, t1 = self.theta_rad[:-1], self.theta_rad[1:]
        straddle = (t0 <= np.pi / 2) & (t1 >= np.pi / 2)
        return np.where(straddle, 1.0, np.maximum(np.sin(t0), np.sin(t1)))

    def packed(self) -> np.ndarray:
        """float32 data for the shader: row CDF, cell CDFs (row-major), φ and θ (rad), values, sin max.
        Layout and offsets as read by shaders/direction_table.glsl ``table_*`` helpers."""
        parts = [self.row_cdf, self.cell_cdf.reshape(-1), self.phi_rad, self.theta_rad,
                 self.values.reshape(-1), self.sin_max()]
        return np.concatenate(parts).astype(np.float32)

    @property
    def shape(self) -> tuple[int, int]:
        return len(self.phi_deg), len(self.theta_deg)


def _cdf(weights: np.ndarray) -> np.ndarray:
    total = weights.sum()
    if total <= 0.0:  # a row with no light is never picked: its CDF stays uniform
        return np.linspace(1.0 / len(weights), 1.0, len(weights))
    c = np.cumsum(weights) / total
    c[-1] = 1.0
    return c


def _search(cdf: np.ndarray, u: np.ndarray) -> np.ndarray:
    """First index whose cdf exceeds u (as the shader's binary search)."""
    return np.minimum(np.searchsorted(cdf, u, side="right"), len(cdf) - 1)


def _search_rows(cdfs: np.ndarray, rows: np.ndarray, u: np.ndarray) -> np.ndarray:
    out = np.empty(len(rows), dtype=np.int64)
    for r in np.unique(rows):
        m = rows == r
        out[m] = _search(cdfs[r], u[m])
    return out
