"""Surface materials: what a surface does with the light reaching it, per side, per bucket.

The front side is the one the triangle normal points to. Four scattering events share the light
that is not absorbed, each a fraction of the incident radiant flux (reflectance and
transmittance as defined in the CIE International Lighting Vocabulary, CIE S 017):

- ``reflectance``: diffuse (Lambertian) reflection;
- ``specular``: specular reflection, a mirror or, with ``shininess`` n, a Phong lobe
  cos^n(α) around the mirror direction (Phong 1975; the paper's Phong shader);
- ``transmittance``: diffuse (Lambertian) transmission;
- ``direct_transmittance``: light passing straight through, unscattered (a clear film, the open
  area of a screen).

Absorptance is 1 minus their sum, so the four add up to at most 1 on each side at every
wavelength. Angle-dependent covers (Fresnel glass) are :class:`greenflux.core.optics.cover.Cover`.
"""

import numpy as np

from ..errors import InputError
from ..spectra.spectrum import SpectralGrid, Spectrum, _is_number

_TOL = 1e-9  # slack for rounding in R, T in [0, 1] and R + T <= 1
EVENTS = ("reflectance", "specular", "transmittance", "direct_transmittance")
_SIDES = (("front", EVENTS), ("back", tuple(f"{e}_back" for e in EVENTS)))
KIND_LAMBERT_PHONG, KIND_FRESNEL = 0, 1  # shaders/surface.glsl


