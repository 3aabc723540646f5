"""Photosynthetically active radiation from bucket spectra: photon flux in 400-700 nm.

McCree (1972) and ISO/CIE practice define PAR as 400-700 nm; photons per joule at λ are
λ / (h c N_A) (exact SI constants, core.spectra.units). A bucket that straddles a limit counts with the
fraction of its width inside, its power taken as spread evenly over the bucket.

This is the grid-based entry point the exporters and panels use; the general plant figures (any
bucket edges, ePPFD, YPF, R:FR, PSS) are in core.plant.plant_figures_buckets, which computes the same
weights (core.spectra.photon_integrals.bucket_coefficients).
"""

from __future__ import annotations

import numpy as np

from ..spectra.photon_integrals import bucket_coefficients
from .plant_figures import PAR_BAND_NM
from ..spectra.spectrum import SpectralGrid

PAR_NM = PAR_BAND_NM


def par_weights_umol_per_j(grid: SpectralGrid, band_nm=PAR_NM) -> np.ndarray:
    """Per bucket: µmol of PAR photons per joule of the bucket's power. Mean of λ/(hc N_A) over
    the part inside the band times the fraction inside (linear in λ, so its midpoint value)."""
    return bucket_coefficients(grid.edges_nm, band_nm)


def par_photon_flux_umol_s(grid: SpectralGrid, power_w_per_bucket: np.ndarray) -> np.ndarray:
    """PAR photon flux (µmol/s) of power spectra (..., buckets) in W per bucket."""
    return np.asarray(power_w_per_bucket) @ par_weights_umol_per_j(grid)
