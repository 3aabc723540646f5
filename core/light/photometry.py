"""Photometry: a luminaire's absolute luminous intensity (cd) over the whole sphere of directions.

Both file formats (IES LM-63, :mod:`.ies`; EULUMDAT, :mod:`.eulumdat`) produce one
:class:`Photometry`: a type C table (CIE 121-1996; IES LM-75 coordinate systems) over the full sphere.

Direction convention, in the luminaire's frame (z up):

    direction(C, γ) = (sin γ cos C, sin γ sin C, −cos γ)

γ = 0 points straight down (−z, nadir), γ = 180 straight up; the C = 0 half-plane contains +x,
C = 90 contains +y (C counter-clockwise seen from above, as LM-63 and CIE 121 type C).

The table is stored after symmetry expansion: ``c_angles_deg`` ascending over exactly [0, 360]
(the C = 360 row equals C = 0), ``gamma_angles_deg`` ascending over exactly [0, 180] (a file that
covers 0-90 or 90-180 only is padded with zero rows), ``candela_table[i, j]`` the luminaire's
absolute intensity in cd at (C_i, γ_j) with every multiplier applied. Between nodes the intensity
is bilinear in (C, γ), the interpolation photometric software applies between measured angles
(CIE 121-1996) and the model :mod:`.direction_table` samples on the GPU.

Luminous flux is the zonal sum Φ = Σ_ij I_ij ΔΩ_ij (the zonal-lumen method of the IES Lighting
Handbook and CIE 121-1996), with ΔΩ_ij the solid-angle weights that make the sum the exact
integral ∫∫ I(C, γ) sin γ dγ dC of the bilinear model: ΔC-trapezoid weights in C times

    w_j = (sin γ_j − sin γ_j−1)/(γ_j − γ_j−1) − (sin γ_j+1 − sin γ_j)/(γ_j+1 − γ_j)

in γ (one-sided at 0 and 180, where w = cos γ_0 − … and … − cos γ_n). For a constant intensity
I0 this is exactly 4π I0, and a zone [γ1, γ2] of constant intensity I over the C range ΔC
contributes I ΔC (cos γ1 − cos γ2): the classical zonal constant (2π (cos γ1 − cos γ2) for a whole
cone) times I.
"""

from __future__ import annotations

import types
from collections import namedtuple
from pathlib import Path

import numpy as np

from ..errors import InputError

EDGE_STEP_DEG = 0.1  # where a zero row is put past a measured edge of the γ range, degrees

LampSet = namedtuple("LampSet", "number_of_lamps lamp_type total_flux_lm colour_temperature "
                                "colour_rendering power_w")
LampSet.__doc__ = ("One lamp set of a photometric file: count (negative in EULUMDAT for absolute "
                   "photometry), type text, total flux (lm), colour temperature and CRI texts, power (W).")

MeasuredGrid = namedtuple("MeasuredGrid", "system horizontal_angles_deg vertical_angles_deg candela")
MeasuredGrid.__doc__ = ("The file's own grid before expansion or resampling: ``system`` 'C' or 'B', "
                        "angles in degrees, ``candela[h, v]`` absolute cd (multipliers applied).")


class PhotometryFileError(InputError):
    """A photometric file is malformed; ``source`` names the file, ``line`` is 1-based or None."""

    def __init__(self, source, line, message):
        where = f"{source} line {line}" if line else f"{source}"
        super().__init__(f"{where}: {message}")
        self.source, self.line = source, line


def is_file(path) -> bool:
    """Whether ``path`` is a readable file's name; a name too long, or with a NUL, is none."""
    try:
        return Path(path).is_file()
    except (OSError, ValueError):
        return False


