"""Photon flux of bucket spectra in a band: PAR (400-700 nm) and the others. The one place it is formed.

McCree (1972) and ISO/CIE practice define PAR as 400-700 nm; photons per joule at λ are
λ / (h c N_A) (exact SI constants, core.spectra.units). GreenFlux results give energy per
wavelength bucket, taken as flat per nm within the bucket, so a bucket counts at its exact
photon-weighted mean wavelength over the part of it inside the band, with the fraction of its
width inside (core.spectra.photon_integrals.bucket_coefficients, exact for that model).

Every bucket figure goes through here: the PPFD, ePPFD, YPF, R:FR and PSS of bucketed spectra
(core.plant.plant_figures_buckets), the per-batch plant tallies of a trace
(core.results.result_plant.plant_weights), from which ``TraceResult.ppf_umol_s`` and ``ppfd``
come with their exact errors, the results document and the panels.

``bucket_edges_nm``: n + 1 ascending edges, or a :class:`SpectralGrid`; ``power_w_per_bucket``
of shape (..., n): W per bucket (or W m⁻² per bucket, giving µmol m⁻² s⁻¹).
"""

from __future__ import annotations

import numpy as np

from ..spectra.photon_integrals import bucket_coefficients, check_spectral_values, check_wavelengths
from ..spectra.spectrum import SpectralGrid
from .plant_figures import PAR_BAND_NM

PAR_NM = PAR_BAND_NM


def bucket_edges(bucket_edges_nm) -> np.ndarray:
    """Checked float64 bucket edges, nm, of a grid or an edge array."""
    if isinstance(bucket_edges_nm, SpectralGrid):
        return np.array(bucket_edges_nm.edges_nm)
    return check_wavelengths(bucket_edges_nm, "bucket_edges_nm")


def band_weights(bucket_edges_nm, band_nm, *, photons=True, weight=None) -> np.ndarray:
    """Per bucket: µmol of photons in ``band_nm`` per joule of the bucket's energy (times the
    photon-weighted mean of ``weight`` over it); with ``photons=False`` the fraction of the
    bucket inside the band."""
    return bucket_coefficients(bucket_edges(bucket_edges_nm), band_nm, photons=photons, weight=weight)


def band_figure(bucket_edges_nm, power_w_per_bucket, band_nm, *, photons=True, weight=None, per_bucket=False,
                what="power_w_per_bucket"):
    """The band integral of bucket spectra (..., n): photon flux in µmol/s (``photons``, optionally
    ``weight``-ed), else the power inside the band in W; ``per_bucket`` keeps the bucket axis.
    ``what`` names the spectra in the InputError for a wrong shape or a non-finite value."""
    edges = bucket_edges(bucket_edges_nm)
    power = check_spectral_values(power_w_per_bucket, edges.size - 1, what)
    c = bucket_coefficients(edges, band_nm, photons=photons, weight=weight)
    return power * c if per_bucket else power @ c


def par_weights_umol_per_j(bucket_edges_nm, band_nm=PAR_NM) -> np.ndarray:
    """Per bucket: µmol of PAR photons per joule of the bucket's power."""
    return band_weights(bucket_edges_nm, band_nm)


def par_fraction(bucket_edges_nm) -> np.ndarray:
    """Per bucket: the fraction of its power inside 400-700 nm (W of PAR per W)."""
    return band_weights(bucket_edges_nm, PAR_NM, photons=False)


def par_photon_flux_umol_s(bucket_edges_nm, power_w_per_bucket, what="power_w_per_bucket") -> np.ndarray:
    """PAR photon flux (µmol/s) of power spectra (..., buckets) in W per bucket; of irradiance
    spectra in W m⁻² per bucket it is the PPFD, µmol m⁻² s⁻¹."""
    return band_figure(bucket_edges_nm, power_w_per_bucket, PAR_NM, what=what)


def par_power_w(bucket_edges_nm, power_w_per_bucket, what="power_w_per_bucket") -> np.ndarray:
    """PAR power (W) of power spectra (..., buckets); of irradiance spectra the PAR W m⁻²."""
    return band_figure(bucket_edges_nm, power_w_per_bucket, PAR_NM, photons=False, what=what)
