"""Light-model settings of one trace, validated with errors that name the field."""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, fields

from .errors import InputError
from .spectra.spectrum import SpectralGrid

SPECTRAL_STRATEGIES = ("auto", "full", "sampled")
# How sensors get their direct light (gpu/sensor_direct.py): from the photons that cross them, or
# from shadow rays to points of each cell (the photons then bring the indirect light only).
SENSOR_DIRECT = ("photons", "shadow_rays")
MAX_SENSOR_POINTS = 1 << 16
# A batch's 64-bit tallies hold 2^64 units = 2^32 photons' full power; at 2^26 photons a batch keeps
# 64× headroom for the power gained by reweighting and roulette (a closure check catches the rest).
MAX_BATCH_PHOTONS = 1 << 26
# One dispatch's photons at most: GL guarantees 65 535 workgroups per dimension (GL 4.3,
# GL_MAX_COMPUTE_WORK_GROUP_COUNT), of 64 photons each (gpu/trace_plan.py WORKGROUP_SIZE). Above it a
# dispatch fails with GL_INVALID_VALUE and traces nothing.
MAX_DISPATCH_PHOTONS = 65_535 * 64
MAX_SEED = 2**64 - 1
# Target-accuracy runs: what the relative standard error is taken of (see core.results.batch_stats).
TARGET_FIGURES = ("objects", "total", "faces95", "sensors")
DEFAULT_PHOTONS = 10**6
DEFAULT_PHOTON_CAP = 10**9  # the upper bound of a target run that names none
# Progressive batches: at least 2^14 photons each, at most 4096 of them in the cap, and at least
# 16 before the first stopping check, so that the batch-means error the check reads has 15
# degrees of freedom (a 16-batch estimate is within a factor 0.70-1.29 of the true error 90 % of
# the time; fewer batches would stop runs early on lucky small estimates).
MIN_PROGRESSIVE_BATCH = 1 << 14
MAX_PROGRESSIVE_BATCHES = 4096
MIN_TARGET_BATCHES = 16


def _int(name, value, lo, hi=None):
    """Any integral number (Python or numpy integers, and floats such as 1e4 that hold one) as an
    int; booleans, fractions (1.5), non-finite floats and strings are refused."""
    if isinstance(value, numbers.Integral) and not isinstance(value, bool):
        value = int(value)
    elif _is_real(value) and math.isfinite(value) and float(value).is_integer():
        value = int(value)
    else:
        raise InputError(f"{name} must be an integer, got {value!r}")
    if value < lo or (hi is not None and value > hi):
        raise InputError(f"{name} must be in {lo}..{hi if hi is not None else '∞'}, got {value}")
    return value