def read_source(path_or_text, kind: str):
    """(label, text, folder) of a file path or of the text itself (a ``str`` with a line break).

    ``label`` names the source in errors; ``folder`` is None for text. Bytes are decoded as UTF-8
    (BOM allowed), else Latin-1, which photometric files written on Windows often are."""
    if isinstance(path_or_text, str) and ("\n" in path_or_text or "\r" in path_or_text):
        return f"{kind} text", path_or_text.lstrip("\ufeff"), None
    if not isinstance(path_or_text, (str, Path)):
        raise InputError(f"{kind}: expected a file path or the file's text, got {type(path_or_text).__name__}")
    path = Path(path_or_text)
    label = repr(str(path)) if len(str(path)) <= 300 else repr(str(path)[:300] + "...")
    if not is_file(path):
        raise PhotometryFileError(label, None, "file does not exist")
    try:
        raw = path.read_bytes()
    except OSError as exc:
        raise PhotometryFileError(label, None, f"cannot be read: {exc}") from None
    try:
        text = raw.decode("utf-8-sig")
    except UnicodeDecodeError:
        text = raw.decode("latin-1")
    return label, text, path.parent


def direction(c_deg, gamma_deg) -> np.ndarray:
    """Unit vectors (..., 3) in the luminaire frame: (sin γ cos C, sin γ sin C, −cos γ)."""
    c, g = np.broadcast_arrays(np.radians(np.asarray(c_deg, dtype=np.float64)),
                               np.radians(np.asarray(gamma_deg, dtype=np.float64)))
    return np.stack([np.sin(g) * np.cos(c), np.sin(g) * np.sin(c), -np.cos(g)], axis=-1)


def _read_only(a):
    a = np.array(a, dtype=np.float64, copy=True)
    a.flags.writeable = False
    return a


def _gamma_weights_sr(gamma_deg):
    """∫ hat_j(γ) sin γ dγ for the hat functions of the γ nodes (module docstring)."""
    g = np.radians(gamma_deg)
    slope = np.diff(np.sin(g)) / np.diff(g)  # mean of cos γ over each interval
    w = np.empty_like(g)
    w[0] = np.cos(g[0]) - slope[0]
    w[-1] = slope[-1] - np.cos(g[-1])
    w[1:-1] = slope[:-1] - slope[1:]
    return w


def _c_weights_rad(c_deg):
    c = np.radians(c_deg)
    w = np.zeros_like(c)
    w[:-1] += 0.5 * np.diff(c)
    w[1:] += 0.5 * np.diff(c)
    return w


def zonal_flux_lm(c_deg, gamma_deg, candela) -> float:
    """Φ = Σ_ij I_ij ΔΩ_ij (lm): the exact integral of the bilinear model (module docstring)."""
    with np.errstate(over="ignore", invalid="ignore"):  # an overflow gives inf, which callers refuse
        return float(_c_weights_rad(c_deg) @ np.asarray(candela) @ _gamma_weights_sr(gamma_deg))


def _lerp_rows(angles, rows, x):
    """Rows linearly interpolated at ``x`` (within [angles[0], angles[-1]])."""
    if len(angles) == 1:
        return np.repeat(rows[:1], len(x), axis=0)
    i = np.clip(np.searchsorted(angles, x, side="right") - 1, 0, len(angles) - 2)
    t = np.clip((x - angles[i]) / (angles[i + 1] - angles[i]), 0.0, 1.0)[:, None]
    return (1.0 - t) * rows[i] + t * rows[i + 1]


def bilinear(x_axis, y_axis, table, x, y):
    """table[i, j] at (x_axis[i], y_axis[j]) interpolated bilinearly at (x, y), which the caller
    keeps within the axes' ranges (values outside are clamped to the edge cells)."""
    i = np.clip(np.searchsorted(x_axis, x, side="right") - 1, 0, x_axis.size - 2)
    j = np.clip(np.searchsorted(y_axis, y, side="right") - 1, 0, y_axis.size - 2)
    u = np.clip((x - x_axis[i]) / (x_axis[i + 1] - x_axis[i]), 0.0, 1.0)
    v = np.clip((y - y_axis[j]) / (y_axis[j + 1] - y_axis[j]), 0.0, 1.0)
    return ((1 - u) * ((1 - v) * table[i, j] + v * table[i, j + 1])
            + u * ((1 - v) * table[i + 1, j] + v * table[i + 1, j + 1]))


