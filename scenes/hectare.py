"""A hectare of greenhouse crop as instances: a few plant models, tens of thousands of plants.

Plant models are synthetic (a stem and leaves of 8 × 4 quads each, curving, spiralling at 137.5°),
about 3000 triangles each (48 leaves); the field is rows of plants on a ground plane, each plant a rotated,
slightly scaled instance of one of the models. Sun and sky through ``sun_and_sky``.
"""

from __future__ import annotations

import math

import numpy as np

from ..core.optics.leaf_presets import leaf_preset
from ..core.optics.material import Material
from ..core.geometry.scene import Scene
from .primitives import grid_plane


def plant_model(seed: int, leaves: int = 48, height_m: float = 1.2):
    """(vertices, faces, face kinds 0 stem / 1 leaf): ~64 triangles per leaf plus a stem."""
    rng = np.random.default_rng(seed)
    verts, faces, kinds = [], [], []
    r = 0.008
    ring = [(r * math.cos(a), r * math.sin(a)) for a in np.linspace(0, 2 * math.pi, 7)[:-1]]
    for z in (0.0, height_m):
        verts += [(x, y, z) for x, y in ring]
    faces += [(i, (i + 1) % 6, 6 + (i + 1) % 6) for i in range(6)] + [(i, 6 + (i + 1) % 6, 6 + i) for i in range(6)]
    kinds += [0] * 12
    nu, nv = 8, 4
    for k in range(leaves):
        z = height_m * (0.15 + 0.8 * k / leaves)
        az = math.radians(137.5 * k) + rng.uniform(-0.2, 0.2)
        length, width = rng.uniform(0.18, 0.3), rng.uniform(0.06, 0.1)
        along = np.array([math.cos(az), math.sin(az), 0.0])
        across = np.array([-math.sin(az), math.cos(az), 0.0])
        base = len(verts)
        for i in range(nu + 1):
            s = i / nu
            droop = 0.25 * length * s * s  # the leaf bends down towards its tip
            centre = np.array([0.0, 0.0, z]) + along * (r + length * s) + np.array([0.0, 0.0, 0.3 * length * s - droop])
            half = 0.5 * width * math.sin(math.pi * min(0.95, 0.15 + s))
            for j in range(nv + 1):
                verts.append(tuple(centre + across * half * (2 * j / nv - 1)))
        for i in range(nu):
            for j in range(nv):
                a = base + i * (nv + 1) + j
                b, c, d = a + nv + 1, a + nv + 2, a + 1
                faces += [(a, b, c), (a, c, d)]
                kinds += [1, 1]
    return np.array(verts), np.array(faces), np.array(kinds)


def hectare_scene(plants: int = 20_000, models: int = 3, row_spacing_m: float = 1.0, lamps=()):
    """``plants`` instances of ``models`` plant models in rows on a ground plane (about 1 ha for
    20 000 plants at 0.5 m in rows 1 m apart), tomato leaves; ``lamps`` are added as given."""
    scene = Scene()
    leaf = leaf_preset("tomato").material("tomato leaf")
    stem = Material("stem", reflectance=0.1, transmittance=0.05)
    for m in range(models):
        v, f, kinds = plant_model(seed=m)
        scene.add_prototype(f"plant model {m}", v, f, [stem, leaf], face_materials=kinds)
    per_row = int(math.ceil(math.sqrt(plants * 2)))  # 0.5 m in a row, 1 m between rows: square field
    rows = int(math.ceil(plants / per_row))
    rng = np.random.default_rng(7)
    width, depth = per_row * 0.5, rows * row_spacing_m
    for i in range(plants):
        row, k = divmod(i, per_row)
        a, s = rng.uniform(0, 2 * math.pi), rng.uniform(0.85, 1.15)
        m = np.eye(4)
        m[:3, :3] = s * np.array([[math.cos(a), -math.sin(a), 0], [math.sin(a), math.cos(a), 0], [0, 0, 1.0]])
        m[:3, 3] = (k * 0.5 - width / 2 + 0.25, row * row_spacing_m - depth / 2 + 0.5, 0.0)
        scene.add_instance(f"plant {i}", f"plant model {i % models}", m)
    gv, gf = grid_plane(width + 2.0, depth + 2.0, 20, 20, z_m=-0.001)
    scene.add_mesh("ground", gv, gf, Material("soil", reflectance=0.15), per_face=True)
    for lamp in lamps:
        scene.add_lamp(lamp)
    return scene
