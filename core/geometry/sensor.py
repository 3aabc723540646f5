"""Virtual sensors: light meters that record the light crossing them without blocking it.

As the GPUFlux paper's SensorNode: each face of a sensor is a cell; every photon path segment
that crosses a cell adds its power to the cell's tally, so the cell measures the radiant flux
through it, and flux / area is the plane irradiance with the cosine response of an ideal
cosine-corrected sensor (CIE 220:2016 calls this the "plane irradiance"; a flat PAR quantum
sensor approximates it). One-sided cells count light arriving on their front (normal side);
two-sided cells count both sides. Sensors take no power from photons and draw no random numbers,
so every object absorbs bit for bit the same with and without them.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .mesh import checked_geometry


class Sensor:
    """Named sensor: vertices (n, 3) m, faces (m, 3); one cell per face, or per group of faces
    with ``cells`` (a cell index per face, 0 .. cells-1, as Mesh.face_groups)."""

    def __init__(self, name, vertices, faces, two_sided=False, cells=None):
        v, f = checked_geometry(name, vertices, faces, what="sensor")
        self.name, self.vertices, self.faces = name, v, f
        if not isinstance(two_sided, bool):
            raise InputError(f"sensor {name!r}: two_sided must be True or False, got {two_sided!r}")
        self.two_sided = two_sided
        if cells is None:
            self.cells = np.arange(len(f), dtype=np.int64)
        else:
            c = np.asarray(cells)
            if c.shape != (len(f),) or not np.issubdtype(c.dtype, np.integer) or c.min() < 0:
                raise InputError(f"sensor {name!r}: cells must be {len(f)} integers >= 0 (a cell per face)")
            self.cells = c.astype(np.int64)
        areas = self.cell_areas_m2()
        if np.any(areas <= 0.0):
            i = int(np.flatnonzero(areas <= 0.0)[0])
            raise InputError(f"sensor {name!r}: cell {i} has zero area; a cell needs an area to give irradiance")

    @property
    def triangles(self) -> np.ndarray:
        return self.vertices[self.faces]

    @property
    def cell_count(self) -> int:
        return int(self.cells.max()) + 1

    def cell_areas_m2(self) -> np.ndarray:
        return np.bincount(self.cells, weights=self.face_areas_m2(), minlength=self.cell_count)

    def face_areas_m2(self) -> np.ndarray:
        t = self.triangles
        return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)

    def __repr__(self):
        return f"Sensor({self.name!r}, {self.cell_count} cells, {'two' if self.two_sided else 'one'}-sided)"


def sensor_grid(width_m, depth_m, nx, ny, height_m=0.0, centre=(0.0, 0.0), facing_up=True):
    """(vertices, faces, cells) of an nx × ny grid of rectangular cells of two triangles each,
    horizontal at ``height_m``, facing up (counting light from above) or down:
    ``scene.add_sensor(name, *sensor_grid(...))``. Cell i = ix * ny + iy."""
    xs = np.linspace(-width_m / 2, width_m / 2, nx + 1) + centre[0]
    ys = np.linspace(-depth_m / 2, depth_m / 2, ny + 1) + centre[1]
    xx, yy = np.meshgrid(xs, ys, indexing="ij")
    v = np.column_stack([xx.ravel(), yy.ravel(), np.full(xx.size, float(height_m))])
    idx = np.arange((nx + 1) * (ny + 1)).reshape(nx + 1, ny + 1)
    a, b, c, d = idx[:-1, :-1].ravel(), idx[1:, :-1].ravel(), idx[1:, 1:].ravel(), idx[:-1, 1:].ravel()
    f = np.column_stack([a, b, c, a, c, d]).reshape(-1, 3)
    cells = np.repeat(np.arange(nx * ny), 2)
    return v, (f if facing_up else f[:, ::-1]), False, cells


def par_meter(centre, radius_m=0.01, normal=(0.0, 0.0, 1.0), segments=32):
    """(vertices, faces, two_sided, cells) of a disc-shaped PAR meter: one cell facing ``normal``."""
    from ..light.lamps import orthonormal_basis
    n = np.asarray(normal, dtype=np.float64)
    n = n / np.linalg.norm(n)
    t, b = orthonormal_basis(n)
    phi = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.asarray(centre, dtype=np.float64) + radius_m * (np.outer(np.cos(phi), t) + np.outer(np.sin(phi), b))
    v = np.vstack([np.asarray(centre, dtype=np.float64), ring])
    f = np.column_stack([np.zeros(segments, dtype=np.int64), 1 + np.arange(segments),
                         1 + (np.arange(segments) + 1) % segments])
    if np.dot(np.cross(v[f[0, 1]] - v[0], v[f[0, 2]] - v[0]), n) < 0:
        f = f[:, ::-1]
    return v, f, False, np.zeros(segments, dtype=np.int64)
