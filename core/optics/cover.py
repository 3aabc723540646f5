"""Greenhouse covers and screens.

A cover is a plane-parallel pane (glass, polycarbonate, a PE film) between air on both sides.
Light meeting it is reflected by the two interfaces and partly absorbed inside: with r the
Fresnel reflectance of one interface (s and p polarisation averaged, for natural light) and τ
the internal transmittance along the refracted path, the multiple reflections sum to

    R = r + (1 - r)² r τ² / (1 - r² τ²),    T = (1 - r)² τ / (1 - r² τ²)

per polarisation (e.g. Duffie & Beckman, Solar Engineering of Thermal Processes, 4th ed., eq.
5.3.1-5.3.5), A = 1 - R - T. τ = τ0^(1/cos θt) from the internal transmittance at normal incidence
τ0 = exp(-α d), with sin θt = sin θi / n (Snell). Reflection is specular; of the transmitted
light the fraction ``haze`` leaves diffusely (diffuse glass, films with anti-drip or diffusing
additives), the rest goes straight on (a thin pane's lateral shift is ignored). The shader
evaluates this at each hit's angle (shaders/surface.glsl); :meth:`Cover.bucket_events` gives the
normal-incidence values.

Screens (shade, energy screens) are fabrics with an open area: :func:`screen` makes a Material
whose open fraction passes light unscattered and whose strips reflect and transmit diffusely.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .material import KIND_FRESNEL, Material
from ..spectra.spectrum import SpectralGrid, Spectrum, _is_number


def fresnel_interface_reflectance(cos_i, n):
    """(r_s, r_p) of an air→medium interface of index n at incidence cos θi (Fresnel equations)."""
    cos_i = np.clip(np.asarray(cos_i, dtype=np.float64), 0.0, 1.0)
    sin_t = np.sqrt(np.maximum(0.0, 1.0 - cos_i**2)) / n
    cos_t = np.sqrt(np.maximum(0.0, 1.0 - sin_t**2))
    rs = ((cos_i - n * cos_t) / (cos_i + n * cos_t)) ** 2
    rp = ((cos_t - n * cos_i) / (cos_t + n * cos_i)) ** 2
    return rs, rp, cos_t


def slab_reflectance_transmittance(cos_i, n, tau0):
    """(R, T) of a pane of index n and normal internal transmittance τ0 at incidence cos θi,
    natural light (module docstring formulas)."""
    rs, rp, cos_t = fresnel_interface_reflectance(cos_i, n)
    tau = np.asarray(tau0, dtype=np.float64) ** (1.0 / np.maximum(cos_t, 1e-12))
    out_r, out_t = 0.0, 0.0
    for r in (rs, rp):
        denom = 1.0 - (r * tau) ** 2
        out_r = out_r + 0.5 * (r + (1.0 - r) ** 2 * r * tau**2 / denom)
        out_t = out_t + 0.5 * ((1.0 - r) ** 2 * tau / denom)
    return out_r, out_t


class Cover(Material):
    """A pane with Fresnel reflection and transmission (module docstring). ``refractive_index``
    n > 1; ``internal_transmittance`` τ0 (float or Spectrum) through the pane at normal
    incidence, excluding the surface reflections; ``haze`` the diffusely transmitted fraction."""

    __slots__ = ("refractive_index", "internal_transmittance", "haze")
    kind = KIND_FRESNEL

    def __init__(self, name, refractive_index=1.52, internal_transmittance=1.0, haze=0.0):
        super().__init__(name, reflectance=0.0)
        if not _is_number(refractive_index) or not 1.0 < float(refractive_index) < 4.0:
            raise InputError(f"cover '{name}' refractive_index must be in (1, 4), got {refractive_index!r}")
        if not _is_number(haze) or not 0.0 <= float(haze) <= 1.0:
            raise InputError(f"cover '{name}' haze must be a fraction in [0, 1], got {haze!r}")
        self.refractive_index, self.haze = float(refractive_index), float(haze)
        self.internal_transmittance = self._checked("internal_transmittance", internal_transmittance)

    def internal_transmittance_buckets(self, grid) -> np.ndarray:
        """τ0 per bucket (bucket mean), checked within [0, 1]."""
        grid = SpectralGrid.coerce(grid)
        tau = self.internal_transmittance
        wl = self._sample_points(grid, tau)
        self._check("front", ("internal_transmittance",), [self._at(tau, wl)], lambda i: f"at {wl[i]:g} nm")
        return np.clip(grid.bucket_means(tau), 0.0, 1.0)

    def bucket_events(self, grid):
        """Normal-incidence events (diffuse R, specular R, diffuse T, direct T), both sides alike."""
        tau0 = self.internal_transmittance_buckets(grid)
        r, t = slab_reflectance_transmittance(1.0, self.refractive_index, tau0)
        side = np.column_stack([np.zeros_like(r), r, self.haze * t, (1.0 - self.haze) * t])
        return np.stack([side, side], axis=1)

    def shader_params(self) -> tuple:
        return (self.kind, -1.0, self.refractive_index, self.haze)

    def __repr__(self):
        tau = self.internal_transmittance
        tau = tau.name if isinstance(tau, Spectrum) else f"{tau:g}"
        return f"Cover({self.name!r}, n={self.refractive_index:g}, internal_transmittance={tau}, haze={self.haze:g})"


def screen(name, open_fraction, strip_reflectance, strip_transmittance=0.0, strip_reflectance_back=None,
           strip_transmittance_back=None):
    """A shade or energy screen: ``open_fraction`` of the light passes through the gaps
    unscattered; the strips (the rest) reflect and transmit diffusely with the given fractions
    (floats or Spectra; the back side may differ, e.g. aluminised on one face)."""
    if not _is_number(open_fraction) or not 0.0 <= float(open_fraction) <= 1.0:
        raise InputError(f"screen '{name}' open_fraction must be a fraction in [0, 1], got {open_fraction!r}")
    closed = 1.0 - float(open_fraction)

    def scaled(value):
        if value is None:
            return None
        if isinstance(value, Spectrum):
            return Spectrum(value.wavelengths_nm, closed * value.values, name=f"{value.name} × {closed:g}")
        return closed * float(value)

    return Material(name, scaled(strip_reflectance), scaled(strip_transmittance),
                    scaled(strip_reflectance_back), scaled(strip_transmittance_back),
                    direct_transmittance=float(open_fraction))
