"""Instances: many copies of a few shared meshes (prototypes), each with its own placement and tallies.

A hectare of tomato has tens of thousands of plants built from a handful of plant models. A
prototype holds a model's triangles and materials once, in its own frame; an instance places it
with an affine transform (rotation, scale, shear, translation: world = M · local + t) and gets its
own tally row (each plant's absorbed power), per face too when asked. GPU memory then grows with
the unique triangles plus a few dozen bytes per instance (gpu/instancing.py), not with the plant
count.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .mesh import Mesh


def affine(transform, name) -> np.ndarray:
    """A checked (4, 4) affine matrix from a 4 × 4 or 3 × 4 array (last row 0 0 0 1), invertible."""
    m = np.asarray(transform, dtype=np.float64)
    if m.shape == (3, 4):
        m = np.vstack([m, [0.0, 0.0, 0.0, 1.0]])
    if m.shape != (4, 4) or not np.all(np.isfinite(m)):
        raise InputError(f"instance {name!r}: transform must be a finite 4 × 4 (or 3 × 4) matrix, got shape {m.shape}")
    if not np.allclose(m[3], [0.0, 0.0, 0.0, 1.0]):
        raise InputError(f"instance {name!r}: transform must be affine (last row 0 0 0 1), got {m[3]}")
    det = np.linalg.det(m[:3, :3])
    scale = np.abs(m[:3, :3]).max()
    if not abs(det) > 1e-12 * max(scale, 1e-300) ** 3:
        raise InputError(f"instance {name!r}: transform is singular (determinant {det:g}): it flattens the mesh")
    return m


def transformed_box(lo, hi, transform) -> tuple[np.ndarray, np.ndarray]:
    """AABB of the 8 corners of box (lo, hi) under the affine ``transform`` (4 × 4): exact for
    translations and axis-aligned scales, a little larger under rotation."""
    corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
    v = corners @ transform[:3, :3].T + transform[:3, 3]
    return v.min(axis=0), v.max(axis=0)


def prototype_box(mesh: Mesh) -> tuple[np.ndarray, np.ndarray]:
    """Bounds of the vertices a prototype's faces use, cached on the mesh."""
    box = getattr(mesh, "_box_cache", None)
    if box is None:
        v = mesh.vertices[np.unique(mesh.faces)]
        box = mesh._box_cache = (v.min(axis=0), v.max(axis=0))
    return box


class Instance:
    """One placed copy of ``prototype`` (a :class:`~greenflux.core.geometry.mesh.Mesh` in its own frame)."""

    def __init__(self, name, prototype: Mesh, transform, per_face=False, measured=True):
        if not isinstance(name, str) or not name:
            raise InputError(f"instance name must be a non-empty string, got {name!r}")
        self.name, self.prototype = name, prototype
        self.transform = affine(transform, name)
        self.per_face, self.measured = bool(per_face), bool(measured)
        if self.per_face and not self.measured:
            raise InputError(f"instance {name!r}: per_face needs measured=True")

    @property
    def face_result_count(self) -> int:
        return self.prototype.face_result_count

    @property
    def triangles(self) -> np.ndarray:
        """(m, 3, 3) world coordinates of the instance's faces, m (computed on demand)."""
        t = self.prototype.triangles
        return t @ self.transform[:3, :3].T + self.transform[:3, 3]

    def face_areas_m2(self) -> np.ndarray:
        """World area of each face: a face's area scales by |det M| · |M^-T n| for unit normal n
        (exact for any affine map), from the prototype's cached 2 × area × n."""
        cross = getattr(self.prototype, "_cross_cache", None)
        if cross is None:
            t = self.prototype.triangles
            cross = self.prototype._cross_cache = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
        m = self.transform[:3, :3]
        return 0.5 * np.linalg.norm(cross @ np.linalg.inv(m), axis=1) * abs(np.linalg.det(m))

    def bounds(self) -> tuple[np.ndarray, np.ndarray]:
        """World AABB of the transformed corners of the prototype's box (transformed_box)."""
        return transformed_box(*prototype_box(self.prototype), self.transform)

    def __repr__(self):
        return f"Instance({self.name!r} of {self.prototype.name!r})"
