"""Plant figures of bucketed spectra: GreenFlux results give energy per wavelength bucket.

``bucket_edges_nm`` (n + 1 ascending edges, or a :class:`SpectralGrid`) and ``bucket_w_m2`` of
shape (..., n): the energy in each bucket (W m-2, or W for a power; the figures scale alike).
Within a bucket the energy is taken as flat per nm, so a bucket's photons count at its exact
photon-weighted mean wavelength, integral lambda dlambda / width (its midpoint), and YPF weights
each bucket by the photon-weighted mean of the RQE over it; a bucket cut by a band edge counts
with the part inside (core.spectra.photon_integrals, exact for that model). The band integrals
are core.plant.par's, the one place GreenFlux forms photon fluxes of bucket spectra.

Bucket approximation error. If the true spectrum varies linearly within a bucket of width d,
changing by dE around its mean E over the bucket, its photon count is off by
(dE / E) x d / (12 lambda) relative: 0.1 % for a 5 nm bucket at 400 nm whose irradiance doubles
across it (dE/E = 1), less at longer wavelengths, and of opposite sign on rising and falling
flanks so that it largely cancels over a band. Weighting by the RQE adds (dE / E) x (dw / w) / 12,
dw the change of the RQE across the bucket (at most about 10 % per 5 nm, near 700 nm). Measured
against the exact integral of the samples, 300-800 nm in 5 nm buckets: CIE D65 PPFD within
0.0002 %, YPF within 0.006 %; colour-science's HPS (a line spectrum) YPF within 0.013 %; 1 nm
buckets are 25 times closer (tests/core/test_plant_figures.py). A band edge inside a bucket adds the
error of splitting that bucket evenly: R:FR with 10 nm buckets on 5 nm multiples (the 10 nm Smith
bands straddling two buckets each) is off by 1-2 %.
"""

from __future__ import annotations

from .action_spectra import default_phytochrome_cross_sections, mccree_rqe
from ..errors import InputError
from .par import band_figure, par_photon_flux_umol_s, par_power_w
from .plant_figures import EXTENDED_PAR_BAND_NM, PHYTOCHROME_BAND_NM, RED_FAR_RED_BANDS_NM, safe_ratio


def photon_flux_from_buckets(bucket_edges_nm, bucket_w_m2, band_nm, weight=None, per_bucket=False):
    """Photon flux (umol m-2 s-1) in ``band_nm``, optionally weighted; ``per_bucket`` keeps the
    bucket axis (shape (..., n)) instead of summing it."""
    return _figure(bucket_edges_nm, bucket_w_m2, band_nm, weight=weight, per_bucket=per_bucket)


def _figure(bucket_edges_nm, bucket_w_m2, band_nm, *, photons=True, weight=None, per_bucket=False):
    return band_figure(bucket_edges_nm, bucket_w_m2, band_nm, photons=photons, weight=weight, per_bucket=per_bucket,
                       what="bucket_w_m2")


def par_w_m2_from_buckets(bucket_edges_nm, bucket_w_m2):
    """PAR energy irradiance (W m-2), 400-700 nm (core.plant.par)."""
    return par_power_w(bucket_edges_nm, bucket_w_m2, what="bucket_w_m2")


def ppfd_from_buckets(bucket_edges_nm, bucket_w_m2):
    """PPFD (umol m-2 s-1), 400-700 nm (McCree 1972; core.plant.par)."""
    return par_photon_flux_umol_s(bucket_edges_nm, bucket_w_m2, what="bucket_w_m2")


def eppfd_from_buckets(bucket_edges_nm, bucket_w_m2):
    """Extended PPFD (umol m-2 s-1), 400-750 nm (Zhen & Bugbee 2020)."""
    return _figure(bucket_edges_nm, bucket_w_m2, EXTENDED_PAR_BAND_NM)


def ypf_from_buckets(bucket_edges_nm, bucket_w_m2, rqe=None, per_bucket=False):
    """Yield photon flux (umol m-2 s-1), McCree RQE weighted (Sager et al. 1988); ``per_bucket``
    gives each bucket's share, shape (..., n)."""
    rqe = mccree_rqe() if rqe is None else rqe
    return _figure(bucket_edges_nm, bucket_w_m2, rqe.range_nm, weight=rqe, per_bucket=per_bucket)


def red_far_red_from_buckets(bucket_edges_nm, bucket_w_m2, definition="smith1982"):
    """R:FR photon ratio, "smith1982" (655-665 / 725-735 nm) or "broad" (600-700 / 700-800 nm).
    The Smith bands are only whole buckets when edges fall on 655, 665, 725 and 735 nm (5 nm
    buckets from 300 nm do; 10 nm ones do not, see the module note)."""
    if definition not in RED_FAR_RED_BANDS_NM:
        raise InputError(f"R:FR definition must be one of {sorted(RED_FAR_RED_BANDS_NM)}, got {definition!r}")
    red, far_red = RED_FAR_RED_BANDS_NM[definition]
    return safe_ratio(_figure(bucket_edges_nm, bucket_w_m2, red), _figure(bucket_edges_nm, bucket_w_m2, far_red))


def pss_from_buckets(bucket_edges_nm, bucket_w_m2, cross_sections=None):
    """Phytochrome photostationary state Pfr/Ptot (Sager et al. 1988); see plant_figures.pss."""
    sigma_r, sigma_fr = default_phytochrome_cross_sections() if cross_sections is None else cross_sections
    to_pfr = _figure(bucket_edges_nm, bucket_w_m2, PHYTOCHROME_BAND_NM, weight=sigma_r)
    to_pr = _figure(bucket_edges_nm, bucket_w_m2, PHYTOCHROME_BAND_NM, weight=sigma_fr)
    return safe_ratio(to_pfr, to_pfr + to_pr)
