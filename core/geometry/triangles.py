"""Exact geometric quantities used as analytic truth (and by sensors)."""

from __future__ import annotations

import numpy as np


def triangle_solid_angle_sr(triangles: np.ndarray, point) -> np.ndarray:
    """Solid angle (sr) of each triangle seen from ``point``: Van Oosterom & Strackee (1983),
    IEEE Trans. Biomed. Eng. 30(2):125-126. ∫ cos θ / r² dA over the triangle equals this, so a
    point source of intensity I (W/sr) delivers exactly I · Ω to it."""
    r = np.asarray(triangles, dtype=np.float64) - np.asarray(point, dtype=np.float64)
    a, b, c = r[:, 0], r[:, 1], r[:, 2]
    la, lb, lc = (np.linalg.norm(x, axis=1) for x in (a, b, c))
    numerator = np.abs(np.einsum("ij,ij->i", a, np.cross(b, c)))
    denominator = (la * lb * lc + np.einsum("ij,ij->i", a, b) * lc + np.einsum("ij,ij->i", a, c) * lb
                   + np.einsum("ij,ij->i", b, c) * la)
    return 2.0 * np.arctan2(numerator, denominator)


def triangle_areas_m2(triangles: np.ndarray) -> np.ndarray:
    t = np.asarray(triangles, dtype=np.float64)
    return 0.5 * np.linalg.norm(np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0]), axis=1)


def triangle_midpoint_rule(n: int) -> np.ndarray:
    """Barycentric (a, b) of the centroids of the n² congruent sub-triangles of a triangle.

    Averaging a function over these points integrates it over the triangle with O(1/n²) error
    (composite centroid rule); point p = v0 + a (v1 - v0) + b (v2 - v0).
    """
    i, j = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    up = i + j <= n - 1
    down = i + j <= n - 2
    a = np.concatenate([(i[up] + 1 / 3), (i[down] + 2 / 3)]) / n
    b = np.concatenate([(j[up] + 1 / 3), (j[down] + 2 / 3)]) / n
    return np.stack([a, b], axis=1)


class GeometryWarning(UserWarning):
    """Geometry that traces, but not as the user probably meant (e.g. zero-area faces)."""


# The ray test's least |determinant| (shaders/bvh.glsl intersect_triangle): |det| = |d · (e1 × e2)|
# is at most twice the face's area, so a face with 2A below it is never hit from any direction.
MIN_RAY_DETERMINANT = 1e-30


def zero_area_faces(triangles: np.ndarray) -> np.ndarray:
    """Indices of faces that have no area as the GPU stores them: edges v1 - v0 and v2 - v0 in
    float32 (gpu/packing.py) whose cross product, twice the area, is below the ray test's least
    determinant: repeated vertices, points on a line, slivers thinner than float32 resolves at
    their size, and faces of under 5e-31 m².

    Such faces can never be hit and absorb nothing; they are reported, not removed, so face
    indices stay those of the user's mesh. Products of float32 numbers are exact in float64, so
    the cross product of the stored edges is exact up to one rounding. A needle (a vertex 1e20 m
    away) or a low cap is a real face, however small its area is next to its longest edge squared
    (what an earlier test flagged).
    """
    t = np.asarray(triangles, dtype=np.float64)
    e1 = (t[:, 1] - t[:, 0]).astype(np.float32).astype(np.float64)
    e2 = (t[:, 2] - t[:, 0]).astype(np.float32).astype(np.float64)
    return np.flatnonzero(np.linalg.norm(np.cross(e1, e2), axis=1) < MIN_RAY_DETERMINANT)
