"""Time for solar geometry: civil date-times to UTC seconds, and Delta T = TT - UT.

A naive ``datetime`` has no time zone, so GreenFlux never guesses one: the caller names it by a
fixed offset from UTC (hours east) or by an IANA zone name (``zoneinfo``, so daylight saving is
included). UTC is taken for UT1 (|UT1 - UTC| < 0.9 s, which moves the sun by < 0.004 deg).
"""

from __future__ import annotations

import datetime as _dt
import numbers
import zoneinfo

import numpy as np

from ..errors import InputError

_EPOCH_NAIVE = _dt.datetime(1970, 1, 1)
_EPOCH_UTC = _dt.datetime(1970, 1, 1, tzinfo=_dt.timezone.utc)
_SECOND = _dt.timedelta(seconds=1)
MAX_UTC_OFFSET_H = 18.0   # ISO 8601 / Python's timezone bound, beyond any real zone


def utc_unix_seconds(when, *, utc_offset_h=None, tz=None):
    """Seconds since 1970-01-01 00:00 UTC of ``when``, as ``(float64 array, shape)``.

    ``when``: a ``datetime``, numpy ``datetime64`` (always naive), or a sequence / array of
    either. Aware datetimes are used as they are, and then neither ``utc_offset_h`` nor ``tz``
    may be given. Naive ones are local civil time at ``utc_offset_h`` hours east of UTC (-7 for
    UTC-7) or in the IANA zone ``tz`` ("Europe/Amsterdam"); exactly one of the two is needed.
    A local time that occurs twice when daylight saving ends is read as the first (fold=0).
    """
    offset_s = _offset_seconds(utc_offset_h, tz)
    zone = _zone(tz)
    if isinstance(when, _dt.datetime):
        return np.asarray(_one(when, offset_s, zone, "when")), ()
    if isinstance(when, _dt.date):
        raise InputError(f"when must be a datetime with a time of day, got the date {when!r}")
    try:
        arr = np.asarray(when)
    except (TypeError, ValueError):
        arr = np.asarray(list(when), dtype=object)
    if arr.dtype.kind == "M":
        if zone is not None:  # a zone's offset depends on the date: go element by element
            arr = arr.astype("datetime64[us]").astype(object)
        elif offset_s is None:
            raise InputError("when holds naive datetime64 values: give utc_offset_h (hours east "
                             "of UTC) or tz (an IANA zone name) to say which local time they are")
        else:
            seconds = arr.astype("datetime64[us]").astype(np.int64) / 1e6 - offset_s
            return seconds, arr.shape
    if arr.dtype != object or arr.size == 0:
        raise InputError("when must be a datetime or a sequence of datetimes, got "
                         f"{type(when).__name__} of {arr.dtype}")
    flat = [_one(d, offset_s, zone, f"when[{i}]") for i, d in enumerate(arr.ravel())]
    return np.array(flat, dtype=np.float64).reshape(arr.shape), arr.shape


def delta_t_s(unix_s):
    """TT - UT in seconds at UTC time ``unix_s`` (seconds since 1970), array in, array out.

    Polynomials of F. Espenak and J. Meeus, "Polynomial expressions for Delta T", NASA Five
    Millennium Canon of Solar Eclipses (NASA/TP-2006-214141), section 2.6, for 1900-2150, with
    their long-term parabola -20 + 32 u^2, u = (y - 1820)/100, outside that range (off by up to
    ~30 s before 1900, which moves the sun by < 0.0004 deg). y is the decimal year. The same
    expressions as pvlib.spa.calculate_deltat, which evaluates y at mid-month.
    """
    y = 1970.0 + np.asarray(unix_s, dtype=np.float64) / (365.2425 * 86400.0)
    t = y - 2000.0
    segments = [
        (1900, 1920, lambda: -2.79 + 1.494119 * (y - 1900) - 0.0598939 * (y - 1900) ** 2
         + 0.0061966 * (y - 1900) ** 3 - 0.000197 * (y - 1900) ** 4),
        (1920, 1941, lambda: 21.20 + 0.84493 * (y - 1920) - 0.076100 * (y - 1920) ** 2
         + 0.0020936 * (y - 1920) ** 3),
        (1941, 1961, lambda: 29.07 + 0.407 * (y - 1950) - (y - 1950) ** 2 / 233
         + (y - 1950) ** 3 / 2547),
        (1961, 1986, lambda: 45.45 + 1.067 * (y - 1975) - (y - 1975) ** 2 / 260
         - (y - 1975) ** 3 / 718),
        (1986, 2005, lambda: 63.86 + 0.3345 * t - 0.060374 * t ** 2 + 0.0017275 * t ** 3
         + 0.000651814 * t ** 4 + 0.00002373599 * t ** 5),
        (2005, 2050, lambda: 62.92 + 0.32217 * t + 0.005589 * t ** 2),
        (2050, 2150, lambda: -20 + 32 * ((y - 1820) / 100) ** 2 - 0.5628 * (2150 - y)),
    ]
    result = -20.0 + 32.0 * ((y - 1820.0) / 100.0) ** 2
    for start, end, formula in segments:
        result = np.where((y >= start) & (y < end), formula(), result)
    return result


def _one(when, offset_s, zone, field):
    if not isinstance(when, _dt.datetime):
        raise InputError(f"{field} must be a datetime, got {type(when).__name__} {when!r}")
    if when.tzinfo is not None and when.utcoffset() is not None:
        if offset_s is not None or zone is not None:
            raise InputError(f"{field} is time-zone aware ({when.isoformat()}); do not also give "
                             "utc_offset_h or tz")
        return (when - _EPOCH_UTC) / _SECOND
    if zone is not None:
        return (when.replace(tzinfo=zone) - _EPOCH_UTC) / _SECOND
    if offset_s is None:
        raise InputError(f"{field} is a naive datetime ({when.isoformat()}) with no time zone: "
                         "give utc_offset_h (hours east of UTC) or tz (an IANA zone name such "
                         "as 'Europe/Amsterdam'), or pass an aware datetime")
    return (when - _EPOCH_NAIVE) / _SECOND - offset_s


def _offset_seconds(utc_offset_h, tz):
    if utc_offset_h is None:
        return None
    if tz is not None:
        raise InputError(f"give either utc_offset_h ({utc_offset_h!r}) or tz ({tz!r}), not both")
    if not isinstance(utc_offset_h, numbers.Real) or isinstance(utc_offset_h, bool) \
            or not abs(float(utc_offset_h)) <= MAX_UTC_OFFSET_H:
        raise InputError(f"utc_offset_h must be a number of hours within +/-{MAX_UTC_OFFSET_H:g}"
                         f", got {utc_offset_h!r}")
    return float(utc_offset_h) * 3600.0


def _zone(tz):
    if tz is None:
        return None
    if not isinstance(tz, str):
        raise InputError(f"tz must be an IANA time-zone name such as 'Europe/Amsterdam', "
                         f"got {tz!r}")
    try:
        return zoneinfo.ZoneInfo(tz)
    except (zoneinfo.ZoneInfoNotFoundError, ValueError):
        raise InputError(f"tz {tz!r} is not a known IANA time-zone name "
                         "(for instance 'Europe/Amsterdam' or 'UTC')") from None
