"""PROSPECT-D: hemispherical reflectance and transmittance of a plant leaf, 400-2500 nm.

The leaf is a pile of N elementary layers (Jacquemoud & Baret 1990, Remote Sens. Environ.
34:75-91; N need not be whole). One layer is a plate of absorbing material, refractive index n,
between two plane interfaces (Allen et al. 1969, J. Opt. Soc. Am. 59:1376-1379); its absorption
coefficient is k = sum_i C_i K_i / N over the leaf constituents, and the transmissivity of its
inside for isotropic light is tau = (1 - k) exp(-k) + k^2 E1(k), E1 the exponential integral.
Light enters the top interface within a solid angle of half-angle alpha (40 degrees by default),
and the others isotropically (alpha = 90 degrees); the mean transmissivity of an interface over
such a cone is Stern's (1964, Appl. Opt. 3:111-113) closed form. The N - 1 layers below the top
one combine by Stokes' (1862) pile-of-plates equations.

PROSPECT-D adds anthocyanins and recalibrates the specific absorption coefficients (Féret,
Gitelson, Noble & Jacquemoud 2017, Remote Sens. Environ. 193:204-215); those coefficients are
read from ``presets/leaves/prospect_d_coefficients.csv`` (provenance in its header).

Below 400 nm PROSPECT-D has no data. ``extend_below_400_nm=True`` extends the result down to
300 nm by holding the optical constants (n and every K_i) at their 400 nm values, which holds R
and T at their 400 nm values. This is an assumption, not a calibrated model: UV-absorbing
compounds absent from PROSPECT-D (flavonoids and other phenolics in the epidermis) make real
leaves absorb more below 400 nm, so the extension overstates UV transmittance (typically near
zero in measured leaves); its UV reflectance, ~0.04-0.05 for green leaves, is the 400 nm value,
mostly surface reflection. It is there so that GreenFlux's default 300-800 nm traces do not see a
black leaf below 400 nm (a Spectrum is zero outside its range).
"""

from __future__ import annotations

from dataclasses import dataclass, fields
from functools import lru_cache
from pathlib import Path

import numpy as np

from ..errors import InputError
from .material import Material
from ..plant.par import PAR_NM
from ..spectra.spectrum import Spectrum, _is_number

COEFFICIENTS_CSV = Path(__file__).resolve().parents[2] / "presets" / "leaves" / \
    "prospect_d_coefficients.csv"
COEFFICIENT_COLUMNS = ("wavelength_nm", "refractive_index", "k_cab_cm2_per_ug",
                       "k_car_cm2_per_ug", "k_anth_cm2_per_ug", "k_brown_per_unit",
                       "k_cw_per_cm", "k_cm_cm2_per_g")
WAVELENGTHS_NM = (400, 2500)
UV_EXTENSION_START_NM = 300
DEFAULT_ALPHA_DEG = 40.0

# Accepted ranges (low, high, unit), wider than measured leaves so that stressed, succulent or
# senescent leaves fit: LOPEX'93 fresh leaves span N 1-3, Cab 0-100 ug/cm2, Cw 0.004-0.04 g/cm2
# and Cm 0.0019-0.0165 g/cm2 (as listed in the header of the authors' prospect_DB.f90).
PARAMETER_RANGES = {
    "n": (1.0, 4.0, ""),
    "cab": (0.0, 150.0, " ug/cm2"),
    "car": (0.0, 50.0, " ug/cm2"),
    "anth": (0.0, 50.0, " ug/cm2"),
    "cbrown": (0.0, 5.0, " (arbitrary units)"),
    "cw": (0.0, 0.1, " g/cm2"),
    "cm": (0.0, 0.05, " g/cm2"),
}


@dataclass(frozen=True)
class ProspectParameters:
    """PROSPECT-D leaf traits: ``n`` leaf structure parameter (1, number of layers), ``cab``
    chlorophyll a+b, ``car`` carotenoids, ``anth`` anthocyanins (ug/cm2), ``cbrown`` brown
    pigments (arbitrary units), ``cw`` equivalent water thickness (g/cm2 = cm), ``cm`` dry
    matter per area (g/cm2). Each is checked against :data:`PARAMETER_RANGES`."""

    n: float = 1.5
    cab: float = 40.0
    car: float = 8.0
    anth: float = 0.0
    cbrown: float = 0.0
    cw: float = 0.01
    cm: float = 0.009

    def __post_init__(self):
        for field in fields(self):
            value = getattr(self, field.name)
            low, high, unit = PARAMETER_RANGES[field.name]
            if not _is_number(value) or not np.isfinite(value):
                raise InputError(f"PROSPECT-D parameter {field.name} must be a finite number, "
                                 f"got {value!r}")
            if not low <= value <= high:
                raise InputError(f"PROSPECT-D parameter {field.name} = {value:g}{unit} is "
                                 f"outside {low:g}..{high:g}{unit}")
            object.__setattr__(self, field.name, float(value))

    def as_dict(self) -> dict:
        return {f.name: getattr(self, f.name) for f in fields(self)}


