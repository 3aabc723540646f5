"""Triangle meshes of simple shapes (metres), for test scenes, benchmarks and demos.

Each function returns ``(vertices (n,3) float64, faces (m,3) int64)`` with faces wound so their
normals (right-hand rule) point outward, or up for planes.
"""

from __future__ import annotations

import numpy as np


def grid_plane(width_m: float, depth_m: float, nx: int, ny: int, z_m: float = 0.0, centre=(0.0, 0.0)):
    """A horizontal rectangle of nx × ny quads (2 triangles each), normal +z."""
    xs = np.linspace(-width_m / 2, width_m / 2, nx + 1) + centre[0]
    ys = np.linspace(-depth_m / 2, depth_m / 2, ny + 1) + centre[1]
    X, Y = np.meshgrid(xs, ys, indexing="ij")
    vertices = np.stack([X.ravel(), Y.ravel(), np.full(X.size, z_m)], axis=1)
    i, j = np.meshgrid(np.arange(nx), np.arange(ny), indexing="ij")
    a = (i * (ny + 1) + j).ravel()
    b, c, d = a + (ny + 1), a + (ny + 2), a + 1
    faces = np.concatenate([np.stack([a, b, c], 1), np.stack([a, c, d], 1)])
    return vertices, faces


def box(size_m=(1.0, 1.0, 1.0), centre=(0.0, 0.0, 0.0), inward=False):
    """An axis-aligned box of 12 triangles; ``inward`` flips normals to face the inside."""
    sx, sy, sz = (np.asarray(size_m, dtype=np.float64) / 2)
    corners = np.array([[x, y, z] for x in (-sx, sx) for y in (-sy, sy) for z in (-sz, sz)]) + centre
    quads = [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)]
    faces = []
    for a, b, c, d in quads:
        faces += [(a, b, c), (a, c, d)]
    faces = np.array(faces, dtype=np.int64)
    return corners, (faces[:, ::-1] if inward else faces)


def icosphere(radius_m: float = 1.0, subdivisions: int = 3, centre=(0.0, 0.0, 0.0), inward=False):
    """Geodesic sphere: an icosahedron split ``subdivisions`` times (20 · 4^s faces), on the sphere."""
    t = (1.0 + 5.0 ** 0.5) / 2.0
    v = [(-1, t, 0), (1, t, 0), (-1, -t, 0), (1, -t, 0), (0, -1, t), (0, 1, t),
         (0, -1, -t), (0, 1, -t), (t, 0, -1), (t, 0, 1), (-t, 0, -1), (-t, 0, 1)]
    f = [(0, 11, 5), (0, 5, 1), (0, 1, 7), (0, 7, 10), (0, 10, 11), (1, 5, 9), (5, 11, 4), (11, 10, 2),
         (10, 7, 6), (7, 1, 8), (3, 9, 4), (3, 4, 2), (3, 2, 6), (3, 6, 8), (3, 8, 9), (4, 9, 5),
         (2, 4, 11), (6, 2, 10), (8, 6, 7), (9, 8, 1)]
    vertices = [np.array(p, dtype=np.float64) / np.linalg.norm(p) for p in v]
    faces = f
    for _ in range(subdivisions):
        cache, new = {}, []

        def midpoint(a, b):
            key = (min(a, b), max(a, b))
            if key not in cache:
                m = vertices[a] + vertices[b]
                vertices.append(m / np.linalg.norm(m))
                cache[key] = len(vertices) - 1
            return cache[key]

        for a, b, c in faces:
            ab, bc, ca = midpoint(a, b), midpoint(b, c), midpoint(c, a)
            new += [(a, ab, ca), (b, bc, ab), (c, ca, bc), (ab, bc, ca)]
        faces = new
    vertices = np.array(vertices) * radius_m + np.asarray(centre, dtype=np.float64)
    faces = np.array(faces, dtype=np.int64)
    return vertices, (faces[:, ::-1] if inward else faces)


def cylinder(radius_m: float, height_m: float, segments: int = 32, centre=(0.0, 0.0, 0.0), caps=True,
             inward=False):
    """A z-axis cylinder from centre.z - h/2 to centre.z + h/2, with optional end caps."""
    a = np.linspace(0.0, 2 * np.pi, segments, endpoint=False)
    ring = np.stack([radius_m * np.cos(a), radius_m * np.sin(a)], axis=1)
    lo = np.column_stack([ring, np.full(segments, -height_m / 2)])
    hi = np.column_stack([ring, np.full(segments, height_m / 2)])
    vertices = [lo, hi]
    i = np.arange(segments)
    j = (i + 1) % segments
    faces = [np.stack([i, j, j + segments], 1), np.stack([i, j + segments, i + segments], 1)]
    if caps:
        vertices.append(np.array([[0.0, 0.0, -height_m / 2], [0.0, 0.0, height_m / 2]]))
        c0, c1 = 2 * segments, 2 * segments + 1
        faces += [np.stack([np.full(segments, c0), j, i], 1),
                  np.stack([np.full(segments, c1), i + segments, j + segments], 1)]
    vertices = np.concatenate(vertices) + np.asarray(centre, dtype=np.float64)
    faces = np.concatenate(faces).astype(np.int64)
    return vertices, (faces[:, ::-1] if inward else faces)
