"""A luminaire from photometry (IES / EULUMDAT): measured light distribution × SPD × output.

The luminaire's frame is the photometric one (CIE 121-1996, type C): γ = 0 points straight down
(local −z, nadir), the C = 0 half-plane contains local +x and C = 90 local +y, so direction(C, γ)
= (sin γ cos C, sin γ sin C, −cos γ). With the default orientation the luminaire hangs as in a
room: local axes = world axes. ``orientation`` (3×3 rotation matrix whose columns are the local
x, y, z axes in world coordinates, e.g. a Blender light's ``matrix_world.to_3x3()``) turns it.

Photons leave from the file's luminous opening when it is flat (a rectangle: length along
local x, the C0-C180 axis, width along local y, as LM-63-2002 and EULUMDAT define them; a
circle or ellipse), uniformly over it, each with the table's direction law (the far-field
distribution applies to every point of the opening); other opening shapes, and ``opening=False``,
emit from the point ``position``, the opening's centre.

Radiant intensity follows the candela table's shape, I(C, γ) = P · cd(C, γ) / ∫ cd dω, with the
bilinear candela model of :class:`~greenflux.core.light.direction_table.DirectionTable`. Without an
output argument the lamp emits the table's own luminous flux (∫ cd dω of the bilinear model), so
the file's absolute candela are what it delivers; otherwise see :mod:`greenflux.core.light.lamp_output`.
"""

from __future__ import annotations

import numpy as np

from .direction_table import DirectionTable
from ..errors import InputError
from .lamp_output import luminous_efficacy_lm_w, radiant_power_w
from .lamps import PHOTOMETRIC, Lamp, _vector
from ..spectra.spectrum import SpectralGrid


OPENING_POINT, OPENING_RECT, OPENING_DISC = 0, 1, 2  # shaders/lamps.glsl


def _flat_opening(photometry) -> tuple[int, float, float]:
    """(kind, length m along C0, width m along C90) of a flat luminous opening, else a point."""
    shape = getattr(photometry, "luminous_opening_shape", "point")
    width, length, _ = getattr(photometry, "luminous_opening_m", (0.0, 0.0, 0.0))
    if shape == "rectangle" and width > 0 and length > 0:
        return OPENING_RECT, float(length), float(width)
    if shape in ("circle", "ellipse") and width > 0 and length > 0:
        return OPENING_DISC, float(length), float(width)
    return OPENING_POINT, 0.0, 0.0


def rotation_matrix(value, lamp: str) -> np.ndarray:
    """A checked proper rotation (orthonormal to 1e-6, determinant +1)."""
    m = np.eye(3) if value is None else np.asarray(value, dtype=np.float64)
    if m.shape != (3, 3) or not np.all(np.isfinite(m)):
        raise InputError(f"lamp {lamp!r}: orientation must be a 3×3 rotation matrix, got shape {m.shape}")
    if np.max(np.abs(m.T @ m - np.eye(3))) > 1e-6 or np.linalg.det(m) < 0.0:
        raise InputError(f"lamp {lamp!r}: orientation must be a rotation (orthonormal, determinant +1); "
                         "remove any scale from the matrix")
    return m


class PhotometricLamp(Lamp):
    """Point-like luminaire with a measured intensity distribution.

    ``photometry``: a :class:`greenflux.core.light.photometry.Photometry` (from ``gf.read_photometry``)
    or anything with ``c_angles_deg`` (0..360), ``gamma_angles_deg`` and ``candela_table``.
    Output: at most one of ``power`` (W), ``luminous_flux_lm``, ``ppf_umol_s``, ``electrical_w``
    with ``efficacy_umol_j``, ``photon_flux_umol_s``; none means the table's own flux.
    """

    kind = PHOTOMETRIC

    def __init__(self, photometry, position, orientation=None, *, spectrum=None, power=None,
                 luminous_flux_lm=None, ppf_umol_s=None, electrical_w=None, efficacy_umol_j=None,
                 photon_flux_umol_s=None, name=None, opening=True):
        name = name or getattr(photometry, "name", None) or "luminaire"
        super().__init__(spectrum=spectrum, name=name)
        self._check_spectrum()
        self.photometry = photometry
        self.position = _vector(position, name, "position")
        self.orientation = rotation_matrix(orientation, name)
        try:
            c, g, cd = photometry.c_angles_deg, photometry.gamma_angles_deg, photometry.candela_table
        except AttributeError:
            raise InputError(f"lamp {name!r}: photometry must have c_angles_deg, gamma_angles_deg and "
                             f"candela_table (use gf.read_photometry), got {type(photometry).__name__}") from None
        self.table = DirectionTable(c, g, cd, label=f"lamp {name!r} photometry")
        self.opening = _flat_opening(photometry) if opening else (OPENING_POINT, 0.0, 0.0)
        self._output = {k: v for k, v in (("power", power), ("luminous_flux_lm", luminous_flux_lm),
                                          ("ppf_umol_s", ppf_umol_s), ("electrical_w", electrical_w),
                                          ("photon_flux_umol_s", photon_flux_umol_s)) if v is not None}
        if efficacy_umol_j is not None:
            self._output["efficacy_umol_j"] = efficacy_umol_j
        if not self._output:
            self._output = {"luminous_flux_lm": self.table.integral()}
        radiant_power_w(self._spd_for_checks(), name, **self._output)  # fail now, not at trace time

    def _spd_for_checks(self):
        return self._spd(SpectralGrid())

    def __repr__(self):
        return f"PhotometricLamp({self.name!r}, {self._output})"

    @property
    def output(self) -> dict:
        """The stated output, as given (or the table's luminous flux)."""
        return dict(self._output)

    def total_power_w(self, grid, scene_bounds=None) -> float:
        return radiant_power_w(self._spd(grid), self.name, **self._output)

    def luminous_flux_lm(self, grid) -> float:
        """Luminous flux of what the lamp emits over its SPD, lm."""
        spd = self._spd(grid)
        return self.total_power_w(grid) * luminous_efficacy_lm_w(spd)

    def intensity_w_sr(self, c_deg, gamma_deg, grid) -> np.ndarray:
        """Radiant intensity (W/sr, whole SPD) at (C, γ) in the luminaire frame."""
        return self.total_power_w(grid) * self.table.value(c_deg, gamma_deg) / self.table.integral()

    def local_to_world(self, local_dirs) -> np.ndarray:
        return np.asarray(local_dirs) @ self.orientation.T

    def direction_table(self, scene_bounds):
        return self.table

    def half_extents(self, scene_bounds):
        """(half length along local x, half width along local y, opening kind) for the shader."""
        kind, length, width = self.opening
        return np.array([0.5 * length, 0.5 * width, float(kind)])

    def emitter(self, scene_bounds):
        x, y, z = self.orientation.T  # columns: local axes in world
        return PHOTOMETRIC, self.position, -z, x, y, (0.0, 0.0)
