"""Exact band integrals of spectra, in energy or photons, optionally weighted by an action spectrum.

Two spectrum models, both zero outside their data (GreenFlux's rule, core.spectra.spectrum):

- samples: spectral irradiance E(lambda) in W m-2 nm-1 at ascending wavelengths, linear between
  them (the same piecewise-linear interpolant as :class:`core.spectra.spectrum.Spectrum`);
- buckets: the energy of each bucket [e_j, e_j+1] in W m-2, taken as flat in energy within the
  bucket (E = P_j / width_j), which is how GreenFlux tallies results.

Photons per joule, lambda / (h c N_A), are linear in lambda (core.spectra.units, exact SI constants), and
an action spectrum w(lambda) (core.plant.action_spectra) is a polynomial of degree <= 3 between its
knots. On every piece between consecutive nodes of (samples or bucket edges, band edges, action
knots) the integrand E * lambda * w is therefore a polynomial of degree <= 5 (<= 2 without w),
which 3-point Gauss-Legendre quadrature integrates exactly (it is exact to degree 2n - 1 = 5;
Abramowitz & Stegun 1964, 25.4.29). Band edges inside a sample interval are handled by that split,
i.e. E is interpolated at the edges.

The integral is linear in E, so it is computed once as a coefficient vector c over the samples
(or buckets): figure = E @ c. That vectorises over any leading axes, E of shape (..., n).
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .units import umol_per_joule

# 3-point Gauss-Legendre nodes and weights on [-1, 1] (Abramowitz & Stegun 1964, table 25.4)
_GL_X = np.array([-np.sqrt(0.6), 0.0, np.sqrt(0.6)])
_GL_W = np.array([5.0, 8.0, 5.0]) / 9.0


def check_wavelengths(wavelengths_nm, what="wavelengths_nm", min_size=2):
    """Validated float64 copy of a 1-D, strictly ascending, finite, positive wavelength array."""
    w = np.asarray(wavelengths_nm, dtype=np.float64)
    if w.ndim != 1 or w.size < min_size:
        raise InputError(f"{what} must be 1-D with at least {min_size} values, got shape {w.shape}")
    if not np.all(np.isfinite(w)) or np.any(w <= 0):
        raise InputError(f"{what} must be finite and > 0 nm")
    if np.any(np.diff(w) <= 0):
        i = int(np.flatnonzero(np.diff(w) <= 0)[0]) + 1
        raise InputError(f"{what} must be strictly ascending, but index {i} is {w[i]:g} nm "
                         f"after {w[i - 1]:g} nm")
    return w


def check_spectral_values(values, n, what):
    """Float64 array of shape (..., n) with finite values."""
    v = np.asarray(values, dtype=np.float64)
    if v.ndim == 0 or v.shape[-1] != n:
        raise InputError(f"{what} must have shape (..., {n}) to match the wavelengths, got {v.shape}")
    if not np.all(np.isfinite(v)):
        raise InputError(f"{what} must be finite (found NaN or inf)")
    return v


def _check_band(band_nm):
    try:
        lo, hi = (float(b) for b in band_nm)
    except (TypeError, ValueError):
        raise InputError(f"band_nm must be a (low_nm, high_nm) pair, got {band_nm!r}") from None
    if not (np.isfinite(lo) and np.isfinite(hi) and 0 < lo < hi):
        raise InputError(f"band_nm must satisfy 0 < low < high, got {band_nm!r}")
    return lo, hi


def _quadrature_nodes(breaks_nm, band_nm, weight):
    """Gauss-Legendre nodes (nm) and weights (nm) over the band, split at every break, band edge
    and knot of ``weight``, so the integrand is one polynomial on each piece."""
    lo, hi = _check_band(band_nm)
    lo, hi = max(lo, breaks_nm[0]), min(hi, breaks_nm[-1])
    if lo >= hi:
        return np.empty(0), np.empty(0)
    cuts = [breaks_nm, [lo, hi]]
    if weight is not None:
        cuts.append(weight.knots_nm)
    x = np.unique(np.concatenate(cuts))
    x = x[(x >= lo) & (x <= hi)]
    mid, half = 0.5 * (x[1:] + x[:-1]), 0.5 * (x[1:] - x[:-1])
    nodes = (mid[:, None] + half[:, None] * _GL_X).ravel()
    weights = (half[:, None] * _GL_W).ravel()
    return nodes, weights


def _integrand_factor(nodes_nm, photons, weight):
    f = umol_per_joule(nodes_nm) if photons else np.ones_like(nodes_nm)
    return f * weight(nodes_nm) if weight is not None else f


def sample_coefficients(wavelengths_nm, band_nm, *, photons=True, weight=None):
    """Coefficients c (n,) with integral_band E(lambda) [lambda/(h c N_A)] [w(lambda)] dlambda =
    E @ c for E sampled at ``wavelengths_nm`` (linear between samples, zero outside).

    Units of c: umol m-2 s-1 per (W m-2 nm-1) when ``photons`` (times 1e6 umol/mol), else nm.
    """
    w = check_wavelengths(wavelengths_nm)
    nodes, q = _quadrature_nodes(w, band_nm, weight)
    c = np.zeros(w.size)
    if nodes.size == 0:
        return c
    q = q * _integrand_factor(nodes, photons, weight)
    i = np.clip(np.searchsorted(w, nodes, side="right") - 1, 0, w.size - 2)
    t = (nodes - w[i]) / (w[i + 1] - w[i])          # hat-function weights of the two samples
    np.add.at(c, i, q * (1.0 - t))
    np.add.at(c, i + 1, q * t)
    return c


def bucket_coefficients(bucket_edges_nm, band_nm, *, photons=True, weight=None):
    """Coefficients c (n_buckets,) with the band integral = P @ c for bucket energies P (W m-2
    per bucket) spread flat in energy over each bucket.

    For photons each bucket counts at its exact photon-weighted mean, integral lambda dlambda /
    width over the part of it inside the band, times the photon-weighted mean of ``weight`` there.
    Units of c: umol m-2 s-1 per W m-2 when ``photons``, else 1 (the fraction inside the band).
    """
    e = check_wavelengths(bucket_edges_nm, "bucket_edges_nm")
    nodes, q = _quadrature_nodes(e, band_nm, weight)
    c = np.zeros(e.size - 1)
    if nodes.size == 0:
        return c
    j = np.clip(np.searchsorted(e, nodes, side="right") - 1, 0, e.size - 2)
    np.add.at(c, j, q * _integrand_factor(nodes, photons, weight) / (e[j + 1] - e[j]))
    return c
