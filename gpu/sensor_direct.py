"""Sensors' direct light by shadow rays: next-event estimation for the sensor cells.

With ``sensor_direct="shadow_rays"`` (core/settings.py) the photons of shaders/trace.comp cross
sensors unrecorded while they are still on the line they were emitted along (SENSOR_DIRECT_RAYS:
straight through covers included), and shaders/sensor_direct.comp adds each cell's direct light
instead: per batch, ``sensor_points`` stratified points of every sensor triangle, and for each
point and lamp one sample of the lamp toward the point (shaders/lamp_toward.glsl) with a shadow
ray through the scene. Each unit of light is counted once: a photon's flux through a cell
before its first scattering event is exactly what the shadow rays estimate, so the sum of
photons' indirect light and shadow rays' direct light has the expectation of the photons' whole
count (Veach 1997, "Robust Monte Carlo Methods for Light Transport Simulation", ch. 9, the
direct/indirect split of path tracing). Both parts are drawn anew in each batch, so the
batch-means standard errors of the sensors cover both.

The shadow rays' units are the photons' units: the flux fraction F = E·A/Φ_l that lamp l brings
into a cell, times the photons of the batch N_b, times what a photon of the batch carries from
lamp l in channel c on average, p_l·w_lc (p_l the lamp's selection probability, w_lc its units
per photon in c: 2^32 in its group's channel for grey scenes, 2^32 times the channel's share for
sampled spectra, the rounded per-channel units of full spectra). The shader adds
N_b·p_l·w_lc·F·T_c, T_c the direct transmission of the path, stochastically rounded.

Precision: shadow rays compute in float32, from the same float32 optics records and geometry as
the photons. Where every shadow ray of a cell carries the same light (a uniform beam through a
flat pane) the batch-means standard error falls to ~1e-12 of the value, while float32 rounding
leaves up to ~1e-7 (measured: 0.4-1.2 × 10⁻⁷ for a sun beam through a Fresnel pane and a screen);
:data:`RELATIVE_FLOOR` bounds it. Below that relative error the standard errors do not speak.

What differs from the photons' direct part: a minimum-power cut (``min_power``, biased by
design) does not cut shadow rays, and Russian roulette, unbiased either way, adds no noise to
them.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.light.lamps import DISC, PHOTOMETRIC, POINT, RECT, SPOT, SUN
from ..core.light.linear_lamp import LINEAR
from .packing import UNITS_PER_PHOTON


# Relative rounding the float32 arithmetic of a shadow ray may leave (16 ulps of float32's 2^-24).
RELATIVE_FLOOR = 2.0 ** -20


def lamp_normaliser(lamp, scene_bounds) -> float:
    """``norm`` of shaders/lamp_toward.glsl for ``lamp``: 1 over the integral of its emission
    profile, so that profile × norm is its emitted power per steradian (or per m² of beam) per watt."""
    kind = lamp.kind
    if kind == POINT:
        return 1.0 / (4.0 * math.pi)
    if kind == SPOT:
        return 1.0 / lamp.solid_angle_weight_sr()
    if kind in (RECT, DISC):
        return 1.0 / math.pi
    if kind == SUN:
        return 1.0 / lamp.footprint(scene_bounds)[3]
    if kind == PHOTOMETRIC:
        return 1.0 / lamp.direction_table(scene_bounds).integral()
    if kind == LINEAR:
        return 1.0 / (0.5 * math.pi * lamp.transverse_integral())
    return 1.0  # the sky: its weight comes from the box it enters (lamp_toward.glsl)


def direct_units(spectra) -> np.ndarray:
    """(lamps, channels) p_l·w_lc in photon units (module docstring), float64."""
    p = spectra.lamp_power_w / spectra.total_power_w
    if spectra.strategy == "grey":
        w = np.zeros((len(p), spectra.n_channels))
        w[np.arange(len(p)), spectra.lamp_group] = UNITS_PER_PHOTON
    elif spectra.strategy == "sampled":
        cdf = spectra.channel_cdf.astype(np.float64)  # the shares the photons' channels are drawn with
        w = np.diff(cdf, axis=1, prepend=0.0) * UNITS_PER_PHOTON
    else:
        w = spectra.lamp_units.astype(np.float64)
    return p[:, None] * w


def direct_light_buffer(scene, scene_bounds, spectra) -> np.ndarray:
    """The DIRECT_LIGHT buffer: a normaliser per lamp, then p_l·w_lc per (lamp, channel), float32."""
    norms = np.array([lamp_normaliser(lamp, scene_bounds) for lamp in scene.lamps])
    return np.concatenate([norms, direct_units(spectra).reshape(-1)]).astype(np.float32)


# Shadow rays per batch against photons per batch that the automatic point count aims at, and its
# bounds. A shadow ray costs about one photon segment (a photon here ~6 and a sensor traversal per
# segment); on the demo compartment 64 points per triangle (4 shadow rays per photon) still raised
# the figure of merit of every PPFD map (PERFORMANCE.md), and previews with few photons stay cheap.
RAYS_PER_PHOTON = 2.0
AUTO_POINTS = (1, 64)


def auto_points(batch_photons: int, sensor_triangles: int, lamps: int) -> int:
    """Points per sensor triangle, lamp and batch: the power of two nearest to RAYS_PER_PHOTON ×
    batch photons / (sensor triangles × lamps), within AUTO_POINTS. Depends on the settings and
    the scene only, never on the machine."""
    want = RAYS_PER_PHOTON * batch_photons / max(1, sensor_triangles * lamps)
    power = round(math.log2(want)) if want > 0 else 0
    return int(min(max(2 ** power, AUTO_POINTS[0]), AUTO_POINTS[1]))


def invocations(sensor_triangles: int, points: int, lamps: int) -> int:
    """Shadow-ray samples per batch: one per (sensor triangle, point, lamp)."""
    return sensor_triangles * points * lamps
