"""``python -m greenflux demo``: a small greenhouse compartment built with bpy, traced, reported.

Scene (metres; z up): a 6 × 4 m floor, two benches (4 × 1.2 m tops at 0.8 m) carrying two rows of
six simple plants each (a stem and eight leaf quads), and four 1.0 × 0.2 m LED bars 1.6 m above the
benches (area lights, 150 W radiant each, CIE LED-B3 white spectrum). The optical constants are
illustrative, not measured: leaves reflect 10 % and transmit 5 % (grey), stems reflect 10 %, the
floor 20 %, the bench tops 30 %. Plants and floor are measured per face, the benches per object.

The .blend (with the results stored in it), results.json/csv and one chart per object are left in
the output folder. Bench-top PPFD is estimated from the absorbed PAR photons: the tops are grey
and opaque, so incident = absorbed / (1 - R), averaged over the top's area.
"""

from __future__ import annotations

import math
import os
import sys
from pathlib import Path

import numpy as np

FLOOR_SIZE_M, FLOOR_CELL_M, FLOOR_R = (6.0, 4.0), 0.25, 0.2
BENCH_SIZE_M, BENCH_HEIGHT_M, BENCH_THICKNESS_M, BENCH_R = (4.0, 1.2), 0.8, 0.04, 0.3
BENCH_Y_M = (-1.0, 1.0)
LEAF_R, LEAF_T, STEM_R = 0.10, 0.05, 0.10  # illustrative constants (see the docstring)
ROWS_PER_BENCH, PLANTS_PER_ROW, PLANT_HEIGHT_M, LEAVES = 2, 6, 0.45, 8
LAMP_HEIGHT_M, LAMP_SIZE_M, LAMP_POWER_W, LAMP_SPECTRUM = 2.4, (1.0, 0.2), 150.0, "CIE LED-B3"
LAMP_XY_M = ((-1.0, -1.0), (1.0, -1.0), (-1.0, 1.0), (1.0, 1.0))


def _grey_material(bpy, name, reflectance, transmittance=0.0, colour=(0.5, 0.5, 0.5)):
    mat = bpy.data.materials.new(name)
    mat.diffuse_color = (*colour, 1.0)
    mat.greenflux.source = "GREY"
    mat.greenflux.reflectance, mat.greenflux.transmittance = reflectance, transmittance
    return mat


def _mesh_object(bpy, name, vertices, faces, materials, measure, material_indices=None):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(map(float, v)) for v in vertices], [], [tuple(map(int, f)) for f in faces])
    for mat in materials:
        mesh.materials.append(mat)
    if material_indices is not None:
        mesh.polygons.foreach_set("material_index", np.asarray(material_indices, dtype=np.int32))
    mesh.update()
    obj = bpy.data.objects.new(name, mesh)
    obj.greenflux.measure = measure
    bpy.context.scene.collection.objects.link(obj)
    return obj


def _floor_grid():
    (w, d), cell = FLOOR_SIZE_M, FLOOR_CELL_M
    nx, ny = int(round(w / cell)), int(round(d / cell))
    xs, ys = np.linspace(-w / 2, w / 2, nx + 1), np.linspace(-d / 2, d / 2, ny + 1)
    vertices = [(x, y, 0.0) for y in ys for x in xs]
    faces = [(j * (nx + 1) + i, j * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i + 1, (j + 1) * (nx + 1) + i)
             for j in range(ny) for i in range(nx)]
    return vertices, faces


def _box(centre, size):
    """A closed box with outward (counter-clockwise seen from outside) quads."""
    c, h = np.asarray(centre, float), 0.5 * np.asarray(size, float)
    corners = [c + h * np.array([sx, sy, sz]) for sz in (-1, 1) for sy in (-1, 1) for sx in (-1, 1)]
    faces = [(0, 2, 3, 1), (4, 5, 7, 6), (0, 1, 5, 4), (2, 6, 7, 3), (0, 4, 6, 2), (1, 3, 7, 5)]
    return corners, faces


def _bench(y):
    """Top slab and four legs as one closed mesh (disjoint boxes)."""
    (w, d), t, top = BENCH_SIZE_M, BENCH_THICKNESS_M, BENCH_HEIGHT_M
    parts = [_box((0.0, y, top - t / 2), (w, d, t))]
    leg_h = top - t
    for sx in (-1, 1):
        for sy in (-1, 1):
            parts.append(_box((sx * (w / 2 - 0.1), y + sy * (d / 2 - 0.1), leg_h / 2), (0.05, 0.05, leg_h)))
    vertices, faces = [], []
    for v, f in parts:
        faces += [tuple(i + len(vertices) for i in face) for face in f]
        vertices += v
    return vertices, faces


def _plant(rng):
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


