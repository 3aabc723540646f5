"""Named spectra users can pick: measured data shipped with colour-science, with provenance.

Lamp spectra: the CIE illuminants and colour-science's light-source library (``SDS_LIGHT_SOURCES``:
HPS, metal halide, fluorescent and LED measurements). Surface reflectances: the 24 ColorChecker
patches (N. Ohta's measurements), e.g. "foliage". The plant-specific libraries (leaf optics,
horticultural lamps) are separate presets with their own files.
"""

from __future__ import annotations

from ..errors import InputError
from .spectrum import Spectrum, colour_science

EQUAL_ENERGY = "Equal energy"


def lamp_spectrum_names() -> list[str]:
    """Names accepted by :func:`lamp_spectrum`: "CIE <illuminant>" and colour-science light sources."""
    c = colour_science()
    return [EQUAL_ENERGY] + [f"CIE {k}" for k in c.SDS_ILLUMINANTS] + list(c.SDS_LIGHT_SOURCES)


def lamp_spectrum(name: str) -> Spectrum | None:
    """The named lamp spectrum (relative SPD); ``None`` for equal energy over the traced range."""
    if name == EQUAL_ENERGY:
        return None
    c = colour_science()
    if name.startswith("CIE ") and name[4:] in c.SDS_ILLUMINANTS:
        sd = c.SDS_ILLUMINANTS[name[4:]]
    elif name in c.SDS_LIGHT_SOURCES:
        sd = c.SDS_LIGHT_SOURCES[name]
    else:
        raise InputError(f"unknown lamp spectrum preset {name!r}; see greenflux.core.spectra.spectrum_presets.lamp_spectrum_names()")
    return Spectrum.from_sd(sd, name=name)


def reflectance_names() -> list[str]:
    return list(colour_science().SDS_COLOURCHECKERS["ColorChecker N Ohta"])


def reflectance(name: str) -> Spectrum:
    """A ColorChecker patch reflectance (N. Ohta, via colour-science), 380-780 nm."""
    patches = colour_science().SDS_COLOURCHECKERS["ColorChecker N Ohta"]
    if name not in patches:
        raise InputError(f"unknown reflectance preset {name!r}; choose one of {', '.join(patches)}")
    return Spectrum.from_sd(patches[name], name=f"ColorChecker {name}")
