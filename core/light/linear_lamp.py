"""A linear lamp: a straight line source, as LED bars and interlighting tubes are.

A line of length L along unit ``axis`` t, whose every element dl emits the same distribution.
Directions are written in the lamp's frame (t, n, b): n is the ``normal`` (the side an LED bar
faces, perpendicular to t), b = t × n, and a direction is

    ω = sin λ · t + cos λ · (cos ψ · n + sin ψ · b),

ψ the transverse angle (in the plane perpendicular to the axis, from n towards b) and λ the
longitudinal angle (out of that plane, towards t). The radiant intensity of the whole lamp is

    I(ψ, λ) = I⊥(ψ) · cos λ,

a transverse distribution I⊥ times the cosine longitudinal distribution of a line of Lambertian
elements: the linear source of the aspect-factor method (IES Lighting Handbook, linear sources,
longitudinal class A: I(λ) = I(0) cos λ; J. B. Murdoch, "Illumination Engineering", 1985).
``distribution="cosine"`` is I⊥(ψ) = max(0, cos ψ): each element is then a one-sided Lambertian
strip facing n, so the lamp is the limit of a rectangular AreaLamp of vanishing width. A
tabulated I⊥ (relative values at transverse angles, linear in between) describes a measured
bar; a constant one a bare diffuse tube. Since dω = cos λ dλ dψ, the power is
P = ∫ I dω = (π/2) ∫ I⊥(ψ) dψ, which fixes the scale of I from the stated output.

Photons leave from a uniform point of the segment; ψ is drawn from I⊥ (closed form for cosine,
inverse CDF of the piecewise-linear table) and s = sin λ, whose density cos²λ dλ is √(1 − s²) ds,
as the x-coordinate of a uniform point of the unit disc (shaders/lamps.glsl). Output: ``power``
(W) or ``photon_flux_umol_s`` over the SPD, as the other lamps (core/light/lamps.py).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from .lamps import Lamp, _positive, _vector

LINEAR = "linear"  # the entry of gpu/contract.py LAMP_KINDS


class TransverseProfile:
    """Relative intensity I⊥(ψ) across a linear lamp's axis: values at ascending angles (degrees,
    within ±180), linear in between and zero outside. Angles from 0 up (none negative) describe
    a profile symmetric about the normal and are mirrored to −ψ. ``label`` names it in errors."""

    def __init__(self, angles_deg, values, label="profile"):
        a, f = np.asarray(angles_deg, dtype=np.float64), np.asarray(values, dtype=np.float64)
        if a.ndim != 1 or a.shape != f.shape or len(a) < 2:
            raise InputError(f"{label}: needs at least 2 angles and as many values, got {a.shape} and {f.shape}")
        if not (np.all(np.isfinite(a)) and np.all(np.isfinite(f))) or np.any(f < 0.0):
            raise InputError(f"{label}: angles and values must be finite, values >= 0")
        if np.any(np.diff(a) <= 0.0) or a[0] < -180.0 or a[-1] > 180.0:
            raise InputError(f"{label}: angles must be strictly ascending within -180..180 degrees")
        if a[0] == 0.0:  # symmetric about the normal
            a, f = np.concatenate([-a[:0:-1], a]), np.concatenate([f[:0:-1], f])
        self.angles_deg, self.values, self.label = a, f, label
        self.angles_rad = np.radians(a)
        self.cell_weights = 0.5 * (f[:-1] + f[1:]) * np.diff(self.angles_rad)  # exact for linear I⊥
        if self.cell_weights.sum() <= 0.0:
            raise InputError(f"{label}: the profile emits nothing (all values zero)")

    @property
    def shape(self) -> tuple[int, int]:
        """(angles, 1): the table header the shader reads (the lamp packer, _pack_lamps)."""
        return len(self.angles_rad), 1

    def integral(self) -> float:
        """∫ I⊥(ψ) dψ, ψ in radians."""
        return float(self.cell_weights.sum())

    def value(self, psi_rad) -> np.ndarray:
        psi = np.asarray(psi_rad, dtype=np.float64)
        inside = (psi >= self.angles_rad[0]) & (psi <= self.angles_rad[-1])
        return np.where(inside, np.interp(psi, self.angles_rad, self.values), 0.0)

    def packed(self) -> np.ndarray:
        """float32: cell CDF (n-1, last 1), angles (n, rad), values (n), as shaders/lamps.glsl reads."""
        cdf = np.cumsum(self.cell_weights) / self.cell_weights.sum()
        cdf[-1] = 1.0
        return np.concatenate([cdf, self.angles_rad, self.values]).astype(np.float32)


class LinearLamp(Lamp):
    """Line source centred at ``position`` along ``axis``, ``length_m`` long, facing ``normal``
    (made perpendicular to the axis; default straight down). ``distribution``: "cosine" (a
    one-sided Lambertian line) or ``(angles_deg, relative_intensity)`` across the axis (see
    :class:`TransverseProfile`); along the axis always the cosine of a line of Lambertian
    elements. Output: ``power`` (W) or ``photon_flux_umol_s``, over the SPD ``spectrum``.
    """

    kind = LINEAR

    def __init__(self, position, axis, length_m, power=None, *, normal=(0.0, 0.0, -1.0), distribution="cosine",
                 photon_flux_umol_s=None, spectrum=None, name="linear"):
        super().__init__(power, photon_flux_umol_s, spectrum, name)
        self.position = _vector(position, name, "position")
        self.axis = _vector(axis, name, "axis", unit=True)
        self.length_m = _positive(length_m, name, "length_m", allow_zero=False)
        n = _vector(normal, name, "normal", unit=True)
        n = n - self.axis * float(n @ self.axis)
        if np.linalg.norm(n) < 1e-9:
            raise InputError(f"lamp {name!r}: normal must not be parallel to axis")
        self.normal = n / np.linalg.norm(n)
        self.binormal = np.cross(self.axis, self.normal)
        if isinstance(distribution, str):
            if distribution != "cosine":
                raise InputError(f"lamp {name!r}: distribution must be 'cosine' or (angles_deg, intensity), "
                                 f"got {distribution!r}")
            self.profile = None
        else:
            try:
                angles, values = distribution
            except (TypeError, ValueError):
                raise InputError(f"lamp {name!r}: distribution must be 'cosine' or (angles_deg, intensity)") from None
            self.profile = TransverseProfile(angles, values, label=f"lamp {name!r} distribution")
        self._check_output()

    @property
    def start(self) -> np.ndarray:
        return self.position - 0.5 * self.length_m * self.axis

    @property
    def end(self) -> np.ndarray:
        return self.position + 0.5 * self.length_m * self.axis

    def transverse_intensity(self, psi_rad) -> np.ndarray:
        """Relative I⊥(ψ) at transverse angles ψ (rad, from the normal towards the binormal)."""
        if self.profile is None:
            return np.clip(np.cos(np.asarray(psi_rad, dtype=np.float64)), 0.0, None)
        return self.profile.value(psi_rad)

    def transverse_integral(self) -> float:
        """∫ I⊥(ψ) dψ over ψ in radians (2 for the cosine)."""
        return 2.0 if self.profile is None else self.profile.integral()

    def angles(self, directions) -> tuple[np.ndarray, np.ndarray]:
        """(ψ, λ) in radians of unit world ``directions`` (..., 3) in the lamp's frame."""
        d = np.asarray(directions, dtype=np.float64)
        psi = np.arctan2(d @ self.binormal, d @ self.normal)
        return psi, np.arcsin(np.clip(d @ self.axis, -1.0, 1.0))

    def intensity_w_sr(self, directions, grid) -> np.ndarray:
        """Radiant intensity (W/sr, whole lamp, over the traced grid) in unit world ``directions``:
        P · I⊥(ψ) cos λ / ((π/2) ∫ I⊥ dψ)."""
        psi, lam = self.angles(directions)
        scale = self.bucket_power_w(grid).sum() / (0.5 * math.pi * self.transverse_integral())
        return scale * self.transverse_intensity(psi) * np.cos(lam)

    def direction_table(self, scene_bounds):
        return self.profile

    def emitter(self, scene_bounds):
        return LINEAR, self.start, self.normal, self.axis * self.length_m, self.binormal, (0.0, 0.0)
