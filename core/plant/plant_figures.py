"""Plant-facing light figures of a sampled spectrum: PAR, PPFD, ePPFD, YPF, R:FR, PSS, DLI.

Every figure takes ``wavelengths_nm`` (1-D, ascending) and ``spectral_irradiance_w_m2_nm`` of
shape (n,) or (..., n) for many cells at once, linear between samples and zero outside them, and
integrates exactly over its band (core.spectra.photon_integrals). Any spectral quantity works, incident or
absorbed: the figure is then "absorbed PPFD" and so on. Per-bucket GreenFlux results are handled
by core.plant.plant_figures_buckets; :func:`of_spectrum` applies a figure to a :class:`Spectrum`.

Definitions and sources:

- PAR and PPFD: 400-700 nm (McCree 1972, Agric. Meteorol. 10:443-453; ASABE S640, 2017),
  photon flux = integral E(lambda) lambda / (h c N_A) dlambda x 1e6 umol/mol, lambda in m.
- ePPFD (extended PPFD): 400-750 nm (Zhen & Bugbee 2020, Plant Cell Environ. 43:1259-1272).
- YPF: photons weighted by McCree's (1972a) relative quantum efficiency (Sager et al. 1988, Trans.
  ASAE 31:1882-1889; ASABE S640), 350-725 nm where the RQE is tabulated (core.plant.action_spectra).
- R:FR: photon flux 655-665 nm over 725-735 nm (Smith 1982, Annu. Rev. Plant Physiol. 33:481-518);
  "broad": 600-700 over 700-800 nm (the 100 nm red and far-red wavebands of ANSI/ASABE S640,
  Quantities and Units of Electromagnetic Radiation for Plants, 2017).
- PSS (phytochrome photostationary state, Pfr/Ptot): Sager et al. (1988):
  sum N sigma_R / (sum N sigma_R + sum N sigma_FR) over 300-800 nm, N the photon flux.
- DLI: PPFD x photoperiod x 3600 s/h x 1e-6 mol/umol.
"""

from __future__ import annotations

import numpy as np

from .action_spectra import default_phytochrome_cross_sections, mccree_rqe
from ..errors import InputError
from ..spectra.photon_integrals import check_spectral_values, check_wavelengths, sample_coefficients
from ..spectra.spectrum import Spectrum

PAR_BAND_NM = (400.0, 700.0)
EXTENDED_PAR_BAND_NM = (400.0, 750.0)
PHYTOCHROME_BAND_NM = (300.0, 800.0)
RED_FAR_RED_BANDS_NM = {
    "smith1982": ((655.0, 665.0), (725.0, 735.0)),
    "broad": ((600.0, 700.0), (700.0, 800.0)),
}


def _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, band_nm, *, photons=True, weight=None):
    w = check_wavelengths(wavelengths_nm)
    e = check_spectral_values(spectral_irradiance_w_m2_nm, w.size, "spectral_irradiance_w_m2_nm")
    return e @ sample_coefficients(w, band_nm, photons=photons, weight=weight)


def safe_ratio(numerator, denominator):
    """Elementwise ratio; NaN where both are 0 (a dark cell), inf where only the denominator is."""
    with np.errstate(divide="ignore", invalid="ignore"):
        return np.true_divide(numerator, denominator)


def photon_flux_umol_m2_s(wavelengths_nm, spectral_irradiance_w_m2_nm, band_nm, weight=None):
    """Photon flux (umol m-2 s-1) in ``band_nm`` = (low, high) nm, optionally weighted by an
    :class:`~core.plant.action_spectra.ActionSpectrum`."""
    return _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, band_nm, weight=weight)


def par_w_m2(wavelengths_nm, spectral_irradiance_w_m2_nm):
    """PAR as energy irradiance (W m-2): integral of E over 400-700 nm."""
    return _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, PAR_BAND_NM, photons=False)


def ppfd(wavelengths_nm, spectral_irradiance_w_m2_nm):
    """Photosynthetic photon flux density (umol m-2 s-1), 400-700 nm (McCree 1972)."""
    return _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, PAR_BAND_NM)


def eppfd(wavelengths_nm, spectral_irradiance_w_m2_nm):
    """Extended PPFD (umol m-2 s-1), 400-750 nm (Zhen & Bugbee 2020)."""
    return _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, EXTENDED_PAR_BAND_NM)


