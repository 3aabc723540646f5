"""Photon and energy units: exact SI constants and radiant <-> quantum conversions.

The defining constants are those of the 2019 revision of the SI (BIPM, The International System
of Units, 9th edition, 2019, table 1): h = 6.62607015e-34 J s, c = 299792458 m/s,
N_A = 6.02214076e23 /mol, all exact. They are written out here as ``scipy.constants`` (CODATA
2018) has them (the tests compare), not imported from SciPy, which enabling the Blender extension
must not wait for; nor taken from ``colour.constants``: colour-science 0.4.7 has CONSTANT_PLANCK =
6.62607e-34 (truncated) and CONSTANT_AVOGADRO = 6.02214179e23 (CODATA 2006), which would put
photon counts off by about 3e-7 relative. Wavelengths are in nm; no air/vacuum distinction is made.
"""

import numpy as np

from ..errors import InputError
from .spectrum import Spectrum

PLANCK_J_S = 6.62607015e-34             # J s, exact
LIGHT_SPEED_M_S = 299792458.0           # m/s, exact
AVOGADRO_PER_MOL = 6.02214076e23        # /mol, exact

_NM = 1e-9        # m per nm
_UMOL = 1e-6      # mol per umol


def _wavelengths_m(wavelength_nm):
    lam = np.asarray(wavelength_nm, dtype=np.float64)
    if not np.all(np.isfinite(lam)) or np.any(lam <= 0.0):
        raise InputError(f"wavelength_nm must be finite and > 0 nm, got {wavelength_nm!r}")
    return lam * _NM


def photon_energy_j(wavelength_nm):
    """Energy of one photon, J: E = h c / lambda, lambda in nm (scalar or array)."""
    return PLANCK_J_S * LIGHT_SPEED_M_S / _wavelengths_m(wavelength_nm)


def umol_per_joule(wavelength_nm):
    """Photons per joule of radiant energy at lambda (nm), in umol/J:
    lambda / (h c N_A) * 1e6 (about 4.598 umol/J at 550 nm)."""
    return _wavelengths_m(wavelength_nm) / (PLANCK_J_S * LIGHT_SPEED_M_S * AVOGADRO_PER_MOL * _UMOL)


def spectrum_watts_per_umol_s(spd):
    """Radiant power (W) that carries a photon flux of 1 umol/s for a lamp of SPD shape ``spd``.

    ``spd`` is a :class:`Spectrum` in W/nm at any scale; both integrals run over its whole defined
    range: W per (umol/s) = integral S dlambda / integral S(lambda) * umol_per_joule(lambda) dlambda.
    S is piecewise linear, so S * lambda is quadratic on each segment [a, b] and its integral is
    exact: (b - a) / 6 * (S_a (2a + b) + S_b (a + 2b)). Restrict ``spd`` first (for instance to
    400-700 nm) to get the W per umol/s of PAR (McCree 1972 photosynthetic photon flux).
    """
    if not isinstance(spd, Spectrum):
        raise InputError(f"spd must be a Spectrum, got {type(spd).__name__}")
    w, s = spd.wavelengths_nm, spd.values
    if np.any(s < 0.0):
        i = int(np.flatnonzero(s < 0.0)[0])
        raise InputError(f"spectrum '{spd.name}': negative power {s[i]:g} at {w[i]:g} nm")
    a, b, sa, sb = w[:-1], w[1:], s[:-1], s[1:]
    radiant = float(np.sum(0.5 * (sa + sb) * (b - a)))                          # W/nm * nm
    lam_weighted = float(np.sum((b - a) / 6.0 * (sa * (2 * a + b) + sb * (a + 2 * b))))  # nm^2
    if not radiant > 0.0:
        raise InputError(f"spectrum '{spd.name}' carries no power over "
                         f"{w[0]:g}-{w[-1]:g} nm; cannot convert to photons")
    photons_umol_s = lam_weighted * float(umol_per_joule(1.0))  # umol_per_joule is linear in nm
    return radiant / photons_umol_s
