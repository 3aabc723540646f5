"""Sampled spectra and the spectral grid of a trace (wavelengths in nm).

A :class:`Spectrum` is the piecewise-linear interpolant of its samples and is zero outside its
defined range. A :class:`SpectralGrid` is a set of equal-width wavelength buckets; every input
spectrum is resampled onto it by exact integration over each bucket rather than by point
sampling, so no energy is gained or lost (compare the advice on spectral bandwidth and
tabulation interval in CIE 167:2005).
The spectral data and interpolation are colour-science's (``colour.SpectralDistribution``),
imported when a spectrum is first evaluated: it takes about a second (with SciPy and matplotlib),
and enabling the Blender extension or building a scene evaluates none.
"""

import numbers
import warnings

import numpy as np

from ..errors import InputError


def colour_science():
    """The ``colour`` module (colour-science), imported on first use."""
    with warnings.catch_warnings():
        # colour-science warns at import that matplotlib is missing; GreenFlux never plots with it.
        warnings.filterwarnings("ignore", message=".*Matplotlib.*")
        import colour
        import colour.algebra
    return colour


def _is_number(x):
    return isinstance(x, numbers.Real) and not isinstance(x, bool)


def _read_only(a):
    a = np.array(a, dtype=np.float64, copy=True)
    a.flags.writeable = False
    return a


class Spectrum:
    """Piecewise-linear sampled spectrum (values at wavelengths_nm).

    ``wavelengths_nm`` must be strictly increasing, positive and finite; ``values`` finite and in
    the caller's unit (W/nm for a spectral power distribution, 1 for reflectance). Outside
    [first, last] wavelength the spectrum is zero.
    """

    __slots__ = ("_wavelengths_nm", "_values", "_name", "_sd")

    def __init__(self, wavelengths_nm, values, name="spectrum"):
        if not isinstance(name, str):
            raise InputError(f"spectrum name must be a string, got {name!r}")
        try:
            w = np.asarray(wavelengths_nm, dtype=np.float64)
            v = np.asarray(values, dtype=np.float64)
        except (TypeError, ValueError) as exc:
            raise InputError(f"spectrum '{name}': wavelengths and values must be numbers ({exc})")
        if w.ndim != 1 or v.ndim != 1:
            raise InputError(f"spectrum '{name}': wavelengths_nm and values must be 1-D, "
                             f"got shapes {w.shape} and {v.shape}")
        if w.size != v.size:
            raise InputError(f"spectrum '{name}': {w.size} wavelengths but {v.size} values")
        if w.size < 2:
            raise InputError(f"spectrum '{name}': needs at least 2 samples, got {w.size}")
        bad = np.flatnonzero(~np.isfinite(w) | (w <= 0.0))
        if bad.size:
            i = bad[0]
            raise InputError(f"spectrum '{name}': wavelength at index {i} is {float(w[i])!r}; "
                             "wavelengths must be finite and > 0 nm")
        bad = np.flatnonzero(~np.isfinite(v))
        if bad.size:
            i = bad[0]
            raise InputError(f"spectrum '{name}': value at index {i} ({w[i]:g} nm) is {float(v[i])!r}")
        bad = np.flatnonzero(np.diff(w) <= 0.0)
        if bad.size:
            i = bad[0] + 1
            raise InputError(f"spectrum '{name}': wavelengths must be strictly increasing, but "
                             f"index {i} is {w[i]:g} nm after {w[i - 1]:g} nm")
        self._wavelengths_nm = _read_only(w)
        self._values = _read_only(v)
        self._name = name
        self._sd = None  # private evaluator, made on first call; to_sd() hands out fresh copies

    wavelengths_nm = property(lambda self: self._wavelengths_nm, doc="Sample wavelengths, nm.")
    values = property(lambda self: self._values, doc="Sample values (caller's unit).")
    name = property(lambda self: self._name)

    def __reduce__(self):
        # Pickled as its samples (a scene is shipped to Dask workers): rebuilt through __init__,
        # so the arrays are read-only again and the colour evaluator is made anew.
        return (Spectrum, (self._wavelengths_nm, self._values, self._name))

    def __call__(self, wavelengths_nm):
        """Linear interpolation at ``wavelengths_nm`` (nm); zero outside [first, last]."""
        x = np.asarray(wavelengths_nm, dtype=np.float64)
        if self._sd is None:
            self._sd = self.to_sd()
        y = np.asarray(self._sd[x.ravel()], dtype=np.float64)
        return y.reshape(x.shape)

    def integral(self):
        """Integral of the values over the defined range (value unit x nm); trapezoid rule,
        exact for the piecewise-linear interpolant."""
        w, v = self._wavelengths_nm, self._values
        return float((np.diff(w) * (v[1:] + v[:-1]) / 2.0).sum())  # scipy's trapezoid, term for term

    def to_sd(self):
        """A new ``colour.SpectralDistribution`` of the samples, linear, zero extrapolation."""
        colour = colour_science()
        return colour.SpectralDistribution(
            np.array(self._values), np.array(self._wavelengths_nm), name=self._name,
            interpolator=colour.algebra.LinearInterpolator, extrapolator=colour.algebra.Extrapolator,
            extrapolator_kwargs={"method": "Constant", "left": 0.0, "right": 0.0})

    @classmethod
    def from_sd(cls, sd, name=None):
        """Spectrum from the samples of a ``colour.SpectralDistribution`` (for instance
        ``colour.SDS_ILLUMINANTS['D65']``). The samples are taken as piecewise linear; the
        distribution's own interpolator (Sprague, ...) is not carried over."""
        if not isinstance(sd, colour_science().SpectralDistribution):
            raise InputError(f"expected a colour.SpectralDistribution, got {type(sd).__name__}")
        return cls(sd.wavelengths, sd.values, name=sd.name if name is None else name)

    def __repr__(self):
        w = self._wavelengths_nm
        return (f"Spectrum({self._name!r}, {w.size} samples, "
                f"{w[0]:g}-{w[-1]:g} nm)")


