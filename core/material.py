"""Surface materials: Lambertian reflection and diffuse transmission, per side, per bucket.

The front side is the one the triangle normal points to. Reflectance R and transmittance T are
hemispherical fractions of the incident radiant flux (reflectance and transmittance as
defined in the CIE International Lighting Vocabulary, CIE S 017); absorptance is 1 - R - T,
so R + T <= 1 on each side at every wavelength.
"""

import numpy as np

from .errors import InputError
from .spectrum import SpectralGrid, Spectrum, _is_number

_TOL = 1e-9  # slack for rounding in R, T in [0, 1] and R + T <= 1
_SIDES = (("front", "reflectance", "transmittance"),
          ("back", "reflectance_back", "transmittance_back"))


class Material:
    """Lambertian reflector + diffuse transmitter; front (side the triangle normal points to) and
    back may differ. Values are floats in [0, 1] or :class:`Spectrum` objects (unitless).

    A back value of None is the same as the front value. A Spectrum that does not cover the
    trace's grid is zero outside its defined range (it absorbs there), as everywhere in GreenFlux.
    """

    __slots__ = ("_name", "_values", "_optics_cache")

    def __init__(self, name, reflectance=0.5, transmittance=0.0,
                 reflectance_back=None, transmittance_back=None):
        if not isinstance(name, str) or not name:
            raise InputError(f"material name must be a non-empty string, got {name!r}")
        self._name = name
        given = {"reflectance": reflectance, "transmittance": transmittance,
                 "reflectance_back": reflectance if reflectance_back is None else reflectance_back,
                 "transmittance_back": (transmittance if transmittance_back is None
                                        else transmittance_back)}
        self._values = {field: self._checked(field, v) for field, v in given.items()}
        # Constant sides can be judged now; spectra wait for a grid in bucket_optics().
        for side, rf, tf in _SIDES:
            r, t = self._values[rf], self._values[tf]
            if not isinstance(r, Spectrum) and not isinstance(t, Spectrum) and r + t > 1 + _TOL:
                raise InputError(f"material '{name}' {side} side: {rf} + {tf} = {r:g} + {t:g} "
                                 f"= {r + t:g} exceeds 1 at every wavelength")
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

    def bucket_optics(self, grid):
        """Bucket-mean optics on ``grid``: (n_buckets, 4) float64, columns R_front, T_front,
        R_back, T_back (unitless).

        Checked both at the raw points (grid edges and every sample wavelength of the side's
        spectra inside the grid, evaluated exactly) and per bucket, so a narrow spike with
        R + T > 1 that bucket averaging would hide is still reported at its wavelength (the
        worst point is named).
        Values within 1e-9 of [0, 1] are clipped into it.
        """
        grid = SpectralGrid.coerce(grid)
        cached = self._optics_cache.get(grid)
        if cached is None:
            columns = []
            for side, rf, tf in _SIDES:
                r, t = self._values[rf], self._values[tf]
                wl = self._sample_points(grid, r, t)
                self._check(side, rf, tf, self._at(r, wl), self._at(t, wl),
                            lambda i, wl=wl: f"at {wl[i]:g} nm")
                # A piecewise-linear function peaks at a node, so the raw check already bounds the
                # means; the bucket check stays as the guard on what the tracer actually uses.
                rb, tb, edges = grid.bucket_means(r), grid.bucket_means(t), grid.edges_nm
                self._check(side, rf, tf, rb, tb,
                            lambda i: f"in the bucket {edges[i]:g}-{edges[i + 1]:g} nm (mean)")
                columns += [rb, tb]
            cached = np.clip(np.column_stack(columns), 0.0, 1.0)
            cached.flags.writeable = False
            self._optics_cache[grid] = cached
        return cached.copy()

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

    def _check(self, side, rf, tf, r, t, where):
        """InputError naming material, side, field and place of the worst violation."""
        for field, v in ((rf, r), (tf, t)):
            excess = np.where(np.isfinite(v), np.maximum(-v, v - 1.0), np.inf)
            i = int(np.argmax(excess))
            if excess[i] > _TOL:
                raise InputError(f"material '{self._name}' {side} side: {field} = {v[i]:.6g} "
                                 f"{where(i)} is not within [0, 1]")
        i = int(np.argmax(r + t))
        if r[i] + t[i] > 1 + _TOL:
            raise InputError(f"material '{self._name}' {side} side: {rf} + {tf} = {r[i]:.6g} + "
                             f"{t[i]:.6g} = {r[i] + t[i]:.6g} {where(i)} exceeds 1")

    def is_grey(self, grid):
        """True when all four columns of :meth:`bucket_optics` are constant over the buckets."""
        optics = self.bucket_optics(grid)
        return bool(np.all(np.ptp(optics, axis=0) <= 1e-12))

    def has_transmission(self, grid):
        """True when either side transmits in any bucket of ``grid``."""
        return bool(np.any(self.bucket_optics(grid)[:, [1, 3]] > 0.0))

    def __repr__(self):
        v = self._values
        parts = [repr(self._name), f"reflectance={v['reflectance']!r}",
                 f"transmittance={v['transmittance']!r}"]
        for back, front in (("reflectance_back", "reflectance"),
                            ("transmittance_back", "transmittance")):
            if v[back] != v[front]:  # Spectrum compares by identity
                parts.append(f"{back}={v[back]!r}")
        return f"Material({', '.join(parts)})"
