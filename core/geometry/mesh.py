"""Meshes: named triangle geometry with materials, checked as it is given. Metres, world space.

The geometry checks (:func:`checked_geometry`) are shared with sensors (core/geometry/sensor.py) and
the meshes with instances (core/geometry/instances.py, whose prototypes are meshes), so they live
apart from the scene that holds all three.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from ..optics.material import Material


def checked_geometry(name, vertices, faces, what="mesh"):
    """(float64 vertices (n, 3), int64 faces (m, 3)) after the checks every object gets; errors
    name the object and the vertex or face."""
    if not isinstance(name, str) or not name:
        raise InputError(f"{what} name must be a non-empty string, got {name!r}")
    v = np.asarray(vertices)
    if v.ndim != 2 or v.shape[1] != 3 or v.shape[0] < 3:
        raise InputError(f"object {name!r}: vertices must have shape (n>=3, 3), got {v.shape}")
    if not np.issubdtype(v.dtype, np.number):
        raise InputError(f"object {name!r}: vertices must be numbers, got dtype {v.dtype}")
    v = v.astype(np.float64)
    bad = ~np.isfinite(v).all(axis=1)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise InputError(f"object {name!r}: vertex {i} is not finite: {tuple(v[i].tolist())} "
                         f"({int(bad.sum())} such vertices)")
    f = np.asarray(faces)
    if f.ndim != 2 or f.shape[1] != 3 or f.shape[0] < 1:
        raise InputError(f"object {name!r}: faces must have shape (m>=1, 3), got {f.shape}")
    if not np.issubdtype(f.dtype, np.integer):
        if not np.issubdtype(f.dtype, np.floating) or not np.all(f == np.round(f)):
            raise InputError(f"object {name!r}: faces must hold integer vertex indices")
    f = f.astype(np.int64)
    out = (f < 0) | (f >= len(v))
    if out.any():
        i = int(np.flatnonzero(out.any(axis=1))[0])
        raise InputError(f"object {name!r}: face {i} refers to vertex {tuple(f[i].tolist())} "
                         f"outside 0..{len(v) - 1}")
    return v, f


class Mesh:
    """A named triangle mesh with a material, or several (``material`` a sequence and
    ``face_materials`` the index of each face's material in it, as Blender's material slots).

    ``per_face`` keeps absorbed power per face (memory: faces × buckets × 8 bytes on the GPU);
    otherwise only the object's total is tallied. ``face_groups`` (an index per triangle) tallies
    triangles together, e.g. the triangles of one Blender polygon: per-face results then have one
    row per group (0 .. max index), with their exact joint error. ``measured=False`` makes a blocker:
    it absorbs and scatters light, but gets no tallies of its own (all blockers share one, so the
    ledger still closes), and the result has no figures for it.
    """

    def __init__(self, name, vertices, faces, material, per_face=False, face_materials=None, face_groups=None,
                 measured=True):
        v, f = checked_geometry(name, vertices, faces)
        self.name, self.vertices, self.faces = name, v, f
        materials = [material] if isinstance(material, Material) else list(material) \
            if isinstance(material, (list, tuple)) else [material]
        for m in materials:
            if not isinstance(m, Material):
                raise InputError(f"object {name!r}: material must be a greenflux.Material (or a list of them), "
                                 f"got {type(m).__name__}")
        if not materials:
            raise InputError(f"object {name!r}: give at least one material")
        if face_materials is None:
            if len(materials) > 1:
                raise InputError(f"object {name!r}: several materials need face_materials (an index per face)")
            face_materials = np.zeros(len(f), dtype=np.int64)
        fm = np.asarray(face_materials)
        if fm.shape != (len(f),) or not np.issubdtype(fm.dtype, np.integer) or fm.min() < 0 \
                or fm.max() >= len(materials):
            raise InputError(f"object {name!r}: face_materials must be {len(f)} integers in 0..{len(materials) - 1}")
        self.materials, self.face_materials = materials, fm.astype(np.int64)
        self.per_face = bool(per_face)
        self.measured = bool(measured)
        if self.per_face and not self.measured:
            raise InputError(f"object {name!r}: per_face needs measured=True")
        if face_groups is None:
            self.face_groups = np.arange(len(f), dtype=np.int64)
        else:
            g = np.asarray(face_groups)
            if g.shape != (len(f),) or not np.issubdtype(g.dtype, np.integer) or (len(g) and g.min() < 0):
                raise InputError(f"object {name!r}: face_groups must be {len(f)} integers >= 0 (a group per face)")
            self.face_groups = g.astype(np.int64)

    @property
    def face_result_count(self) -> int:
        """Rows of the per-face results: faces, or face groups when ``face_groups`` was given."""
        return int(self.face_groups.max()) + 1 if len(self.face_groups) else 0

    @property
    def material(self) -> Material:
        """The material of the first face (the only one of a single-material mesh)."""
        return self.materials[int(self.face_materials[0])]

    @material.setter
    def material(self, material: Material):
        """Give every face ``material``."""
        if not isinstance(material, Material):
            raise InputError(f"object {self.name!r}: material must be a greenflux.Material")
        self.materials, self.face_materials = [material], np.zeros(len(self.faces), dtype=np.int64)

    @property
    def triangles(self) -> np.ndarray:
        """(m, 3, 3) vertex coordinates of each face, m."""
        return self.vertices[self.faces]

    def face_areas_m2(self) -> np.ndarray:
        t = self.triangles
        return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)

    def __repr__(self):
        names = ", ".join(m.name for m in self.materials)
        return f"Mesh({self.name!r}, {len(self.faces)} faces, [{names}], per_face={self.per_face})"
