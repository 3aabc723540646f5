"""The greenhouse compartment's geometry, bpy-free: the one description that the Blender demo
(``python -m greenflux demo``, apps/demo_greenhouse.py), the core scene (scenes/greenhouse.py) and
the sweep cases (scenes/sweep_cases.py) all build from.

Metres, z up: a 6 × 4 m floor, two benches (4 × 1.2 m tops at 0.8 m) carrying two rows of six
simple plants each (a stem and eight leaf quads), and four 1.0 × 0.2 m LED bars 1.6 m above the
benches (150 W radiant each, CIE LED-B3 white spectrum). The optical constants are illustrative,
not measured: leaves reflect 10 % and transmit 5 % (grey), stems reflect 10 %, the floor 20 %, the
bench tops 30 %. Meshes are (vertices, faces) with faces as vertex-index tuples (quads).
"""

from __future__ import annotations

import math

import numpy as np

FLOOR_SIZE_M, FLOOR_CELL_M, FLOOR_R = (6.0, 4.0), 0.25, 0.2
BENCH_SIZE_M, BENCH_HEIGHT_M, BENCH_THICKNESS_M, BENCH_R = (4.0, 1.2), 0.8, 0.04, 0.3
BENCH_Y_M = (-1.0, 1.0)
LEAF_R, LEAF_T, STEM_R = 0.10, 0.05, 0.10  # illustrative constants (see the docstring)
ROWS_PER_BENCH, PLANTS_PER_ROW, PLANT_HEIGHT_M, LEAVES = 2, 6, 0.45, 8
LAMP_HEIGHT_M, LAMP_SIZE_M, LAMP_POWER_W, LAMP_SPECTRUM = 2.4, (1.0, 0.2), 150.0, "CIE LED-B3"
LAMP_XY_M = ((-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0))


def quad_grid(size_m, nx, ny):
    """A flat nx × ny grid of quads, size_m = (width, depth), centred on the origin at z = 0, normals up."""
    (w, d) = size_m
    xs, ys = np.linspace(-w / 2, w / 2, nx + 1), np.linspace(-d / 2, d / 2, ny + 1)
    vertices = [(x, y, 0.0) for y in ys for x in xs]
    faces = [(j * (nx + 1) + i, j * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i)
             for j in range(ny) for i in range(nx)]
    return vertices, faces


def floor_grid():
    (w, d), cell = FLOOR_SIZE_M, FLOOR_CELL_M
    return quad_grid(FLOOR_SIZE_M, int(round(w / cell)), int(round(d / cell)))


def box(centre, size):
    """A closed box with outward (counter-clockwise seen from outside) quads."""
    c, h = np.asarray(centre, float), 0.5 * np.asarray(size, float)
    corners = [c + h * np.array([sx, sy, sz]) for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return corners, faces


def bench(y):
    """Top slab and four legs as one closed mesh (disjoint boxes)."""
    (w, d), t, top = BENCH_SIZE_M, BENCH_THICKNESS_M, BENCH_HEIGHT_M
    parts = [box((0.0, y, top - t / 2), (w, d, t))]
    leg_h = top - t
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(box((sx * (w / 2 - 0.1), y + sy * (d / 2 - 0.1), leg_h / 2), (0.05, 0.05, leg_h)))
    vertices, faces = [], []
    for v, f in parts:
        faces += [tuple(i + len(vertices) for i in face) for face in f]
        vertices += v
    return vertices, faces


def plant(rng):
    """A square stem (four side quads) and leaf quads spiralling up at 137.5°, tilted up 30°.
    Returns vertices (plant base at the origin), faces, and the material index of each face
    (0 stem, 1 leaf)."""
    r, h = 0.006, PLANT_HEIGHT_M
    vertices = [(sx * r, sy * r, z) for z in (0.0, h) for sx, sy in ((-1, -1), (1, -1), (1, 1), (-1, 1))]
    faces = [(i, (i + 1) % 4, (i + 1) % 4 + 4, i + 4) for i in range(4)]
    kinds = [0] * 4
    for k in range(LEAVES):
        z = h * (0.3 + 0.65 * k / (LEAVES - 1))
        azimuth = math.radians(137.5 * k) + rng.uniform(-0.2, 0.2)
        length, width, tilt = 0.2 * rng.uniform(0.85, 1.15), 0.07, math.radians(30.0)
        along = np.array([math.cos(azimuth) * math.cos(tilt), math.sin(azimuth) * math.cos(tilt), math.sin(tilt)])
        across = np.array([-math.sin(azimuth), math.cos(azimuth), 0.0]) * width / 2
        base = np.array([0.0, 0.0, z]) + along * r
        tip = base + along * length
        first = len(vertices)
        vertices += [tuple(base - across), tuple(base + across), tuple(tip + across), tuple(tip - across)]
        faces.append((first, first + 3, first + 2, first + 1))  # normal up, towards the lamps
        kinds.append(1)
    return vertices, faces, kinds
