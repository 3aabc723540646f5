"""Light sources: where photons start, in which direction, with what spectrum and power.

Every lamp is a physical light distribution (emitter shape and direction law) plus a spectral
power distribution (SPD), as in the GPUFlux paper (section 2.2). Output is given either as
radiant power in watts (``power``) or as photon flux in µmol/s (``photon_flux_umol_s``), both
meaning the lamp's total over its SPD's defined range. Without ``spectrum`` the SPD is equal
energy per nm over the traced spectral grid.

Only the part of the SPD inside the traced grid is emitted; ``Lamp.bucket_power_w`` says how much.
"""

from __future__ import annotations

import math
import numpy as np

from ..errors import InputError
from ..spectra.spectrum import Spectrum, SpectralGrid
from ..spectra.units import spectrum_watts_per_umol_s

# Emitter kinds: each names its entry of gpu/contract.py LAMP_KINDS (shader id and feature flag).
POINT, SPOT, SUN, RECT, DISC, PHOTOMETRIC, SKY = "point", "spot", "sun", "rect", "disc", "photometric", "sky"


def _vector(value, lamp, field_name, unit=False):
    v = np.asarray(value, dtype=np.float64).reshape(-1)
    if v.shape != (3,) or not np.all(np.isfinite(v)):
        raise InputError(f"lamp {lamp!r}: {field_name} must be 3 finite numbers, got {value!r}")
    if unit:
        n = np.linalg.norm(v)
        if n == 0.0:
            raise InputError(f"lamp {lamp!r}: {field_name} must not be the zero vector")
        v = v / n
    return v


def _positive(value, lamp, field_name, allow_zero=True):
    try:
        x = float(value)
    except (TypeError, ValueError):
        raise InputError(f"lamp {lamp!r}: {field_name} must be a number, got {value!r}") from None
    if not math.isfinite(x) or x < 0.0 or (x == 0.0 and not allow_zero):
        raise InputError(f"lamp {lamp!r}: {field_name} must be a finite number "
                         f"{'>= 0' if allow_zero else '> 0'}, got {value!r}")
    return x


def orthonormal_basis(n):
    """Two unit vectors perpendicular to unit ``n`` and each other (Duff et al. 2017, JCGT 6(1))."""
    sign = 1.0 if n[2] >= 0.0 else -1.0
    a = -1.0 / (sign + n[2])
    b = n[0] * n[1] * a
    t = np.array([1.0 + sign * n[0] * n[0] * a, sign * b, -sign * n[0]])
    s = np.array([b, sign + n[1] * n[1] * a, -n[1]])
    return t, s


class Lamp:
    """Common part of every lamp: name, spectrum and output (radiant W or µmol/s). Each emitter
    class declares its ``kind``, the name of its entry in gpu/contract.py ``LAMP_KINDS``."""

    kind: str | None = None

    def __init__(self, power=None, photon_flux_umol_s=None, spectrum=None, name="lamp"):
        self.power, self.photon_flux_umol_s = power, photon_flux_umol_s
        self.spectrum, self.name = spectrum, str(name)

    def __repr__(self):
        out = f"power={self.power} W" if self.power is not None else f"photon_flux={self.photon_flux_umol_s} umol/s"
        return f"{type(self).__name__}({self.name!r}, {out})"

    def _check_output(self):
        if self.power is not None and self.photon_flux_umol_s is not None:
            raise InputError(f"lamp {self.name!r}: give either power (W) or photon_flux_umol_s, not both")
        if self.power is None and self.photon_flux_umol_s is None:
            raise InputError(f"lamp {self.name!r}: give power (W) or photon_flux_umol_s")
        if self.power is not None:
            _positive(self.power, self.name, "power")
        else:
            _positive(self.photon_flux_umol_s, self.name, "photon_flux_umol_s")
        self._check_spectrum()

    def _check_spectrum(self):
        if self.spectrum is not None and not isinstance(self.spectrum, Spectrum):
            raise InputError(f"lamp {self.name!r}: spectrum must be a greenflux.Spectrum")
        if self.spectrum is not None and self.spectrum.integral() <= 0.0:
            raise InputError(f"lamp {self.name!r}: spectrum {self.spectrum.name!r} has no power (integral <= 0)")
        if self.spectrum is not None and np.any(self.spectrum.values < 0.0):
            raise InputError(f"lamp {self.name!r}: spectrum {self.spectrum.name!r} has negative values")

    def _spd(self, grid: SpectralGrid) -> Spectrum:
        if self.spectrum is not None:
            return self.spectrum
        return Spectrum([grid.start_nm, grid.end_nm], [1.0, 1.0], name="equal energy")

    def total_power_w(self, grid: SpectralGrid, scene_bounds=None) -> float:
        """Radiant power over the whole SPD, W (photon flux converted with exact constants)."""
        if self.power is not None:
            return float(self.power)
        return float(self.photon_flux_umol_s) * spectrum_watts_per_umol_s(self._spd(grid))

    def bucket_power_w(self, grid: SpectralGrid, scene_bounds=None) -> np.ndarray:
        """Power emitted into each bucket of ``grid``, W; parts of the SPD outside the grid are not traced."""
        spd = self._spd(grid)
        shape = grid.bucket_integrals(spd) / spd.integral()
        return self.total_power_w(grid, scene_bounds) * shape

    def emitter(self, scene_bounds) -> tuple:
        """(kind name, origin, axis, u, v, params) as packed for the shader; see shaders/lamps.glsl."""
        raise NotImplementedError

    def direction_table(self, scene_bounds):
        """The tabulated direction distribution the shader samples (photometric lamps, skies), or None."""
        return None

    def half_extents(self, scene_bounds) -> np.ndarray:
        """Half sizes (m) of the lamp's emitting box or opening, as packed for the shader; zeros if none."""
        return np.zeros(3)