def interface_transmissivity(alpha_deg, refractive_index):
    """Mean transmissivity (1) of a plane dielectric interface, from air into a medium of
    relative refractive index ``refractive_index``, for isotropic light within a cone of
    half-angle ``alpha_deg`` (0 < alpha <= 90 degrees) about the normal; closed form of Stern
    (1964), Appl. Opt. 3:111-113, as used in PROSPECT (Jacquemoud & Baret 1990, appendix)."""
    n2 = np.asarray(refractive_index, dtype=np.float64) ** 2
    sin2 = np.sin(np.radians(alpha_deg)) ** 2
    n_plus, n_minus = n2 + 1.0, n2 - 1.0
    a = 0.5 * (np.sqrt(n2) + 1.0) ** 2
    k = -0.25 * n_minus ** 2
    # At alpha = 90 the square root is zero in exact arithmetic; keep rounding from making it NaN.
    b = np.sqrt(np.maximum((sin2 - 0.5 * n_plus) ** 2 + k, 0.0)) - (sin2 - 0.5 * n_plus)
    ts = (k ** 2 / (6 * b ** 3) + k / b - b / 2) - (k ** 2 / (6 * a ** 3) + k / a - a / 2)
    tp = (-2 * n2 * (b - a) / n_plus ** 2
          - 2 * n2 * n_plus * np.log(b / a) / n_minus ** 2
          + n2 * (1 / b - 1 / a) / 2
          + 16 * n2 ** 2 * (n2 ** 2 + 1) * np.log((2 * n_plus * b - n_minus ** 2)
                                                / (2 * n_plus * a - n_minus ** 2))
          / (n_plus ** 3 * n_minus ** 2)
          + 16 * n2 ** 3 * (1 / (2 * n_plus * b - n_minus ** 2)
                            - 1 / (2 * n_plus * a - n_minus ** 2)) / n_plus ** 3)
    return (ts + tp) / (2 * sin2)


def layer_transmissivity(k):
    """Transmissivity (1) of the inside of an elementary layer for isotropic light,
    (1 - k) exp(-k) + k^2 E1(k), with k its absorption coefficient times thickness (1);
    Allen et al. (1969). 1 where k = 0."""
    from scipy.special import exp1  # on first use: enabling the Blender extension must not wait for SciPy
    k = np.asarray(k, dtype=np.float64)
    positive = k > 0.0
    safe = np.where(positive, k, 1.0)
    return np.where(positive, (1.0 - safe) * np.exp(-safe) + safe ** 2 * exp1(safe), 1.0)


def plate_model(tau, refractive_index, n_layers, alpha_deg=DEFAULT_ALPHA_DEG):
    """Leaf (reflectance, transmittance) of ``n_layers`` (>= 1) elementary layers whose inside
    transmissivity is ``tau``; top interface lit within ``alpha_deg``, the rest isotropically.
    Allen et al. (1969) for one layer, Stokes (1862) for the N - 1 below it."""
    tau = np.asarray(tau, dtype=np.float64)
    t_alpha = interface_transmissivity(alpha_deg, refractive_index)
    t12 = interface_transmissivity(90.0, refractive_index)
    t21 = t12 / np.asarray(refractive_index) ** 2  # inside out: reciprocity, n^2 t21 = t12
    r12, r21 = 1.0 - t12, 1.0 - t21
    denom = 1.0 - r21 ** 2 * tau ** 2
    top_t = t_alpha * tau * t21 / denom
    top_r = (1.0 - t_alpha) + r21 * tau * top_t
    t = t12 * tau * t21 / denom   # one layer lit isotropically
    r = r12 + r21 * tau * t
    with np.errstate(divide="ignore", invalid="ignore"):
        d = np.sqrt(np.maximum((1 + r + t) * (1 + r - t) * (1 - r + t) * (1 - r - t), 0.0))
        a = (1 + r ** 2 - t ** 2 + d) / (2 * r)
        b = (1 - r ** 2 + t ** 2 + d) / (2 * np.maximum(t, 1e-300))
        # Stokes' b**(N-1) overflows for opaque layers; its inverse x stays within [0, 1].
        x = np.exp(-(n_layers - 1.0) * np.log(b))
        r_sub = a * (1 - x ** 2) / (a ** 2 - x ** 2)
        t_sub = x * (a ** 2 - 1) / (a ** 2 - x ** 2)
        lossless = r + t >= 1.0  # Stokes' lossless pile
        t_lossless = t / (t + (1 - t) * (n_layers - 1.0))
    t_sub = np.where(lossless, t_lossless, t_sub)
    r_sub = np.where(lossless, 1.0 - t_lossless, r_sub)
    denom = 1.0 - r_sub * r
    return top_r + top_t * r_sub * t / denom, top_t * t_sub / denom


