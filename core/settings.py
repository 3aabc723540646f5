"""Light-model settings of one trace, validated with errors that name the field."""

from __future__ import annotations

import math
from dataclasses import dataclass

from .errors import InputError
from .spectrum import SpectralGrid

SPECTRAL_STRATEGIES = ("auto", "full", "sampled")
# A batch's 64-bit tallies hold 2^64 units = 2^32 photons' full power; at 2^26 photons a batch keeps
# 64× headroom for the power gained by reweighting and roulette (a closure check catches the rest).
MAX_BATCH_PHOTONS = 1 << 26
MAX_SEED = 2**64 - 1


def _int(name, value, lo, hi=None):
    if isinstance(value, bool) or not isinstance(value, (int,)) and not (
            isinstance(value, float) and value.is_integer()):
        raise InputError(f"{name} must be an integer, got {value!r}")
    value = int(value)
    if value < lo or (hi is not None and value > hi):
        raise InputError(f"{name} must be in {lo}..{hi if hi is not None else '∞'}, got {value}")
    return value


@dataclass(frozen=True)
class TraceSettings:
    """How to trace.

    photons: photons emitted in total (all lamps; each lamp gets a share proportional to its power).
    max_depth: surface interactions per photon; what is left after the last one is cut by depth.
    min_power: fraction of a photon's initial power below which it is cut (0 = never).
    roulette: fraction below which Russian roulette plays instead (unbiased; 0 = off).
    spectral: "full" (each photon carries every bucket), "sampled" (one bucket per photon), or
        "auto" (grey scenes: one spectral channel per lamp spectrum, exact; otherwise "full").
    batches: independent batches the standard errors are estimated from.
    """

    photons: int = 10**6
    max_depth: int = 10
    seed: int = 1
    wavelengths: SpectralGrid = SpectralGrid()
    min_power: float = 0.0
    roulette: float = 0.0
    spectral: str = "auto"
    batches: int = 16
    dispatch_photons: int = 1 << 18

    @classmethod
    def make(cls, photons=10**6, max_depth=10, seed=1, wavelengths=(300, 800, 5), min_power=0.0,
             roulette=0.0, spectral="auto", batches=16, dispatch_photons=1 << 18):
        photons = _int("photons", photons, 1, 2**62)
        max_depth = _int("max_depth", max_depth, 1, 10_000)
        seed = _int("seed", seed, 0, MAX_SEED)
        batches = _int("batches", batches, 2, 4096)
        dispatch_photons = _int("dispatch_photons", dispatch_photons, 64, 1 << 22)
        grid = SpectralGrid.coerce(wavelengths)
        for name, value in (("min_power", min_power), ("roulette", roulette)):
            if not isinstance(value, (int, float)) or isinstance(value, bool) or not math.isfinite(value) \
                    or not 0.0 <= value < 1.0:
                raise InputError(f"{name} must be a fraction in [0, 1), got {value!r}")
        if min_power and roulette:
            raise InputError("choose min_power (biased cut) or roulette (unbiased), not both")
        if spectral not in SPECTRAL_STRATEGIES:
            raise InputError(f"spectral must be one of {SPECTRAL_STRATEGIES}, got {spectral!r}")
        batches = max(batches, -(-photons // MAX_BATCH_PHOTONS))
        if photons < batches:
            batches = max(2, photons) if photons >= 2 else 2
            if photons < 2:
                raise InputError("photons must be at least 2 (standard errors need two batches)")
        return cls(photons, max_depth, seed, grid, float(min_power), float(roulette), spectral,
                   batches, dispatch_photons)

    def batch_sizes(self) -> list[int]:
        """Photons per batch: as equal as integers allow."""
        base, extra = divmod(self.photons, self.batches)
        return [base + (1 if b < extra else 0) for b in range(self.batches)]
