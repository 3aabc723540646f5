"""Scene builders for parameter sweeps (``python -m greenflux sweep``): one keyword per axis.

:func:`greenhouse_case` is the demo compartment of scenes/greenhouse.py (floor, two benches with
24 plants, a PAR sensor grid above each bench's canopy) with three things made variable: the
luminaires (a preset of the lamp library on a square grid of a given spacing), the crop (a leaf
preset of the leaf library for every plant's leaves) and daylight (sun and sky for a place and a
time, core/daylight/daylight_lamps.py; the compartment has no roof, so the sky reaches it unfiltered).
"""

from __future__ import annotations

import datetime as _dt
import math

from . import greenhouse_geometry as geometry
from ..core.daylight.daylight_lamps import sun_and_sky
from ..core.errors import InputError
from ..core.light.lamp_presets import lamp_preset
from ..core.optics.leaf_presets import leaf_preset
from ..core.geometry.scene import Scene
from .greenhouse import greenhouse_scene

# The area the luminaires cover: both benches (4.0 m long, 1.2 m deep, centres 2 m apart).
LAYOUT_SIZE_M = (geometry.BENCH_SIZE_M[0], geometry.BENCH_Y_M[1] - geometry.BENCH_Y_M[0] + geometry.BENCH_SIZE_M[1])
WAGENINGEN = (51.97, 5.67)  # latitude, longitude (degrees north, east)


def lamp_layout(spacing_m: float, size_m=LAYOUT_SIZE_M) -> list[tuple[float, float]]:
    """(x, y) of luminaires on a square grid of ``spacing_m`` centred over an area ``size_m``
    (m): round(size / spacing) lamps along each side, at least one. A spacing of 2 m gives the
    demo's four places."""
    if isinstance(spacing_m, bool) or not isinstance(spacing_m, (int, float)) or not spacing_m > 0.0 \
            or not math.isfinite(spacing_m):
        raise InputError(f"spacing_m must be a positive number of metres, got {spacing_m!r}")
    counts = [max(1, round(side / spacing_m)) for side in size_m]
    xs = [(i - (counts[0] - 1) / 2) * spacing_m for i in range(counts[0])]
    ys = [(j - (counts[1] - 1) / 2) * spacing_m for j in range(counts[1])]
    return [(x, y) for y in ys for x in xs]


def greenhouse_case(lamp="led_white_toplight", spacing_m=2.0, crop="tomato", when=None, *,
                    mounting_height_m=geometry.LAMP_HEIGHT_M, lamp_ppf_umol_s=None, latitude_deg=WAGENINGEN[0],
                    longitude_deg=WAGENINGEN[1], utc_offset_h=None, tz=None, seed=1) -> Scene:
    """The compartment (module docstring) for one sweep case.

    ``lamp``: a luminaire preset (``gf.lamp_presets("luminaire")``) hung at ``mounting_height_m``
    on the grid of :func:`lamp_layout` with ``spacing_m``, each emitting the preset's PPF or
    ``lamp_ppf_umol_s``; "none" for daylight only. ``crop``: a leaf preset (``gf.leaf_presets()``).
    ``when``: None (no daylight) or a date-time (a ``datetime``, or an ISO 8601 string such as
    "2024-06-21T12:00+02:00"; naive ones need ``utc_offset_h`` or ``tz``) for the sun and a CIE
    overcast sky with Bird clear-sky irradiances at ``latitude_deg``, ``longitude_deg``.
    ``seed``: the plants' random leaf sizes and turns (not the trace's seed).
    """
    scene = greenhouse_scene(seed=seed, sensors=True)
    leaf = leaf_preset(crop).material(f"{crop} leaf")
    for mesh in scene.meshes:
        if mesh.name.startswith("Plant "):
            mesh.materials = [mesh.materials[0], leaf]  # (stem, leaf), as greenhouse_scene lays them
    scene.lamps = []
    if lamp != "none":
        preset = lamp_preset(lamp)
        output = {} if lamp_ppf_umol_s is None else {"ppf_umol_s": float(lamp_ppf_umol_s)}
        for i, (x, y) in enumerate(lamp_layout(spacing_m), start=1):
            scene.add_lamp(preset.lamp((x, y, mounting_height_m), name=f"{lamp} {i}", **output))
    if when is not None:
        for daylight in sun_and_sky(latitude_deg, longitude_deg, _datetime(when), utc_offset_h, tz=tz):
            scene.add_lamp(daylight)
    if not scene.lamps:
        raise InputError("greenhouse_case: lamp 'none' and no 'when' leave the compartment dark")
    return scene


def _datetime(when):
    if isinstance(when, str):
        try:
            return _dt.datetime.fromisoformat(when)
        except ValueError:
            raise InputError(f"when: {when!r} is not an ISO 8601 date-time (e.g. 2024-06-21T12:00+02:00)") from None
    return when
