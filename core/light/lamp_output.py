"""A lamp's output in the unit its data sheet gives, converted to radiant power over its SPD.

A lamp is photometry (shape of the distribution) + SPD (shape of the spectrum) + output. The
output may be stated as

- radiant power P (W) over the SPD's defined range;
- luminous flux Φv (lm): P = Φv / K, with the SPD's luminous efficacy of radiation
  K = K_m ∫ V(λ) S(λ) dλ / ∫ S(λ) dλ, K_m = 683 lm/W and V the CIE 1924 photopic luminosity
  function (CIE 018:2019; the paper's Equation 1), with colour-science's V(λ) data and K_m;
- photosynthetic photon flux PPF (µmol/s, 400-700 nm, McCree 1972; ANSI/ASABE S640):
  P = PPF · ∫ S dλ / ∫_400^700 S(λ) λ/(h c N_A) dλ (exact SI constants, core.spectra.units);
- electrical power (W) times photon efficacy (µmol/J of PPF, as horticultural data sheets state
  it, ANSI/ASABE S640): PPF = W_el × efficacy, then as above;
- total photon flux (µmol/s over the whole SPD).

Exactly one is given. All integrals are exact for the piecewise-linear SPD.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..spectra.spectrum import Spectrum, colour_science
from ..spectra.units import spectrum_watts_per_umol_s

PAR_BAND_NM = (400.0, 700.0)
OUTPUT_FIELDS = ("power", "luminous_flux_lm", "ppf_umol_s", "electrical_w", "photon_flux_umol_s")


def restrict(spd: Spectrum, lo_nm: float, hi_nm: float) -> Spectrum | None:
    """The part of ``spd`` inside [lo, hi] nm (end points interpolated), or None if none is."""
    w = spd.wavelengths_nm
    lo, hi = max(lo_nm, w[0]), min(hi_nm, w[-1])
    if hi <= lo:
        return None
    inner = w[(w > lo) & (w < hi)]
    wl = np.concatenate([[lo], inner, [hi]])
    return Spectrum(wl, spd(wl), name=f"{spd.name} {lo:g}-{hi:g} nm")


def photopic_efficiency():
    """CIE 1924 photopic V(λ) as an action spectrum, linear between colour-science's 1 nm values
    (``SDS_LEFS_PHOTOPIC``, 360-830 nm, zero outside), for band integrals over buckets."""
    from ..plant.action_spectra import ActionSpectrum
    v_sd = colour_science().colorimetry.SDS_LEFS_PHOTOPIC["CIE 1924 Photopic Standard Observer"]
    return ActionSpectrum(v_sd.wavelengths, v_sd.values, interpolation="linear", name="V(λ), CIE 1924 photopic",
                          source="colour-science SDS_LEFS_PHOTOPIC")


def max_luminous_efficacy_lm_w() -> float:
    """K_m = 683 lm/W (colour-science's CONSTANT_K_M)."""
    return float(colour_science().constants.CONSTANT_K_M)


def luminous_efficacy_lm_w(spd: Spectrum) -> float:
    """K of the SPD, lm/W: K_m ∫ V S dλ / ∫ S dλ with colour-science's CIE 1924 photopic V(λ)
    (``SDS_LEFS_PHOTOPIC``, 360-830 nm at 1 nm, zero outside) and K_m (``CONSTANT_K_M`` = 683 lm/W).
    V and S are both taken piecewise linear; on the union of their nodes the product is quadratic
    per segment and integrated exactly, so narrow LED lines are not smeared. (colour 0.4.6's own ``luminous_efficacy`` calls
    ``np.trapezoid``, which numpy 1.26 — pinned for Blender — lacks.)"""
    colour = colour_science()
    v_sd = colour.colorimetry.SDS_LEFS_PHOTOPIC["CIE 1924 Photopic Standard Observer"]
    v = Spectrum(v_sd.wavelengths, v_sd.values, name="V(λ)")
    w = spd.wavelengths_nm
    nodes = np.union1d(w, v.wavelengths_nm[(v.wavelengths_nm > w[0]) & (v.wavelengths_nm < w[-1])])
    s, y, h = spd(nodes), v(nodes), np.diff(nodes)
    visible = float(np.sum(h / 6.0 * (2 * s[:-1] * y[:-1] + s[:-1] * y[1:] + s[1:] * y[:-1] + 2 * s[1:] * y[1:])))
    return float(colour.constants.CONSTANT_K_M) * visible / spd.integral()


def ppf_per_watt_umol_j(spd: Spectrum) -> float:
    """µmol/s of 400-700 nm photons per W of the SPD's total radiant power."""
    par = restrict(spd, *PAR_BAND_NM)
    if par is None or par.integral() <= 0.0:
        return 0.0
    return par.integral() / spectrum_watts_per_umol_s(par) / spd.integral()


def radiant_power_w(spd: Spectrum, lamp: str, *, power=None, luminous_flux_lm=None, ppf_umol_s=None,
                    electrical_w=None, efficacy_umol_j=None, photon_flux_umol_s=None) -> float:
    """Radiant power (W) over ``spd`` for the one output given (see the module docstring)."""
    given = {k: v for k, v in (("power", power), ("luminous_flux_lm", luminous_flux_lm),
                               ("ppf_umol_s", ppf_umol_s), ("electrical_w", electrical_w),
                               ("photon_flux_umol_s", photon_flux_umol_s)) if v is not None}
    if len(given) != 1:
        raise InputError(f"lamp {lamp!r}: give exactly one output of {', '.join(OUTPUT_FIELDS)}; "
                         f"got {', '.join(given) or 'none'}")
    (field, value), = given.items()
    value = _non_negative(value, lamp, field)
    if (field == "electrical_w") != (efficacy_umol_j is not None):
        raise InputError(f"lamp {lamp!r}: electrical_w and efficacy_umol_j go together")
    if field == "power":
        return value
    if field == "luminous_flux_lm":
        k = luminous_efficacy_lm_w(spd)
        if not k > 0.0:
            raise InputError(f"lamp {lamp!r}: spectrum {spd.name!r} has no visible light, so a "
                             "luminous flux cannot be converted to watts")
        return value / k
    if field == "photon_flux_umol_s":
        return value * spectrum_watts_per_umol_s(spd)
    ppf = value if field == "ppf_umol_s" else value * _non_negative(efficacy_umol_j, lamp, "efficacy_umol_j")
    per_w = ppf_per_watt_umol_j(spd)
    if not per_w > 0.0:
        raise InputError(f"lamp {lamp!r}: spectrum {spd.name!r} has no 400-700 nm light, so a PPF "
                         "cannot be converted to watts")
    return ppf / per_w


def _non_negative(value, lamp, field):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"lamp {lamp!r}: {field} must be a number, got {value!r}") from None
    if not math.isfinite(x) or x < 0.0:
        raise InputError(f"lamp {lamp!r}: {field} must be a finite number >= 0, got {value!r}")
    return x
