"""The energy ledger of a batch must close: what it emitted is what was absorbed, escaped, cut and
lost to roulette and reweighting, exactly (64-bit integer tallies, shaders/tally.glsl). When it
does not, the error says what can have opened it and what helps."""

from __future__ import annotations

import numpy as np

from .mesa_runtime import has_loop_limit
from .photon_resume import RESUME_SEGMENTS_ENV


def check_closure(terms: np.ndarray, batch_photons: int, *, device: str = "", max_depth: int | None = None):
    """Emitted units (``terms[0]``) must equal the sum of the other terms exactly (up to float64
    rounding); otherwise a RuntimeError says what can have opened the ledger and what helps."""
    emitted = terms[0]
    shortfall = emitted - terms[1:].sum(axis=0)
    residual = np.abs(shortfall)
    scale = max(float(emitted.sum()), 1.0)
    if float(residual.max(initial=0.0)) > 1e-12 * scale + 64.0:
        raise RuntimeError(f"energy ledger of a batch of {batch_photons} photons does not close "
                           f"(residual {residual.max():.6g} of {scale:.6g} units): "
                           + _open_ledger_cause(float(shortfall.max(initial=0.0)), scale, device, max_depth))


def _open_ledger_cause(shortfall: float, emitted: float, device: str, max_depth) -> str:
    """Why a batch's tallies do not add up to what it emitted, and what helps. A photon stopped
    mid-path takes what it carried with it: a shortfall of at most the emitted power. A 64-bit
    tally that wrapped loses 2^64 units, more than a batch emits (at most 2^58, core/settings.py)."""
    depth = f"max_depth {max_depth}" if max_depth is not None else "max_depth"
    shorten = "Russian roulette (roulette=0.01, say) or a min_power cut, so that paths end sooner"
    if shortfall > emitted:
        return ("a 64-bit tally overflowed (the shortfall exceeds all the power the batch emitted): "
                "raise batches, so that each batch traces fewer photons")
    if shortfall <= 0.0:
        return (f"the tallies exceed the power emitted: {device or 'the device that traced it'} "
                "computed wrongly; trace on another device or driver")
    if has_loop_limit(device):
        return (f"photons were cut off mid-path. {device.split(' | ')[0]}, Mesa's software renderer before "
                "Mesa 25, ends a shader invocation after 65 535 loop iterations in all (BVH traversal "
                "steps, channel loops and bounces together). GreenFlux suspends each photon after a "
                "budget of segments there and resumes it in the next pass (gpu/photon_resume.py), but "
                f"segments of this scene (paths of up to {depth} interactions) took more iterations than "
                f"the budget allows for. What helps: a smaller budget ({RESUME_SEGMENTS_ENV}=64, say), "
                f"{shorten}, Mesa 25 or later (`make venv` fetches it on Debian 12: gpu/mesa_runtime.py), "
                "or a hardware GPU, which have no such limit")
    return (f"photons were lost mid-path on {device or 'the device that traced it'}: its driver ended "
            f"shader invocations before their paths were done (a loop or time limit). What helps: a "
            f"lower max_depth (now {max_depth if max_depth is not None else '?'}), or {shorten}")