class Material:
    """Lambertian reflector + diffuse transmitter; front (side the triangle normal points to) and
    back may differ. Values are floats in [0, 1] or :class:`Spectrum` objects (unitless).

    A back value of None is the same as the front value. A Spectrum that does not cover the
    trace's grid is zero outside its defined range (it absorbs there), as everywhere in GreenFlux.
    """

    __slots__ = ("_name", "_values", "_optics_cache", "shininess")
    kind = KIND_LAMBERT_PHONG

    def __init__(self, name, reflectance=0.5, transmittance=0.0,
                 reflectance_back=None, transmittance_back=None, *, specular=0.0, specular_back=None,
                 shininess=None, direct_transmittance=0.0, direct_transmittance_back=None):
        if not isinstance(name, str) or not name:
            raise InputError(f"material name must be a non-empty string, got {name!r}")
        self._name = name
        front = {"reflectance": reflectance, "specular": specular, "transmittance": transmittance,
                 "direct_transmittance": direct_transmittance}
        back = {"reflectance": reflectance_back, "specular": specular_back, "transmittance": transmittance_back,
                "direct_transmittance": direct_transmittance_back}
        given = dict(front)
        given.update({f"{e}_back": front[e] if back[e] is None else back[e] for e in EVENTS})
        self._values = {field: self._checked(field, v) for field, v in given.items()}
        if shininess is not None and (not _is_number(shininess) or not 0.0 <= float(shininess) < 1e6):
            raise InputError(f"material '{name}' shininess must be a Phong exponent in [0, 1e6) or None "
                             f"(a mirror), got {shininess!r}")
        self.shininess = None if shininess is None else float(shininess)
        # Constant sides can be judged now; spectra wait for a grid in bucket_optics().
        for side, fields in _SIDES:
            vals = [self._values[f] for f in fields]
            if not any(isinstance(v, Spectrum) for v in vals) and sum(vals) > 1 + _TOL:
                used = [(f, v) for f, v in zip(fields, vals) if v != 0]
                raise InputError(f"material '{name}' {side} side: {' + '.join(f for f, _ in used)} = "
                                 f"{' + '.join(f'{v:g}' for _, v in used)} = {sum(vals):g} exceeds 1 at every wavelength")
        self._optics_cache = {}

    def _checked(self, field, value):
        if isinstance(value, Spectrum):
            return value
        if not _is_number(value):
            raise InputError(f"material '{self._name}' {field} must be a number in [0, 1] or a "
                             f"Spectrum, got {type(value).__name__} {value!r}")
        value = float(value)
        if not (np.isfinite(value) and 0.0 <= value <= 1.0):
            raise InputError(f"material '{self._name}' {field} = {value!r} is not within [0, 1]")
        return value

    name = property(lambda self: self._name)
    reflectance = property(lambda self: self._values["reflectance"])
    transmittance = property(lambda self: self._values["transmittance"])
    reflectance_back = property(lambda self: self._values["reflectance_back"])
    transmittance_back = property(lambda self: self._values["transmittance_back"])
    specular = property(lambda self: self._values["specular"])
    direct_transmittance = property(lambda self: self._values["direct_transmittance"])

    def bucket_events(self, grid):
        """(n_buckets, 2 sides, 4 events) float64: per side (front, back) the fractions of the
        incident flux going to diffuse reflection, specular reflection, diffuse transmission and
        direct transmission (:data:`EVENTS` order), bucket means, checked as bucket_optics."""
        grid = SpectralGrid.coerce(grid)
        cached = self._optics_cache.get(grid)
        if cached is None:
            sides = []
            edges = grid.edges_nm
            for side, fields in _SIDES:
                vals = [self._values[f] for f in fields]
                wl = self._sample_points(grid, *vals)
                self._check(side, fields, [self._at(v, wl) for v in vals], lambda i, wl=wl: f"at {wl[i]:g} nm")
                # A piecewise-linear function peaks at a node, so the raw check already bounds the
                # means; the bucket check stays as the guard on what the tracer actually uses.
                means = [grid.bucket_means(v) for v in vals]
                self._check(side, fields, means, lambda i: f"in the bucket {edges[i]:g}-{edges[i + 1]:g} nm (mean)")
                sides.append(np.column_stack(means))
            cached = np.clip(np.stack(sides, axis=1), 0.0, 1.0)
            cached.flags.writeable = False
            self._optics_cache[grid] = cached
        return cached.copy()

    def shader_params(self) -> tuple:
        """(kind, shininess (-1: mirror), refractive index, haze) as shaders/surface.glsl reads them."""
        return (self.kind, -1.0 if self.shininess is None else self.shininess, 1.0, 0.0)

    def bucket_optics(self, grid):
        """Bucket-mean optics on ``grid``: (n_buckets, 4) float64, columns R_front, T_front,
        R_back, T_back (unitless): total reflectance (diffuse + specular) and transmittance
        (diffuse + direct). Checked both at the raw points (grid edges and every sample
        wavelength of the side's spectra inside the grid, evaluated exactly) and per bucket, so
        a narrow spike with a sum above 1 that bucket averaging would hide is still reported at
        its wavelength (the worst point is named). Values within 1e-9 of [0, 1] are clipped into it.
        """
        e = self.bucket_events(grid)
        return np.column_stack([e[:, 0, 0] + e[:, 0, 1], e[:, 0, 2] + e[:, 0, 3],
                                e[:, 1, 0] + e[:, 1, 1], e[:, 1, 2] + e[:, 1, 3]])

    @staticmethod
    def _sample_points(grid, *values):
        lo, hi = grid.start_nm, grid.end_nm
        points = [grid.edges_nm]
        for v in values:
            if isinstance(v, Spectrum):
                w = v.wavelengths_nm
                points.append(w[(w >= lo) & (w <= hi)])
        return np.unique(np.concatenate(points))

    @staticmethod
    def _at(value, wl_nm):
        return value(wl_nm) if isinstance(value, Spectrum) else np.full(wl_nm.shape, value)

    def _check(self, side, fields, values, where):
        """InputError naming material, side, field and place of the worst violation."""
        for field, v in zip(fields, values):
            excess = np.where(np.isfinite(v), np.maximum(-v, v - 1.0), np.inf)
            i = int(np.argmax(excess))
            if excess[i] > _TOL:
                raise InputError(f"material '{self._name}' {side} side: {field} = {v[i]:.6g} "
                                 f"{where(i)} is not within [0, 1]")
        total = np.sum(values, axis=0)
        i = int(np.argmax(total))
        if total[i] > 1 + _TOL:
            used = [(f, v[i]) for f, v in zip(fields, values) if np.any(v != 0)]
            raise InputError(f"material '{self._name}' {side} side: {' + '.join(f for f, _ in used)} = "
                             f"{' + '.join(f'{x:.6g}' for _, x in used)} = {total[i]:.6g} {where(i)} exceeds 1")

    def is_grey(self, grid):
        """True when every event fraction of :meth:`bucket_events` is constant over the buckets."""
        events = self.bucket_events(grid)
        return bool(np.all(np.ptp(events, axis=0) <= 1e-12))

    def has_transmission(self, grid):
        """True when either side transmits in any bucket of ``grid``."""
        return bool(np.any(self.bucket_optics(grid)[:, [1, 3]] > 0.0))

    def __repr__(self):
        v = self._values
        parts = [repr(self._name), f"reflectance={v['reflectance']!r}",
                 f"transmittance={v['transmittance']!r}"]
        for front in EVENTS[1::2]:
            if v[front] != 0.0:
                parts.append(f"{front}={v[front]!r}")
        for front in EVENTS:
            back = f"{front}_back"
            if v[back] is not v[front] and v[back] != v[front]:  # Spectrum compares by identity
                parts.append(f"{back}={v[back]!r}")
        if self.shininess is not None:
            parts.append(f"shininess={self.shininess:g}")
        return f"Material({', '.join(parts)})"