@dataclass(frozen=True)
class TraceSettings:
    """How to trace: one validated value from the API, the panel (bridge/light_model.py) or a sweep
    to the GPU. Every way of making one validates it, with errors that name the field: the
    constructor, :meth:`make` and ``dataclasses.replace(settings, seed=2, photons=...)``, which
    also plans the batches anew for the photons given. The defaults are those stated here.

    photons: photons emitted in total (all lamps; each lamp gets a share proportional to its
        power); None: 10^6, or with ``target_error`` an upper bound of 10^9.
    max_depth: surface interactions per photon; what is left after the last one is cut by depth.
    min_power: fraction of a photon's initial power below which it is cut (0 = never).
    roulette: fraction below which Russian roulette plays instead (unbiased; 0 = off).
    spectral: "full" (each photon carries every bucket), "sampled" (one bucket per photon), or
        "auto" (grey scenes: one spectral channel per lamp spectrum, exact; otherwise "full").
    batches_asked: independent batches the standard errors are estimated from, as asked for
        (:meth:`make`'s ``batches``).
    batches: the batches planned from it (not given): as many as asked, or more where the photons
        need them (at most 2^26 photons a batch; progressive batches of a target-accuracy run).
    dispatch_photons: photons per GPU dispatch at most; within it each job sizes its dispatches
        to about 50 ms at the speed it measures (gpu/dispatch_pacing.py), well inside display
        watchdogs. Results do not depend on it.

    Target-accuracy runs (``target_error`` and/or ``time_limit`` given) trace progressive batches
    of equal size (:meth:`progressive_batch_photons`) until the relative standard error of the
    ``target`` figure is at most ``target_error``, or ``time_limit`` seconds (wall clock since
    the job was created) have passed, or ``photons`` (then the upper bound) are traced:
    target_error: relative 1-sigma error asked for, e.g. 0.01 (None: a fixed-photon run).
    time_limit: seconds at most (None: no limit); the only setting that makes a run depend on
        the machine's speed.
    target: "objects" (the largest relative error over per-object totals of objects that absorb
        at least 1e-3 of the total absorbed), "total" (scene absorbed total), "faces95" (95th
        percentile, nearest rank above, of per-face relative errors over the faces with per-face
        tallies that absorbed anything: at least 95 % of them are at or below it), "sensors" (the
        largest relative error of the PPFD of the sensor cells that get at least 1e-3 of the
        brightest cell's), or a tuple of object names (the largest of their relative errors).
    min_batches: batches before the first stopping check (planned, not given: ``batches_asked``,
        at least 16).
    stratified: emission directions (or places on area lamps and the sun) from a Sobol' (0,2)-sequence
        Owen-scrambled anew per batch instead of independent random numbers: unbiased, and lower
        variance where direct light matters (see the README's measurement).
    sensor_direct: "photons" (sensors count every photon that crosses them) or "shadow_rays"
        (their direct light from shadow rays to ``sensor_points`` stratified points of each
        sensor triangle per lamp and batch, the photons' only after they scatter; unbiased, and
        faster to a given error where direct light dominates: see PERFORMANCE.md).
    sensor_points: points per sensor triangle, lamp and batch for ``sensor_direct="shadow_rays"``
        (a power of two keeps the Sobol' points stratified); None: chosen from the photons of a
        batch (gpu/sensor_direct.py auto_points: about twice as many shadow rays as photons,
        1 to 64 points).
    """

    photons: int | None = None
    max_depth: int = 10
    seed: int = 1
    wavelengths: SpectralGrid = SpectralGrid()
    min_power: float = 0.0
    roulette: float = 0.0
    spectral: str = "auto"
    batches_asked: int = 16
    dispatch_photons: int = 1 << 18
    target_error: float | None = None
    time_limit: float | None = None
    target: str | tuple = "objects"
    stratified: bool = True
    sensor_direct: str = "shadow_rays"
    sensor_points: int | None = None
    batches: int = field(init=False)
    min_batches: int = field(init=False)

    def __post_init__(self):
        """Validate and normalise every field (frozen: set through object.__setattr__), then plan."""
        checked = _checked(self)
        for name, value in checked.items():
            object.__setattr__(self, name, value)

    @classmethod
    def make(cls, photons=None, **settings) -> "TraceSettings":
        """Validated settings from keywords as ``gf.trace`` takes them (``batches`` is the number
        asked for: :attr:`batches_asked`); those not given take the defaults above."""
        if "batches" in settings:
            settings["batches_asked"] = settings.pop("batches")
        given = {f.name for f in fields(cls) if f.init}
        unknown = [name for name in settings if name not in given]
        if unknown:
            known = ", ".join(sorted(given - {"batches_asked"} | {"batches"}))
            raise TypeError(f"no trace setting named {unknown[0]!r} (the settings: {known})")
        return cls(photons, **settings)

    @property
    def progressive(self) -> bool:
        """True for a run that may stop before ``photons`` (a target error or a time limit)."""
        return self.target_error is not None or self.time_limit is not None

    def batch_sizes(self) -> list[int]:
        """Photons per batch: as equal as integers allow."""
        base, extra = divmod(self.photons, self.batches)
        return [base + (1 if b < extra else 0) for b in range(self.batches)]