def c_symmetry(c_deg) -> str:
    """Which symmetry a list of C angles implies (LM-63 horizontal angles; EULUMDAT Isym):
    'rotational' (one angle, 0), 'quadrant' (0-90), 'bilateral' (0-180), 'none' (0 to more than
    180, up to 360), 'c90-c270' (90-270). ValueError saying what is allowed otherwise."""
    first, last = float(c_deg[0]), float(c_deg[-1])
    if len(c_deg) == 1:
        if first == 0.0:
            return "rotational"
    elif first == 0.0 and last in (90.0, 180.0):
        return "quadrant" if last == 90.0 else "bilateral"
    elif first == 0.0 and 180.0 < last <= 360.0:
        return "none"
    elif first == 90.0 and last == 270.0:
        return "c90-c270"
    raise ValueError("expected horizontal angles 0 (one angle), 0-90, 0-180, 0-360 or 90-270, "
                     f"found {len(c_deg)} angle(s) from {first:g} to {last:g}")


def _fold_c(c, symmetry):
    """Map full-circle C (0..360) into the stored range of ``symmetry``."""
    if symmetry == "rotational":
        return np.zeros_like(c)
    if symmetry in ("quadrant", "bilateral"):
        c = np.where(c > 180.0, 360.0 - c, c)
        return np.where(c > 90.0, 180.0 - c, c) if symmetry == "quadrant" else c
    if symmetry == "c90-c270":  # mirror in the C90-C270 plane: I(C) = I(180 - C)
        return np.where(c < 90.0, 180.0 - c, np.where(c > 270.0, 540.0 - c, c))
    return c


def expand_c(c_deg, table):
    """(c_full, table_full) over 0..360 from stored planes with the symmetry they imply.

    Every image of a stored plane becomes a plane; C = 0 and 360 are always present (360 a copy
    of 0); a plane missing between stored ones is interpolated linearly in C, as the model is."""
    a, t = np.asarray(c_deg, dtype=np.float64), np.asarray(table, dtype=np.float64)
    sym = c_symmetry(a)
    if sym == "none" and a[-1] < 360.0:
        a, t = np.append(a, 360.0), np.vstack([t, t[:1]])
    images = {"rotational": [a], "quadrant": [a, 180.0 - a, 180.0 + a, 360.0 - a],
              "bilateral": [a, 360.0 - a], "none": [a], "c90-c270": [a, (180.0 - a) % 360.0]}[sym]
    full = np.unique(np.round(np.concatenate(images + [np.array([0.0, 360.0])]), 9))
    full = full[(full >= 0.0) & (full <= 360.0)]
    rows = _lerp_rows(a, t, _fold_c(full, sym))
    rows[-1] = rows[0]
    return full, rows


def pad_gamma(gamma_deg, table):
    """(gamma_full, table_full) over 0..180: a 0-90 or 90-180 range gets zero rows EDGE_STEP_DEG
    (or one measured step, if smaller) past the measured end and at the far pole: no light where
    the file says none goes, and the bilinear ramp from the edge value down to zero adds at most
    0.09 % to the flux of a uniform hemisphere (0.05° of extra zone at the horizon)."""
    g, t = np.asarray(gamma_deg, dtype=np.float64), np.asarray(table, dtype=np.float64)
    first, last = g[0], g[-1]
    if (first, last) not in ((0.0, 90.0), (0.0, 180.0), (90.0, 180.0)):
        raise ValueError("expected vertical angles 0-90, 0-180 or 90-180, "
                         f"found {len(g)} angle(s) from {first:g} to {last:g}")
    if last == 90.0:
        extra = np.unique(np.minimum([90.0 + min(g[-1] - g[-2], EDGE_STEP_DEG), 180.0], 180.0))
        return np.concatenate([g, extra]), np.hstack([t, np.zeros((len(t), len(extra)))])
    if first == 90.0:
        extra = np.unique(np.maximum([0.0, 90.0 - min(g[1] - g[0], EDGE_STEP_DEG)], 0.0))
        return np.concatenate([extra, g]), np.hstack([np.zeros((len(t), len(extra))), t])
    return g, t