ppfd_extended = eppfd


def ypf(wavelengths_nm, spectral_irradiance_w_m2_nm, rqe=None):
    """Yield photon flux (umol m-2 s-1): photons weighted by McCree's relative quantum efficiency
    (``rqe``, default :func:`core.plant.action_spectra.mccree_rqe` "field"; Sager et al. 1988)."""
    rqe = mccree_rqe() if rqe is None else rqe
    return _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, rqe.range_nm, weight=rqe)


def red_far_red(wavelengths_nm, spectral_irradiance_w_m2_nm, definition="smith1982"):
    """Red to far-red photon ratio. ``definition`` "smith1982": 655-665 / 725-735 nm (Smith 1982);
    "broad": 600-700 / 700-800 nm (ASABE S640 wavebands). NaN for a cell with no light in
    either band."""
    if definition not in RED_FAR_RED_BANDS_NM:
        raise InputError(f"R:FR definition must be one of {sorted(RED_FAR_RED_BANDS_NM)}, got {definition!r}")
    red, far_red = RED_FAR_RED_BANDS_NM[definition]
    return safe_ratio(_figure(wavelengths_nm, spectral_irradiance_w_m2_nm, red),
                  _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, far_red))


def pss(wavelengths_nm, spectral_irradiance_w_m2_nm, cross_sections=None):
    """Phytochrome photostationary state Pfr/Ptot = Σ N σ_R / Σ N (σ_R + σ_FR) over photon
    flux N (Sager et al. 1988), 300-800 nm.

    ``cross_sections``: (sigma_R, sigma_FR) action spectra, e.g. from
    :func:`core.plant.action_spectra.read_phytochrome_csv`. None: the shipped Mancinelli (1994) type I
    phytochrome compilation (presets/plant/mancinelli1994_phytochrome.csv), or a Sager et al.
    (1988) table if a user put ``presets/plant/sager1988_phytochrome.csv`` there.
    """
    sigma_r, sigma_fr = default_phytochrome_cross_sections() if cross_sections is None else cross_sections
    to_pfr = _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, PHYTOCHROME_BAND_NM, weight=sigma_r)
    to_pr = _figure(wavelengths_nm, spectral_irradiance_w_m2_nm, PHYTOCHROME_BAND_NM, weight=sigma_fr)
    return safe_ratio(to_pfr, to_pfr + to_pr)


def dli_mol_m2_d(ppfd_umol_m2_s, photoperiod_h):
    """Daily light integral (mol m-2 d-1) of a constant PPFD over ``photoperiod_h`` hours (0-24)."""
    q = np.asarray(ppfd_umol_m2_s, dtype=np.float64)
    h = np.asarray(photoperiod_h, dtype=np.float64)
    if np.any(~np.isfinite(h)) or np.any((h < 0) | (h > 24)):
        raise InputError(f"photoperiod_h must be within 0-24 h, got {photoperiod_h!r}")
    return q * h * 3600.0 * 1e-6


def uniformity(values):
    """Uniformity of a grid of values (PPFD, irradiance, ...): (min/avg, min/max), NaNs ignored.

    Both are NaN when the average (or maximum) is 0; InputError when there is no finite value or a
    value is negative or infinite."""
    v = np.asarray(values, dtype=np.float64).ravel()
    finite = v[~np.isnan(v)]
    if v.size == 0:
        raise InputError("uniformity of an empty grid: no values given")
    if finite.size == 0:
        raise InputError(f"uniformity: all {v.size} value(s) are NaN")
    if np.any(np.isinf(finite)) or np.any(finite < 0):
        raise InputError("uniformity: values must be finite and >= 0")
    lo, mean, hi = finite.min(), finite.mean(), finite.max()
    return float(safe_ratio(lo, mean)), float(safe_ratio(lo, hi))


def of_spectrum(figure, spectrum, *args, **options):
    """Apply a figure of this module to a :class:`Spectrum` (values in W m-2 nm-1), e.g.
    ``of_spectrum(ppfd, spd)`` or ``of_spectrum(red_far_red, spd, "broad")``."""
    if not isinstance(spectrum, Spectrum):
        raise InputError(f"expected a Spectrum, got {type(spectrum).__name__}")
    return figure(spectrum.wavelengths_nm, spectrum.values, *args, **options)