@lru_cache(maxsize=4)
def prospect_d_coefficients(path=COEFFICIENTS_CSV):
    """The PROSPECT-D optical constants from ``path``: a read-only (2101, 8) float64 array with
    the columns of :data:`COEFFICIENT_COLUMNS` (400-2500 nm, 1 nm). Read and checked once; errors
    name the file, line and column."""
    path = Path(path)
    try:
        lines = path.read_text(encoding="utf-8").splitlines()
    except (OSError, UnicodeDecodeError) as exc:
        raise InputError(f"PROSPECT-D coefficient file {str(path)!r} cannot be read: {exc}")
    where = f"PROSPECT-D coefficient file {str(path)!r}"
    body = [(i, ln) for i, ln in enumerate(lines, start=1) if ln.strip() and ln[0] != "#"]
    if not body or tuple(c.strip() for c in body[0][1].split(",")) != COEFFICIENT_COLUMNS:
        raise InputError(f"{where}: the first line after the comments must be the column names "
                         f"{','.join(COEFFICIENT_COLUMNS)}")
    rows = []
    for number, line in body[1:]:
        cells = line.split(",")
        if len(cells) != len(COEFFICIENT_COLUMNS):
            raise InputError(f"{where}, line {number}: {len(cells)} fields, expected "
                             f"{len(COEFFICIENT_COLUMNS)}")
        row = []
        for column, cell in zip(COEFFICIENT_COLUMNS, cells):
            try:
                value = float(cell)
            except ValueError:
                value = np.nan
            index = column == "refractive_index"  # Stern's formula needs n > 1
            if not (np.isfinite(value) and (value > 1.0 if index else value >= 0.0)):
                raise InputError(f"{where}, line {number}, column {column}: {cell.strip()!r} "
                                 f"is not a finite number {'> 1' if index else '>= 0'}")
            row.append(value)
        rows.append(row)
    table = np.array(rows, dtype=np.float64).reshape(-1, len(COEFFICIENT_COLUMNS))
    expected = np.arange(WAVELENGTHS_NM[0], WAVELENGTHS_NM[1] + 1, dtype=np.float64)
    if table.shape[0] != expected.size or not np.array_equal(table[:, 0], expected):
        raise InputError(f"{where}: wavelength_nm must run {WAVELENGTHS_NM[0]}..."
                         f"{WAVELENGTHS_NM[1]} nm in 1 nm steps, one row each")
    table.flags.writeable = False
    return table


def prospect_d(n=1.5, cab=40.0, car=8.0, anth=0.0, cbrown=0.0, cw=0.01, cm=0.009,
               alpha_deg=DEFAULT_ALPHA_DEG, extend_below_400_nm=False):
    """PROSPECT-D leaf optics (Féret et al. 2017) for the traits of :class:`ProspectParameters`
    (n 1; cab, car, anth ug/cm2; cbrown arbitrary units; cw, cm g/cm2), incidence within
    ``alpha_deg`` (degrees, 0 < alpha <= 90). 400-2500 nm at 1 nm, or 300-2500 nm with
    ``extend_below_400_nm`` (constant optical constants below 400 nm; see the module notes)."""
    parameters = ProspectParameters(n, cab, car, anth, cbrown, cw, cm)
    if not _is_number(alpha_deg) or not 0.0 < alpha_deg <= 90.0:
        raise InputError(f"PROSPECT-D alpha_deg must be a number in (0, 90] degrees, "
                         f"got {alpha_deg!r}")
    table = prospect_d_coefficients()
    if extend_below_400_nm:
        below = np.arange(UV_EXTENSION_START_NM, WAVELENGTHS_NM[0], dtype=np.float64)
        held = np.repeat(table[:1], below.size, axis=0)
        held[:, 0] = below
        table = np.vstack([held, table])
    p = parameters
    contents = np.array([p.cab, p.car, p.anth, p.cbrown, p.cw, p.cm])
    k = table[:, 2:] @ contents / p.n
    reflectance, transmittance = plate_model(layer_transmissivity(k), table[:, 1], p.n,
                                             float(alpha_deg))
    return LeafOptics(table[:, 0], reflectance, transmittance, parameters, float(alpha_deg),
                      bool(extend_below_400_nm))