class PointLamp(Lamp):
    """Isotropic point source: radiant intensity P / 4π in every direction."""

    kind = POINT

    def __init__(self, position, power=None, *, photon_flux_umol_s=None, spectrum=None, name="point"):
        super().__init__(power, photon_flux_umol_s, spectrum, name)
        self.position = _vector(position, name, "position")
        self._check_output()

    def emitter(self, scene_bounds):
        z = np.zeros(3)
        return POINT, self.position, np.array([0.0, 0.0, 1.0]), z, z, (0.0, 0.0)


class SpotLamp(Lamp):
    """Spot: uniform radiant intensity inside a cone of ``half_angle`` degrees around ``direction``.

    With ``soft_edge`` (degrees, <= half_angle) the intensity falls from full at
    ``half_angle - soft_edge`` to zero at ``half_angle`` as a smoothstep in cos θ.
    """

    kind = SPOT

    def __init__(self, position, direction, half_angle, power=None, *, soft_edge=0.0,
                 photon_flux_umol_s=None, spectrum=None, name="spot"):
        super().__init__(power, photon_flux_umol_s, spectrum, name)
        self.position = _vector(position, name, "position")
        self.direction = _vector(direction, name, "direction", unit=True)
        self.half_angle = _positive(half_angle, name, "half_angle", allow_zero=False)
        if self.half_angle > 180.0:
            raise InputError(f"lamp {name!r}: half_angle must be in (0, 180] degrees, got {half_angle!r}")
        self.soft_edge = _positive(soft_edge, name, "soft_edge")
        if self.soft_edge > self.half_angle:
            raise InputError(f"lamp {name!r}: soft_edge ({soft_edge}°) exceeds half_angle ({half_angle}°)")
        self._check_output()

    @property
    def cos_outer(self):
        return math.cos(math.radians(self.half_angle))

    @property
    def cos_inner(self):
        return math.cos(math.radians(self.half_angle - self.soft_edge))

    def solid_angle_weight_sr(self) -> float:
        """∫ f(θ) dΩ of the relative profile f (1 inside, smoothstep edge): P = I_max · this."""
        # ∫ smoothstep over its ramp is half the ramp length (in cos θ).
        return 2.0 * math.pi * ((1.0 - self.cos_inner) + 0.5 * (self.cos_inner - self.cos_outer))

    def intensity_w_sr(self, theta_rad, grid: SpectralGrid) -> np.ndarray:
        """Radiant intensity (W/sr, whole grid) at angle θ from the axis."""
        c = np.cos(np.asarray(theta_rad, dtype=np.float64))
        ramp = self.cos_inner - self.cos_outer
        if ramp > 0.0:
            x = np.clip((c - self.cos_outer) / ramp, 0.0, 1.0)
            f = x * x * (3.0 - 2.0 * x)
        else:
            f = (c >= self.cos_outer).astype(np.float64)
        return self.bucket_power_w(grid).sum() / self.solid_angle_weight_sr() * f

    def emitter(self, scene_bounds):
        u, v = orthonormal_basis(self.direction)
        return SPOT, self.position, self.direction, u, v, (self.cos_outer, self.cos_inner)