def build_scene(bpy, photons, seed):
    """Build the compartment in the current (empty) file; return the names of the bench objects."""
    scene = bpy.context.scene
    scene.unit_settings.system, scene.unit_settings.scale_length = "METRIC", 1.0
    props = scene.greenflux
    props.photons, props.seed, props.max_depth = photons, seed, 10
    floor_mat = _grey_material(bpy, "Floor (R 0.2)", FLOOR_R)
    bench_mat = _grey_material(bpy, "Bench top (R 0.3)", BENCH_R, colour=(0.6, 0.6, 0.6))
    stem_mat = _grey_material(bpy, "Stem (R 0.1)", STEM_R, colour=(0.2, 0.4, 0.1))
    leaf_mat = _grey_material(bpy, "Leaf (R 0.1, T 0.05)", LEAF_R, LEAF_T, colour=(0.1, 0.5, 0.1))
    _mesh_object(bpy, "Floor", *_floor_grid(), [floor_mat], "FACE")
    benches = []
    rng = np.random.default_rng(seed)
    for b, y in enumerate(BENCH_Y_M, start=1):
        benches.append(_mesh_object(bpy, f"Bench {b}", *_bench(y), [bench_mat], "OBJECT").name)
        for row in range(ROWS_PER_BENCH):
            row_y = y + (row - (ROWS_PER_BENCH - 1) / 2) * 0.5
            for p in range(PLANTS_PER_ROW):
                x = (p - (PLANTS_PER_ROW - 1) / 2) * (BENCH_SIZE_M[0] / PLANTS_PER_ROW)
                v, f, kinds = _plant(rng)
                # Own mesh per plant: per-face results can only be written to unshared meshes.
                obj = _mesh_object(bpy, f"Plant B{b}R{row + 1}P{p + 1}", v, f, [stem_mat, leaf_mat], "FACE", kinds)
                obj.location = (x, row_y, BENCH_HEIGHT_M)
                obj.rotation_euler[2] = float(rng.uniform(0.0, 2.0 * math.pi))
    for i, (x, y) in enumerate(LAMP_XY_M, start=1):
        light = bpy.data.lights.new(f"LED bar {i}", "AREA")
        light.shape, light.size, light.size_y = "RECTANGLE", *LAMP_SIZE_M
        light.energy = LAMP_POWER_W
        light.greenflux.power_mode, light.greenflux.power_w = "RADIANT", LAMP_POWER_W
        light.greenflux.spectrum_source, light.greenflux.spectrum_preset = "PRESET", LAMP_SPECTRUM
        lamp = bpy.data.objects.new(f"LED bar {i}", light)
        lamp.location = (x, y, LAMP_HEIGHT_M)  # an area light emits along its local -z: down
        scene.collection.objects.link(lamp)
    camera = bpy.data.objects.new("Camera", bpy.data.cameras.new("Camera"))
    camera.location, camera.rotation_euler = (5.5, -5.0, 4.0), (math.radians(60), 0.0, math.radians(48))
    scene.collection.objects.link(camera)
    scene.camera = camera
    return benches


def bench_top_ppfd(result, bench_name) -> float:
    """Incident PPFD (µmol m⁻² s⁻¹, PAR) on a bench top, estimated as absorbed PAR photons /
    (1 - R) / top area; the legs and slab sides get a few per cent of the light, so this is an
    upper estimate."""
    from ..core.plant.par import par_photon_flux_umol_s
    absorbed = float(par_photon_flux_umol_s(result.grid, result.absorbed(bench_name)))
    return absorbed / (1.0 - BENCH_R) / (BENCH_SIZE_M[0] * BENCH_SIZE_M[1])


def main(out_dir="out/demo", photons=2 * 10**6, seed=1, progress=True) -> int:
    """Build, save, trace (with results written into the .blend, saved again), report."""
    import bpy

    from .. import register, unregister
    from .batch import BatchInputError, measured, summary, trace_current
    from ..core.errors import GreenFluxError

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    blend = out / "greenhouse.blend"
    bpy.ops.wm.read_factory_settings(use_empty=True)
    registered = not hasattr(bpy.types.Scene, "greenflux")
    if registered:
        register()
    try:
        benches = build_scene(bpy, photons, seed)
        bpy.ops.wm.save_as_mainfile(filepath=str(blend.resolve()))
        scene = bpy.context.scene
        print(f"GreenFlux demo: greenhouse compartment, {len(scene.objects)} objects, "
              f"{photons:.3g} photons", file=sys.stderr)
        try:
            result, exp, paths = trace_current(scene, out, save=True, progress=progress, source=str(blend))
        except (BatchInputError, GreenFluxError) as e:  # a bad edit of the constants, no GL context
            print(f"greenflux demo: {e}", file=sys.stderr)
            return 2 if isinstance(e, BatchInputError) else 1
    finally:
        if registered:
            unregister()
    t = result.timings
    print(f"GreenFlux demo: greenhouse compartment ({len(exp.objects)} meshes, "
          f"{exp.scene.triangle_count} triangles, {len(exp.scene.lamps)} LED bars of {LAMP_POWER_W:g} W), "
          f"{result.photons:.3g} photons, {result.grid.n_buckets} buckets")
    print(f"device: {result.device} | {len(os.sched_getaffinity(0))} CPU cores")
    print(f"spectral strategy: {result.spectral_strategy}; traced in {t['trace_s']:.2f} s: "
          f"{result.photons / t['trace_s']:.3g} photons/s, {result.segments / t['trace_s']:.3g} ray segments/s")
    print(summary(result, measured(exp)))
    for name in benches:
        print(f"incident PPFD on the top of {name}: about {bench_top_ppfd(result, name):.0f} µmol m⁻² s⁻¹ "
              f"(from absorbed PAR, R = {BENCH_R})")
    print(f"saved {blend} (results stored: open it in Blender), {paths['json'].name}, {paths['csv'].name} "
          f"and {len(paths['charts'])} spectrum charts in {out}")
    return 0