class Photometry:
    """Absolute intensity of a luminaire over the sphere (type C, module docstring).

    Built by the file readers or :meth:`from_table`. Attributes: ``c_angles_deg`` (n_c,),
    ``gamma_angles_deg`` (n_gamma,), ``candela_table`` (n_c, n_gamma) cd, all read-only;
    ``name``; ``format`` ('IES LM-63-2002', 'EULUMDAT', 'table', ...); ``source_path`` (str or
    None); ``keywords`` (read-only mapping of IES keywords without brackets, e.g. 'TEST',
    'MANUFAC'; EULUMDAT header texts under the same names); ``stated_lamp_flux_lm``
    and ``stated_luminaire_flux_lm`` (what the file states, lm, or None; see the readers);
    ``luminous_opening_m`` (width, length, height, m, non-negative) with ``luminous_opening_shape``;
    ``luminaire_size_m`` (EULUMDAT) or None; ``input_power_w`` or None; ``lamp_sets`` (tuple of
    :class:`LampSet`); ``measured`` (:class:`MeasuredGrid` or None); ``file_fields`` (other fields).
    """

    def __init__(self, c_angles_deg, gamma_angles_deg, candela_table, *, name="photometry", format="table",
                 source_path=None, keywords=None, stated_lamp_flux_lm=None, stated_luminaire_flux_lm=None,
                 luminous_opening_m=(0.0, 0.0, 0.0), luminous_opening_shape="point", luminaire_size_m=None,
                 input_power_w=None, lamp_sets=(), measured=None, file_fields=None):
        label = f"photometry {name!r}"
        try:
            c, g, cd = (np.asarray(x, dtype=np.float64) for x in (c_angles_deg, gamma_angles_deg, candela_table))
        except (TypeError, ValueError) as exc:
            raise InputError(f"{label}: angles and candela must be numbers ({exc})") from None
        if c.ndim != 1 or g.ndim != 1 or c.size < 2 or g.size < 2:
            raise InputError(f"{label}: needs 1-D C and γ angle lists of at least 2 angles each, "
                             f"got shapes {c.shape} and {g.shape}")
        if cd.shape != (c.size, g.size):
            raise InputError(f"{label}: candela_table must have shape {(c.size, g.size)}, got {cd.shape}")
        for what, a, lo, hi in (("C", c, 0.0, 360.0), ("γ", g, 0.0, 180.0)):
            if not np.all(np.isfinite(a)) or np.any(np.diff(a) <= 0.0):
                raise InputError(f"{label}: {what} angles must be finite and strictly ascending")
            if a[0] != lo or a[-1] != hi:
                raise InputError(f"{label}: {what} angles must run from {lo:g} to {hi:g} degrees, "
                                 f"got {a[0]:g}..{a[-1]:g}")
        bad = np.argwhere(~np.isfinite(cd) | (cd < 0.0))
        if bad.size:
            i, j = bad[0]
            raise InputError(f"{label}: candela at C={c[i]:g}, γ={g[j]:g} is {float(cd[i, j])!r}; "
                             "candela must be finite and >= 0")
        if not np.array_equal(cd[0], cd[-1]):
            raise InputError(f"{label}: the C=360 row must equal the C=0 row (the same half-plane)")
        flux = zonal_flux_lm(c, g, cd)
        if not np.isfinite(flux):
            raise InputError(f"{label}: candela values are too large (luminous flux overflows)")
        self.c_angles_deg, self.gamma_angles_deg, self.candela_table = _read_only(c), _read_only(g), _read_only(cd)
        self._flux = flux
        self.name, self.format = str(name), str(format)
        self.source_path = None if source_path is None else str(source_path)
        self.keywords = types.MappingProxyType(dict(keywords or {}))
        self.stated_lamp_flux_lm = stated_lamp_flux_lm
        self.stated_luminaire_flux_lm = stated_luminaire_flux_lm
        self.luminous_opening_m = tuple(float(x) for x in luminous_opening_m)
        self.luminous_opening_shape = str(luminous_opening_shape)
        self.luminaire_size_m = None if luminaire_size_m is None else tuple(float(x) for x in luminaire_size_m)
        self.input_power_w = input_power_w
        self.lamp_sets = tuple(lamp_sets)
        self.measured = measured
        self.file_fields = types.MappingProxyType(dict(file_fields or {}))

    @classmethod
    def from_table(cls, c_angles_deg, gamma_angles_deg, candela, name="table", **metadata):
        """Photometry from a type C table ``candela[i, j]`` (cd) at (C_i, γ_j), degrees.

        The C angles may be any range a photometric file may hold (one angle 0, 0-90, 0-180, 0 to
        >180..360, 90-270; expanded by symmetry, the C = 360 row copied from C = 0) and γ 0-90,
        0-180 or 90-180 (padded with zeros, :func:`pad_gamma`).
        ``metadata``: the other constructor fields (``stated_lamp_flux_lm``, ``keywords``, ...)."""
        label = f"photometry {name!r}"
        try:
            c, g, cd = (np.asarray(x, dtype=np.float64) for x in (c_angles_deg, gamma_angles_deg, candela))
        except (TypeError, ValueError) as exc:
            raise InputError(f"{label}: angles and candela must be numbers ({exc})") from None
        if c.ndim != 1 or g.ndim != 1 or c.size < 1 or g.size < 2 or cd.shape != (c.size, g.size):
            raise InputError(f"{label}: needs 1-D angle lists (at least 1 C and 2 γ angles) and candela of "
                             f"shape (n_c, n_gamma); got shapes {c.shape}, {g.shape} and {cd.shape}")
        for what, a in (("C", c), ("γ", g)):
            if not np.all(np.isfinite(a)) or np.any(np.diff(a) <= 0.0):
                raise InputError(f"{label}: {what} angles must be finite and strictly ascending")
        if not np.all(np.isfinite(cd)) or np.any(cd < 0.0):
            raise InputError(f"{label}: candela must be finite and >= 0")
        try:
            c, cd = expand_c(c, cd)
            g, cd = pad_gamma(g, cd)
        except ValueError as exc:
            raise InputError(f"{label}: {exc}") from None
        return cls(c, g, cd, name=name, **metadata)

    def __getstate__(self):
        # Read-only mappings do not pickle (a scene is shipped to Dask workers): plain dicts travel.
        return {**self.__dict__, "keywords": dict(self.keywords), "file_fields": dict(self.file_fields)}

    def __setstate__(self, state):
        self.__dict__.update(state)
        self.keywords = types.MappingProxyType(state["keywords"])
        self.file_fields = types.MappingProxyType(state["file_fields"])
        for name in ("c_angles_deg", "gamma_angles_deg", "candela_table"):  # read-only again
            setattr(self, name, _read_only(state[name]))

    @property
    def luminous_flux_lm(self) -> float:
        """Luminous flux of the table, lm: zonal integration (module docstring)."""
        return self._flux

    direction = staticmethod(direction)

    def candela(self, c_deg, gamma_deg) -> np.ndarray:
        """Intensity (cd), bilinear in (C, γ) between table nodes; C modulo 360, γ in [0, 180]."""
        c, g = np.broadcast_arrays(np.asarray(c_deg, dtype=np.float64), np.asarray(gamma_deg, dtype=np.float64))
        if not (np.all(np.isfinite(c)) and np.all(np.isfinite(g))) or np.any((g < 0.0) | (g > 180.0)):
            raise InputError(f"photometry {self.name!r}: C must be finite and γ within 0..180 degrees")
        return bilinear(self.c_angles_deg, self.gamma_angles_deg, self.candela_table, np.mod(c, 360.0), g)

    def __repr__(self):
        return (f"Photometry({self.name!r}, {self.format}, {self.c_angles_deg.size}×{self.gamma_angles_deg.size}, "
                f"{self._flux:.6g} lm)")