class SunLamp(Lamp):
    """Collimated beam travelling along ``direction`` with ``irradiance`` W/m² on a plane normal to it.

    The beam covers the scene footprint: the rectangle, normal to the beam, that bounds the
    projection of the scene's bounding box. Its power is irradiance × that area. ``photon_flux_umol_s``
    here means photon flux density, µmol m⁻² s⁻¹ normal to the beam.
    """

    kind = SUN

    def __init__(self, direction, irradiance=None, *, photon_flux_umol_s=None, spectrum=None, name="sun"):
        super().__init__(irradiance, photon_flux_umol_s, spectrum, name)
        self.direction = _vector(direction, name, "direction", unit=True)
        self._check_output()

    @property
    def irradiance(self):
        return self.power

    def footprint(self, scene_bounds):
        """Corner, edge vectors u, v of the beam rectangle upstream of the scene, and its area (m²)."""
        lo, hi = (np.asarray(b, dtype=np.float64) for b in scene_bounds)
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        t, s = orthonormal_basis(self.direction)
        pt, ps, pd = corners @ t, corners @ s, corners @ self.direction
        pad = 1e-6 * max(1.0, float(np.max(hi - lo)))
        t0, t1 = pt.min() - pad, pt.max() + pad
        s0, s1 = ps.min() - pad, ps.max() + pad
        d0 = pd.min() - pad - 1e-3 * max(1.0, float(np.max(hi - lo)))
        corner = t * t0 + s * s0 + self.direction * d0
        return corner, t * (t1 - t0), s * (s1 - s0), (t1 - t0) * (s1 - s0)

    def total_power_w(self, grid, scene_bounds=None):
        if scene_bounds is None:
            raise InputError(f"lamp {self.name!r}: a sun's power depends on the scene footprint")
        return super().total_power_w(grid) * self.footprint(scene_bounds)[3]

    def emitter(self, scene_bounds):
        corner, u, v, _ = self.footprint(scene_bounds)
        return SUN, corner, self.direction, u, v, (0.0, 0.0)


class AreaLamp(Lamp):
    """One-sided Lambertian emitter: a rectangle (``size=(w, h)`` m) or a disc (``radius`` m; an
    ellipse with ``radius=(rx, ry)``, rx along the width edge, ry along ``up``).

    Centred at ``position``, emitting into the hemisphere around ``direction``; ``up`` orients a
    rectangle's height edge (any vector not parallel to ``direction``). Radiance P / (π A).
    ``kind`` is RECT or DISC, by the shape given.
    """

    kind = RECT

    def __init__(self, position, direction=(0.0, 0.0, -1.0), power=None, *, size=None, radius=None,
                 up=(0.0, 1.0, 0.0), photon_flux_umol_s=None, spectrum=None, name="area"):
        super().__init__(power, photon_flux_umol_s, spectrum, name)
        self.position = _vector(position, name, "position")
        self.direction = _vector(direction, name, "direction", unit=True)
        if (size is None) == (radius is None):
            raise InputError(f"lamp {name!r}: give size=(width, height) for a rectangle or radius for a disc")
        if radius is not None:
            radii = tuple(radius) if isinstance(radius, (tuple, list)) else (radius, radius)
            if len(radii) != 2:
                raise InputError(f"lamp {name!r}: radius must be r or (rx, ry) in metres, got {radius!r}")
            self.kind, self.size = DISC, None
            self.radii = tuple(_positive(r, name, "radius", False) for r in radii)
            self.radius = self.radii[0] if self.radii[0] == self.radii[1] else self.radii
        else:
            if len(tuple(size)) != 2:
                raise InputError(f"lamp {name!r}: size must be (width, height) in metres, got {size!r}")
            self.kind, self.radius = RECT, None
            self.size = tuple(_positive(x, name, "size", False) for x in size)
        up = _vector(up, name, "up")
        height_dir = up - self.direction * float(up @ self.direction)
        if np.linalg.norm(height_dir) < 1e-9 * max(1.0, np.linalg.norm(up)):
            raise InputError(f"lamp {name!r}: up must not be parallel to direction")
        self._v = height_dir / np.linalg.norm(height_dir)
        self._u = np.cross(self._v, self.direction)
        self._check_output()

    @property
    def area_m2(self):
        return math.pi * self.radii[0] * self.radii[1] if self.kind == DISC else self.size[0] * self.size[1]

    def emitter(self, scene_bounds):
        if self.kind == DISC:
            return DISC, self.position, self.direction, self._u * self.radii[0], self._v * self.radii[1], (0.0, 0.0)
        u, v = self._u * self.size[0], self._v * self.size[1]
        return RECT, self.position - 0.5 * (u + v), self.direction, u, v, (0.0, 0.0)
