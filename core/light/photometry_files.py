"""Photometric files of either format, told apart by their content rather than their extension.

An IES LM-63 file starts with a version line (``IESNA…`` or ``IES:…``) or, in the 1986 variant
that has none, holds a ``TILT=`` line; a EULUMDAT file has whole numbers on lines 2 to 4 (Ityp,
Isym, Mc), a number on line 5 (Dc), a whole number on line 6 (Ng) and a number on line 7 (Dg).
"""

from __future__ import annotations

import re

from .eulumdat import read_eulumdat
from .ies import MAX_PHOTOMETRIC_FILE_BYTES, read_ies, read_photometric_source, write_ies
from .photometry import Photometry, PhotometryFileError

__all__ = ["MAX_PHOTOMETRIC_FILE_BYTES", "Photometry", "PhotometryFileError", "photometry_format",
           "read_photometry", "write_ies"]

_INTEGER = re.compile(r"[+-]?\d+(?:\.0*)?")
_NUMBER = re.compile(r"[+-]?(?:\d+\.?\d*|\.\d+)(?:[eE][+-]?\d+)?")


def photometry_format(text: str) -> str | None:
    """'IES', 'EULUMDAT', or None when the text looks like neither (module docstring)."""
    lines = text.lstrip("\ufeff").splitlines()
    first = next((line.strip() for line in lines if line.strip()), "")
    if re.match(r"IES(NA)?\s*[:0-9]", first, re.I) or any(re.match(r"\s*TILT\s*=", line, re.I) for line in lines):
        return "IES"
    fields = [line.strip() for line in lines[1:7]]
    shape = (_INTEGER, _INTEGER, _INTEGER, _NUMBER, _INTEGER, _NUMBER)
    if len(fields) == 6 and all(p.fullmatch(x) for p, x in zip(shape, fields)):
        return "EULUMDAT"
    return None


def read_photometry(path, *, tilt_deg=0.0, name=None) -> Photometry:
    """Read an IES LM-63 or EULUMDAT file, whatever its extension, into a :class:`Photometry`.

    ``tilt_deg`` applies to IES files with a TILT table (see :func:`.ies.read_ies`). A file above
    :data:`MAX_PHOTOMETRIC_FILE_BYTES` is refused unread."""
    label, text, _ = read_photometric_source(path, "photometric")
    kind = photometry_format(text)
    if kind == "IES":
        return read_ies(path, tilt_deg=tilt_deg, name=name)
    if kind == "EULUMDAT":
        return read_eulumdat(path, name=name)
    first = next((line.strip() for line in text.splitlines() if line.strip()), "")
    raise PhotometryFileError(label, None, "not a photometric file: expected an IES LM-63 file (a first line such "
                                           "as 'IESNA:LM-63-2002', or a 'TILT=' line) or a EULUMDAT file (numbers "
                                           f"on lines 2 to 7), found first line {first[:60]!r}")