class SpectralGrid:
    """Equal-width wavelength buckets [start_nm, end_nm] of width_nm (nm). Immutable, hashable."""

    __slots__ = ("_start", "_end", "_width", "_n", "_edges", "_centres")
    MIN_WIDTH_NM = 1.0
    MAX_WIDTH_NM = 100.0

    def __init__(self, start_nm=300.0, end_nm=800.0, width_nm=5.0):
        fields = {"start_nm": start_nm, "end_nm": end_nm, "width_nm": width_nm}
        for key, val in fields.items():
            if not _is_number(val) or not np.isfinite(val):
                raise InputError(f"SpectralGrid {key} must be a finite number, got {val!r}")
        start, end, width = float(start_nm), float(end_nm), float(width_nm)
        if start <= 0.0:
            raise InputError(f"SpectralGrid start_nm must be > 0 nm, got {start:g}")
        if end <= start:
            raise InputError(f"SpectralGrid end_nm ({end:g}) must be greater than "
                             f"start_nm ({start:g})")
        if not self.MIN_WIDTH_NM <= width <= self.MAX_WIDTH_NM:
            raise InputError(f"SpectralGrid width_nm must be within {self.MIN_WIDTH_NM:g}.."
                             f"{self.MAX_WIDTH_NM:g} nm, got {width:g}")
        q = (end - start) / width
        n = int(round(q))
        if n < 1 or abs(q - n) > 1e-9 * q:
            raise InputError(f"SpectralGrid (end_nm - start_nm) / width_nm = ({end:g} - {start:g})"
                             f" / {width:g} = {q:.6g} is not a whole number of buckets")
        self._start, self._end, self._width, self._n = start, end, width, n
        edges = start + width * np.arange(n + 1, dtype=np.float64)
        edges[-1] = end  # exactly the user's end, whatever the rounding
        self._edges = _read_only(edges)
        self._centres = _read_only(0.5 * (edges[:-1] + edges[1:]))

    @classmethod
    def coerce(cls, spec):
        """A SpectralGrid from a SpectralGrid (returned as is) or a (start, end, width) tuple."""
        if isinstance(spec, cls):
            return spec
        if isinstance(spec, (tuple, list)) and len(spec) == 3:
            return cls(*spec)
        raise InputError("spectral grid must be a SpectralGrid or a (start_nm, end_nm, width_nm)"
                         f" tuple, got {spec!r}")

    start_nm = property(lambda self: self._start)
    end_nm = property(lambda self: self._end)
    width_nm = property(lambda self: self._width)
    n_buckets = property(lambda self: self._n)
    edges_nm = property(lambda self: self._edges, doc="Bucket edges, (n_buckets + 1,), nm.")
    centres_nm = property(lambda self: self._centres, doc="Bucket centres, (n_buckets,), nm.")

    def bucket_integrals(self, spectrum_or_constant, outside="zero"):
        """Integral of the spectrum over each bucket, (n_buckets,): W per bucket for an SPD in
        W/nm. Exact for the piecewise-linear interpolant: the integrand is evaluated at the union
        of the bucket edges and the spectrum's samples and integrated by trapezoids per bucket.

        ``outside="zero"``: the spectrum is zero outside its defined range (GreenFlux's rule).
        ``outside="error"``: InputError if any bucket is not fully covered by the spectrum.
        A number is taken as a constant over the whole grid.
        """
        if outside not in ("zero", "error"):
            raise InputError(f"outside must be 'zero' or 'error', got {outside!r}")
        if _is_number(spectrum_or_constant):
            value = float(spectrum_or_constant)
            if not np.isfinite(value):
                raise InputError(f"constant spectrum value must be finite, got {value!r}")
            return np.full(self._n, value * self._width)
        if not isinstance(spectrum_or_constant, Spectrum):
            raise InputError("expected a Spectrum or a number, got "
                             f"{type(spectrum_or_constant).__name__}")
        s = spectrum_or_constant
        first, last = s.wavelengths_nm[0], s.wavelengths_nm[-1]
        if outside == "error" and (first > self._start or last < self._end):
            gaps = []
            if first > self._start:
                gaps.append(f"{self._start:g}-{min(first, self._end):g} nm")
            if last < self._end:
                gaps.append(f"{max(last, self._start):g}-{self._end:g} nm")
            raise InputError(f"spectrum '{s.name}' is defined over {first:g}-{last:g} nm and "
                             f"does not cover the grid {self._start:g}-{self._end:g} nm: "
                             f"uncovered {', '.join(gaps)}")
        w = s.wavelengths_nm
        inside = w[(w > self._start) & (w < self._end)]
        x = np.union1d(self._edges, inside)  # sorted, unique; contains first/last if inside
        y = s(x)
        # first and last are nodes of x, so each segment lies wholly inside or wholly outside the
        # defined range; outside segments contribute nothing (the value jumps to zero there).
        covered = (x[:-1] >= first) & (x[1:] <= last)
        area = np.where(covered, 0.5 * (y[:-1] + y[1:]) * np.diff(x), 0.0)
        starts = np.searchsorted(x, self._edges[:-1])
        return np.add.reduceat(area, starts)

    def bucket_means(self, spectrum_or_constant, outside="zero"):
        """Mean value over each bucket, (1/width) * integral over the bucket, (n_buckets,).
        Same rules and exactness as :meth:`bucket_integrals`; a number gives it back everywhere."""
        if _is_number(spectrum_or_constant):
            self.bucket_integrals(spectrum_or_constant, outside)  # validates
            return np.full(self._n, float(spectrum_or_constant))
        return self.bucket_integrals(spectrum_or_constant, outside) / self._width

    def _key(self):
        return (self._start, self._end, self._width)

    def __eq__(self, other):
        if not isinstance(other, SpectralGrid):
            return NotImplemented
        return self._key() == other._key()

    def __hash__(self):
        return hash(("SpectralGrid",) + self._key())

    def __repr__(self):
        return (f"SpectralGrid(start_nm={self._start:g}, end_nm={self._end:g}, "
                f"width_nm={self._width:g})")