def progressive_batch_photons(photon_cap: int) -> int:
    """Photons per batch of a target-accuracy run with upper bound ``photon_cap``: a fixed
    function of the cap (never of the machine's speed), so that a seed gives the same run."""
    return min(max(-(-photon_cap // MAX_PROGRESSIVE_BATCHES), MIN_PROGRESSIVE_BATCH), MAX_BATCH_PHOTONS)


def _checked(s: TraceSettings) -> dict:
    """The fields of ``s`` validated (InputError naming the field) and normalised, with the
    batches planned from them (TraceSettings' docstring)."""
    target_error = _positive("target_error", s.target_error, hi=1.0)
    time_limit = _positive("time_limit", s.time_limit)
    target = _target(s.target)
    photons = s.photons
    if photons is None:
        photons = DEFAULT_PHOTONS if target_error is None else DEFAULT_PHOTON_CAP
    out = dict(photons=_int("photons", photons, 1, 2**62), max_depth=_int("max_depth", s.max_depth, 1, 10_000),
               seed=_int("seed", s.seed, 0, MAX_SEED), batches_asked=_int("batches", s.batches_asked, 2, 4096),
               dispatch_photons=_int("dispatch_photons", s.dispatch_photons, 64, MAX_DISPATCH_PHOTONS),
               wavelengths=SpectralGrid.coerce(s.wavelengths), target_error=target_error, time_limit=time_limit,
               target=target)
    for name in ("min_power", "roulette"):
        value = getattr(s, name)
        if not _is_real(value) or not math.isfinite(value) or not 0.0 <= value < 1.0:
            raise InputError(f"{name} must be a fraction in [0, 1), got {value!r}")
        out[name] = float(value)
    if out["min_power"] and out["roulette"]:
        raise InputError("choose min_power (biased cut) or roulette (unbiased), not both")
    if s.spectral not in SPECTRAL_STRATEGIES:
        raise InputError(f"spectral must be one of {SPECTRAL_STRATEGIES}, got {s.spectral!r}")
    progressive = target_error is not None or time_limit is not None
    out["batches"], out["min_batches"] = _planned_batches(out["photons"], out["batches_asked"], progressive)
    if not isinstance(s.stratified, bool):
        raise InputError(f"stratified must be True or False, got {s.stratified!r}")
    if s.sensor_direct not in SENSOR_DIRECT:
        raise InputError(f"sensor_direct must be one of {SENSOR_DIRECT}, got {s.sensor_direct!r}")
    if s.sensor_points is not None:
        out["sensor_points"] = _int("sensor_points", s.sensor_points, 1, MAX_SENSOR_POINTS)
    return out


def _planned_batches(photons: int, asked: int, progressive: bool) -> tuple[int, int]:
    """(batches, min_batches): the batches asked for, more for a progressive run's equal batches
    or where a batch would exceed MAX_BATCH_PHOTONS, at most one per photon."""
    min_batches = max(asked, MIN_TARGET_BATCHES)
    batches = asked
    if progressive:
        batches = max(-(-photons // progressive_batch_photons(photons)), min_batches)
    batches = max(batches, -(-photons // MAX_BATCH_PHOTONS))
    if photons < 2:
        raise InputError("photons must be at least 2 (standard errors need two batches)")
    batches = min(batches, photons)
    return batches, min(min_batches, batches)


def _positive(name, value, hi=None):
    if value is None:
        return None
    if not _is_real(value) or not math.isfinite(value) or value <= 0.0 or (hi is not None and value > hi):
        bound = f"in (0, {hi:g}]" if hi is not None else "a positive number of seconds"
        raise InputError(f"{name} must be {bound}, got {value!r}")
    return float(value)


def _is_real(value) -> bool:
    """A real number (Python or numpy), not a boolean."""
    return isinstance(value, numbers.Real) and not isinstance(value, bool)  # np.bool_ is no Real


def _target(target):
    if isinstance(target, str):
        if target not in TARGET_FIGURES:
            raise InputError(f"target must be one of {TARGET_FIGURES} or a list of object names, got {target!r}")
        return target
    try:
        names = tuple(target)
    except TypeError:
        raise InputError(f"target must be one of {TARGET_FIGURES} or a list of object names, got {target!r}") from None
    if not names or not all(isinstance(n, str) and n for n in names):
        raise InputError(f"target: a list of object names must name at least one object, got {target!r}")
    return names