def _read_only(a):
    a = np.array(a, dtype=np.float64)
    a.flags.writeable = False
    return a


class LeafOptics:
    """Leaf reflectance and transmittance (hemispherical, 1) at ``wavelengths`` (nm), with the
    :class:`ProspectParameters` and incidence angle they came from."""

    __slots__ = ("_wavelengths", "_reflectance", "_transmittance", "_parameters", "_alpha_deg",
                 "_extended")

    def __init__(self, wavelengths_nm, reflectance, transmittance, parameters,
                 alpha_deg=DEFAULT_ALPHA_DEG, extended_below_400_nm=False):
        self._wavelengths = _read_only(wavelengths_nm)
        self._reflectance = _read_only(reflectance)
        self._transmittance = _read_only(transmittance)
        self._parameters = parameters
        self._alpha_deg = alpha_deg
        self._extended = extended_below_400_nm

    wavelengths = property(lambda self: self._wavelengths, doc="Wavelengths, nm (1 nm step).")
    reflectance = property(lambda self: self._reflectance, doc="Reflectance R (1).")
    transmittance = property(lambda self: self._transmittance, doc="Transmittance T (1).")
    absorptance = property(lambda self: _read_only(1.0 - self._reflectance - self._transmittance),
                           doc="Absorptance 1 - R - T (1).")
    parameters = property(lambda self: self._parameters)
    alpha_deg = property(lambda self: self._alpha_deg)
    extended_below_400_nm = property(lambda self: self._extended)

    def reflectance_spectrum(self, name="PROSPECT-D leaf reflectance") -> Spectrum:
        return Spectrum(self._wavelengths, self._reflectance, name=name)

    def transmittance_spectrum(self, name="PROSPECT-D leaf transmittance") -> Spectrum:
        return Spectrum(self._wavelengths, self._transmittance, name=name)

    def mean_absorptance(self, band_nm=PAR_NM) -> float:
        """Mean absorptance over ``band_nm`` (nm, inclusive), the absorbed fraction of a flat
        spectral photon flux; over PAR (400-700 nm) by default."""
        inside = (self._wavelengths >= band_nm[0]) & (self._wavelengths <= band_nm[1])
        if not inside.any():
            raise InputError(f"band {band_nm} nm lies outside the leaf optics' "
                             f"{self._wavelengths[0]:g}-{self._wavelengths[-1]:g} nm")
        return float(np.mean(self.absorptance[inside]))

    def material(self, name="PROSPECT-D leaf", abaxial=None) -> Material:
        """A :class:`Material` with these optics on the front side (the side the normal points
        to, taken as the adaxial, upper surface) and on the back, unless ``abaxial`` (another
        LeafOptics, e.g. from parameters fitted to the lower surface) gives the back side.
        Below the first wavelength the spectra are zero: without ``extend_below_400_nm`` the
        leaf absorbs everything under 400 nm."""
        back = self if abaxial is None else abaxial
        if not isinstance(back, LeafOptics):
            raise InputError(f"abaxial must be LeafOptics, got {type(abaxial).__name__}")
        return Material(name, reflectance=self.reflectance_spectrum(f"{name} reflectance"),
                        transmittance=self.transmittance_spectrum(f"{name} transmittance"),
                        reflectance_back=back.reflectance_spectrum(f"{name} back reflectance"),
                        transmittance_back=back.transmittance_spectrum(
                            f"{name} back transmittance"))

    def __repr__(self):
        p = ", ".join(f"{k}={v:g}" for k, v in self._parameters.as_dict().items())
        return (f"LeafOptics({p}, {self._wavelengths[0]:g}-{self._wavelengths[-1]:g} nm)")
