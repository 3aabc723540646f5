"""Checks of a scene before it is traced: geometry that traces without error but answers the
wrong question, each found with the object that has it and the fix (issue 14's checklist).

- A one-sided sensor that no lamp faces: every lamp lies behind all its cells (or, for the sun,
  the beam arrives on their backs; for a sky, they face straight down). It would read 0.
- A one-sided sensor whose cells face different ways: some normals point against the rest (a
  grid with inconsistent normals reads 0 on the flipped cells).
- A one-sided light (spot, area, line source) that points away from everything: no vertex of
  any mesh lies in front of it, so all its light escapes.

Lamps are judged by the points their light leaves from (centre, or the ends of a line source)
and their emission side; a photometric lamp's table may light any direction and is not judged.
"""

from __future__ import annotations

import numpy as np

from ..light.lamps import DISC, RECT, SKY, SPOT, SUN
from ..light.linear_lamp import LINEAR

# cos of the angle within which cells count as facing the same way as the sensor's mean normal
SAME_WAY_COS = 0.0


def _cell_normals(sensor) -> np.ndarray:
    t = sensor.triangles
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


def _lamp_sources(lamp) -> np.ndarray:
    """Points (k, 3) the lamp's light leaves from (for lamps with a place)."""
    if lamp.kind == LINEAR:
        return np.stack([lamp.start, lamp.end])
    return np.asarray(lamp.position, dtype=np.float64)[None, :]


def _lit_faces(sensor, lamp) -> np.ndarray:
    """(faces,) bool: the lamp can send light onto the front of each face of a one-sided sensor."""
    n = _cell_normals(sensor)
    if lamp.kind == SUN:
        return n @ lamp.direction < 0.0
    if lamp.kind == SKY:  # directions of travel fill the lower hemisphere
        return n[:, 2] > -1.0 + 1e-9
    t = sensor.triangles
    lit = np.zeros(len(t), dtype=bool)
    for p in _lamp_sources(lamp):
        lit |= np.any(np.einsum("fvk,fk->fv", p - t, n) > 0.0, axis=1)
    return lit


def sensor_warnings(scene) -> list[str]:
    """Warnings for the one-sided sensors of ``scene`` that no lamp faces or whose cells face
    different ways."""
    out = []
    for sensor in scene.sensors:
        if sensor.two_sided:
            continue
        if scene.lamps and not any(_lit_faces(sensor, lamp).any() for lamp in scene.lamps):
            out.append(f"sensor {sensor.name!r} faces away from every light: light counts only on the side its "
                       "normals point to, so it would read 0 (flip its normals, or make it two-sided)")
            continue
        n = _cell_normals(sensor)
        mean = n.sum(axis=0)
        if np.linalg.norm(mean) > 0.0:
            against = n @ mean < SAME_WAY_COS
            cells_against = np.unique(sensor.cells[against])
            if 0 < len(cells_against) < sensor.cell_count:
                out.append(f"sensor {sensor.name!r}: {len(cells_against)} of its {sensor.cell_count} cells face the "
                           "other way from the rest (inconsistent normals: they read only light from the other "
                           "side; recalculate its normals)")
    return out


def lamp_warnings(scene) -> list[str]:
    """Warnings for the one-sided lights of ``scene`` in front of which nothing lies."""
    # mesh vertices, and the corners of each instance's box (enough to tell front from back)
    corners = [np.array([[b[i][0], b[j][1], b[k][2]] for i in (0, 1) for j in (0, 1) for k in (0, 1)])
               for b in (inst.bounds() for inst in scene.instances)]
    points = [m.vertices for m in scene.meshes] + corners
    if not points:
        return []
    points = np.concatenate(points)
    out = []
    for lamp in scene.lamps:
        if lamp.kind in (SPOT, RECT, DISC):
            facing, sources = lamp.direction, _lamp_sources(lamp)
        elif lamp.kind == LINEAR:
            facing, sources = lamp.normal, _lamp_sources(lamp)
        else:  # point, photometric, sun, sky: no single emission side to judge
            continue
        if not any(np.any((points - p) @ facing > 0.0) for p in sources):
            out.append(f"light {lamp.name!r} points away from every object: all its light escapes "
                       "(rotate it to face the scene)")
    return out


def scene_warnings(scene) -> list[str]:
    """Every check of this module on ``scene``, each warning naming its sensor or light."""
    return sensor_warnings(scene) + lamp_warnings(scene)

