"""Photosynthetically active radiation from bucket spectra: photon flux in 400-700 nm.

McCree (1972) and ISO/CIE practice define PAR as 400-700 nm; photons per joule at λ are
λ / (h c N_A) (exact SI constants, core.units). A bucket that straddles a limit counts with the
fraction of its width inside, its power taken as spread evenly over the bucket.
"""

from __future__ import annotations

import numpy as np

from .spectrum import SpectralGrid
from .units import umol_per_joule

PAR_NM = (400.0, 700.0)


def par_weights_umol_per_j(grid: SpectralGrid, band_nm=PAR_NM) -> np.ndarray:
    """Per bucket: µmol of PAR photons per joule of the bucket's power."""
    lo, hi = grid.edges_nm[:-1], grid.edges_nm[1:]
    a, b = np.maximum(lo, band_nm[0]), np.minimum(hi, band_nm[1])
    inside = np.clip(b - a, 0.0, None) / (hi - lo)
    # mean of λ/(hc N_A) over the part inside: linear in λ, so its value at the part's midpoint
    mid = np.where(inside > 0, 0.5 * (a + b), grid.centres_nm)
    return inside * umol_per_joule(mid)


def par_photon_flux_umol_s(grid: SpectralGrid, power_w_per_bucket: np.ndarray) -> np.ndarray:
    """PAR photon flux (µmol/s) of power spectra (..., buckets) in W per bucket."""
    return np.asarray(power_w_per_bucket) @ par_weights_umol_per_j(grid)
