"""Diffuse sky light entering the scene from the whole upper hemisphere.

A sky is a continuum of collimated beams: from the directions dω around d comes radiance L(d),
and the rays of direction d that reach the scene's bounding box cross exactly one of its faces
facing the sky side (the box is convex). The power entering from dω is L(d) dω · Σ_i |d_i| A_i
(A_i the areas of the box faces normal to axis i), so the lamp tabulates W(d) = L(d) Σ_i |d_i| A_i
on a (φ, θ) grid of travel directions (bilinear between nodes, see core/light/direction_table.py),
samples d from it, picks the entry face with probability |d_i| A_i / Σ and a uniform point on it
(shaders/lamps.glsl). For an unobstructed horizontal face this delivers the diffuse horizontal
irradiance exactly up to the bilinear interpolation of W (about 1e-5 at the 1° default grid).

Radiance shapes come from :func:`greenflux.core.daylight.sky.sky_radiance` (uniform, CIE overcast, CIE
general sky types 1-15), scaled by the diffuse horizontal irradiance (W/m², over the SPD) or by
the horizontal photon flux density (µmol m⁻² s⁻¹ over the SPD). Light from below the horizon
(ground-reflected light from outside the scene) is not modelled: put a ground in the scene.
"""

from __future__ import annotations

import numpy as np

from ..light.direction_table import DirectionTable
from ..errors import InputError
from ..light.lamps import SKY, Lamp, _positive
from .sky import SKY_MODELS, sky_radiance


class SkyLamp(Lamp):
    """Diffuse sky of ``model`` (see ``greenflux.core.daylight.sky.SKY_MODELS``) giving
    ``diffuse_horizontal_irradiance`` W/m² (or ``photon_flux_umol_s`` µmol m⁻² s⁻¹) on an
    unobstructed horizontal plane. CIE general skies other than types 1, 3 and 5 need the sun's
    ``sun_zenith_deg`` and ``sun_azimuth_deg`` (from north, clockwise). ``north_deg``: angle of
    geographic north from the scene's +y axis, counter-clockwise seen from above.
    """

    kind = SKY

    def __init__(self, model="cie_overcast", diffuse_horizontal_irradiance=None, *, photon_flux_umol_s=None,
                 spectrum=None, sun_zenith_deg=None, sun_azimuth_deg=None, north_deg=0.0, resolution_deg=1.0,
                 name="sky"):
        super().__init__(diffuse_horizontal_irradiance, photon_flux_umol_s, spectrum, name)
        if model not in SKY_MODELS:
            raise InputError(f"lamp {name!r}: unknown sky model {model!r}; choose one of {', '.join(SKY_MODELS)}")
        self.model = model
        self.sun_zenith_deg = None if sun_zenith_deg is None else _positive(sun_zenith_deg, name, "sun_zenith_deg")
        self.sun_azimuth_deg = None if sun_azimuth_deg is None else float(sun_azimuth_deg)
        self.north_deg = float(north_deg)
        self.resolution_deg = _positive(resolution_deg, name, "resolution_deg", allow_zero=False)
        steps = 90.0 / self.resolution_deg
        if abs(steps - round(steps)) > 1e-9 or steps > 900:
            raise InputError(f"lamp {name!r}: resolution_deg must divide 90 (at least 0.1), got {resolution_deg!r}")
        self._check_output()
        self._radiance(np.array([0.0]), np.array([0.0]))  # a missing sun position fails here, not at trace time
        self._tables = {}

    @property
    def diffuse_horizontal_irradiance(self):
        return self.power

    def _radiance(self, zenith_rad, azimuth_rad):
        sun = {}
        if self.sun_zenith_deg is not None and self.sun_azimuth_deg is not None:
            sun = {"sun_zenith_rad": np.radians(self.sun_zenith_deg),
                   "sun_azimuth_rad": np.radians(self.sun_azimuth_deg)}
        try:
            return sky_radiance(self.model, zenith_rad, azimuth_rad, **sun)
        except InputError as exc:
            raise InputError(f"lamp {self.name!r}: {exc}") from None

    def box(self, scene_bounds):
        """Centre and half extents of the box light enters through (the scene bounds, padded)."""
        lo, hi = (np.asarray(b, dtype=np.float64) for b in scene_bounds)
        pad = 1e-6 * max(1.0, float(np.max(hi - lo)))
        return 0.5 * (lo + hi), 0.5 * (hi - lo) + pad

    def direction_table(self, scene_bounds) -> DirectionTable:
        """W(φ, θ) = L · Σ|d_i| A_i over travel directions d = (sin θ cos φ, sin θ sin φ, −cos θ)."""
        key = tuple(np.concatenate(scene_bounds).round(12))
        if key not in self._tables:
            _, h = self.box(scene_bounds)
            n = int(round(90.0 / self.resolution_deg))
            theta = np.linspace(0.0, 90.0, n + 1)
            phi = np.linspace(0.0, 360.0, 4 * n + 1)
            pp, tt = np.meshgrid(np.radians(phi), np.radians(theta), indexing="ij")
            d = np.stack([np.sin(tt) * np.cos(pp), np.sin(tt) * np.sin(pp), -np.cos(tt)], axis=-1)
            towards_sky = -d
            north = np.radians(self.north_deg)  # scene → east-north-up: rotate by −north about z
            east_c = np.cos(north) * towards_sky[..., 0] + np.sin(north) * towards_sky[..., 1]
            north_c = -np.sin(north) * towards_sky[..., 0] + np.cos(north) * towards_sky[..., 1]
            azimuth = np.mod(np.arctan2(east_c, north_c), 2 * np.pi)
            face_area = 4.0 * np.array([h[1] * h[2], h[0] * h[2], h[0] * h[1]])
            projected = np.abs(d) @ face_area
            values = self._radiance(tt, azimuth) * projected
            self._tables[key] = DirectionTable(phi, theta, values, label=f"lamp {self.name!r} sky")
        return self._tables[key]

    def total_power_w(self, grid, scene_bounds=None):
        if scene_bounds is None:
            raise InputError(f"lamp {self.name!r}: a sky's power depends on the scene's bounding box")
        return super().total_power_w(grid) * self.direction_table(scene_bounds).integral()

    def half_extents(self, scene_bounds):
        return self.box(scene_bounds)[1]

    def emitter(self, scene_bounds):
        centre, _ = self.box(scene_bounds)
        return SKY, centre, np.array([0.0, 0.0, -1.0]), np.array([1.0, 0.0, 0.0]), np.array([0.0, 1.0, 0.0]), \
            (0.0, 0.0)
