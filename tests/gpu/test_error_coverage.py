"""Do the reported standard errors cover the truth at the stated rate, under the default
(stratified) emission, for every emitter whose emission is stratified?

Each emitter lights a black plane (and, for the point lamp, a sensor grid) whose per-face power is
known exactly or by fine quadrature; the scene is traced with many seeds at the default settings
(stratified, 16 batches). Per face, per object and per sensor cell, z = (estimate - truth) / error
is Student-t with batches - 1 degrees of freedom when the errors are honest, so the fraction of
|z| < 2 must be P(|t_15| < 2) = 0.936 and the mean z² must be 15/13.

The seed is the independent unit. Faces of one seed are not independent under stratified
emission: every face shares each batch's scrambling of the Sobol' points, so their errors may
be correlated. So each seed gives one fraction and one mean z², and their averages
over the seeds are held to the expected values within 4 standard errors of that average (the
standard error from the seeds' own scatter); and the scatter of Σ z² over the seeds must be that
of independent figures. With the random digital shift used before (shaders/rng.glsl), the faces'
errors in a batch moved together: over 100 seeds of tests/gpu/test_inverse_square.py's point lamp,
Σ z² over 128 faces scattered with a standard deviation of 40-43 against 19 for independent
faces, and one face was 6.4 standard errors off in 30 seeds.
"""

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_midpoint_rule, triangle_solid_angle_sr
from greenflux.core.light.lamp_presets import lamp_preset
from greenflux.scenes.primitives import box, grid_plane

SEEDS = range(500, 548)
BATCHES = 16                          # the default of gf.trace
PHOTONS = 120_000
NU = BATCHES - 1
MEAN_Z2 = NU / (NU - 2)               # E[t²] for t with NU degrees of freedom
INSIDE_2 = 1.0 - 2.0 * stats.t.sf(2.0, NU)


def plane(scene, size=6.0, n=6, z=0.0):
    v, f = grid_plane(size, size, n, n, z_m=z)
    scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    return v[f]


def _face_points(tris, n=12):
    """Quadrature points (faces, n², 3) and weights (faces, n²) integrating over each triangle."""
    ab = triangle_midpoint_rule(n)
    e1, e2 = tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    points = tris[:, None, 0] + ab[None, :, :1] * e1[:, None] + ab[None, :, 1:] * e2[:, None]
    area = 0.5 * np.linalg.norm(np.cross(e1, e2), axis=1)
    return points, np.repeat(area[:, None] / len(ab), len(ab), axis=1)


def point_scene():
    lamp = gf.PointLamp((0.3, -0.2, 2.0), power=500.0)
    scene = gf.Scene()
    tris = plane(scene)
    sv, sf = grid_plane(1.6, 1.6, 4, 4, z_m=0.6, centre=(0.2, 0.1))
    scene.add_sensor("sensor", sv, sf)
    scene.add_lamp(lamp)
    intensity = 500.0 / (4 * np.pi)
    return scene, {"plane": intensity * triangle_solid_angle_sr(tris, lamp.position),
                   "sensor": intensity * triangle_solid_angle_sr(sv[sf], lamp.position)}


def spot_scene():
    """A hard-edged spot whose whole cone lands inside the plane: the faces entirely inside."""
    lamp = gf.SpotLamp((0.0, 0.0, 3.0), (0.0, 0.0, -1.0), half_angle=40.0, power=800.0)
    scene = gf.Scene()
    tris = plane(scene, size=7.0, n=7)
    scene.add_lamp(lamp)
    cos_to_vertices = 3.0 / np.linalg.norm(tris - lamp.position, axis=2)
    inside = np.all(cos_to_vertices >= lamp.cos_outer, axis=1)
    truth = 800.0 / (2 * np.pi * (1 - lamp.cos_outer)) * triangle_solid_angle_sr(tris, lamp.position)
    return scene, {"plane": np.where(inside, truth, np.nan)}


def sun_scene():
    """A vertical beam of 400 W/m²: each face of the horizontal plane gets E × area exactly."""
    scene = gf.Scene()
    tris = plane(scene)
    scene.add_lamp(gf.SunLamp((0.0, 0.0, -1.0), irradiance=400.0))
    area = 0.5 * np.linalg.norm(np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]), axis=1)
    # The beam's origins are an affine image of the Sobol' square, so the two triangles of a quad
    # are images of the two halves of a parallelogram: a point of the net falls in one or the
    # other, their errors are opposite, and Σ z² over the faces is not a sum of independent terms
    # (its spread over the seeds was 1.57 times that of independent faces, 5.6 times before
    # Owen scrambling). Coverage is checked per face all the same.
    return scene, {"plane": 400.0 * area, "beam_covers_plane": True, "correlated_faces": True}


def area_scene():
    """A 0.8 × 0.5 m Lambertian rectangle 1.5 m up, facing down: per face, the double integral of
    L cos θ cos θ' / r² over lamp and face (12 × 12 points on the lamp, 144 per face)."""
    w, h, power, at = 0.8, 0.5, 300.0, np.array([0.2, 0.0, 1.5])
    scene = gf.Scene()
    tris = plane(scene)
    scene.add_lamp(gf.AreaLamp(at, (0.0, 0.0, -1.0), power, size=(w, h)))
    u = (np.arange(12) + 0.5) / 12 - 0.5
    lx, ly = np.meshgrid(at[0] + w * u, at[1] + h * u)
    lamp_points = np.stack([lx.ravel(), ly.ravel(), np.full(lx.size, at[2])], axis=1)
    radiance = power / (np.pi * w * h)
    points, weights = _face_points(tris)
    ray = points[:, :, None, :] - lamp_points[None, None]          # lamp -> face
    r2 = np.sum(ray**2, axis=-1)
    cos2 = (ray[..., 2] ** 2) / r2                                  # both planes horizontal
    truth = radiance * np.sum(cos2 / r2 * weights[:, :, None], axis=(1, 2)) * (w * h / lamp_points.shape[0])
    return scene, {"plane": truth}


def photometric_scene():
    """A lamp preset's candela table over the plane: per face, PPF-scaled I(C, γ) cos θ / r²
    integrated over the face (luminaire frame: nadir −z, C0 along +x)."""
    preset = lamp_preset("led_white_toplight")
    at = np.array([0.1, -0.3, 2.2])
    scene = gf.Scene()
    tris = plane(scene)
    lamp = preset.lamp(tuple(at))
    scene.add_lamp(lamp)
    points, weights = _face_points(tris)
    ray = points - at
    r = np.linalg.norm(ray, axis=-1)
    c = np.degrees(np.arctan2(ray[..., 1], ray[..., 0])) % 360.0
    gamma = np.degrees(np.arccos(np.clip(-ray[..., 2] / r, -1.0, 1.0)))
    grid = gf.SpectralGrid(300, 800, 5)
    intensity = lamp.intensity_w_sr(c.ravel(), gamma.ravel(), grid).reshape(c.shape)  # W/sr, all buckets
    return scene, {"plane": np.sum(intensity * np.abs(ray[..., 2]) / r**3 * weights, axis=1)}


def sky_scene():
    """A uniform sky over a black cube that is its own bounding box: each top triangle gets the
    horizontal irradiance × area, each side triangle half of it."""
    dhi = 150.0
    scene = gf.Scene()
    v, f = box((2.0, 2.0, 2.0), centre=(0.0, 0.0, 1.0))
    scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(gf.SkyLamp("uniform", dhi))
    tris = v[f]
    normal = np.cross(tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0])
    area = 0.5 * np.linalg.norm(normal, axis=1)
    nz = normal[:, 2] / (2 * area)
    truth = np.where(nz > 0.5, dhi * area, np.where(np.abs(nz) < 0.5, 0.5 * dhi * area, np.nan))  # bottom: 0
    return scene, {"plane": truth}


EMITTERS = {"point": point_scene, "spot": spot_scene, "sun": sun_scene, "area": area_scene,
            "photometric": photometric_scene, "sky": sky_scene}


def seed_figures(res, truths):
    """z of every face (with a truth), of the object total and of every sensor cell."""
    out = {}
    face_truth = truths["plane"]
    known = np.isfinite(face_truth)
    got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
    out["face"] = ((got - face_truth) / err)[known]
    # (a sun's beam lands (nearly) wholly on the plane: its total is no random figure to cover)
    if known.all() and not truths.get("beam_covers_plane"):
        out["object"] = np.array([(res.total("plane") - face_truth.sum()) / res.total_stderr("plane")])
    if "sensor" in truths:
        # PPFD per cell and its own error. The light is the lamp's alone (black plane), so PPFD per
        # W of irradiance is one constant of the spectrum: the truth in W scales to PPFD with it.
        watts = res.incident_w("sensor").sum(axis=1)
        ppfd = res.ppfd("sensor")
        per_w = ppfd / watts
        assert np.allclose(per_w, per_w[0], rtol=1e-9)
        out["sensor cell"] = (ppfd - truths["sensor"] * per_w[0]) / res.ppfd_stderr("sensor")
    return out


def check_coverage(per_seed, label, independent=True):
    """Seed-level averages of the fraction |z| < 2 and of the mean z² against Student-t's."""
    inside = np.array([np.mean(np.abs(z) < 2.0) for z in per_seed])
    mean_z2 = np.array([np.mean(z**2) for z in per_seed])
    n = len(per_seed)
    rows = []
    for name, values, expected in (("fraction |z|<2", inside, INSIDE_2), ("mean z²", mean_z2, MEAN_Z2)):
        # a single figure per seed (the object total) has no scatter of its own to lean on:
        # its standard error comes from the t distribution itself
        if all(len(z) == 1 for z in per_seed):
            spread = np.sqrt(INSIDE_2 * (1 - INSIDE_2)) if name.startswith("fraction") else \
                np.sqrt(2 * NU**2 * (NU - 1) / ((NU - 2) ** 2 * (NU - 4)))
        else:
            spread = values.std(ddof=1)
        bound = 4.0 * spread / np.sqrt(n)
        rows.append((label, name, float(values.mean()), expected, bound))
        assert abs(values.mean() - expected) < bound, f"{label}: {name} {values.mean():.4f}, expected " \
                                                      f"{expected:.4f} ± {bound:.4f} over {n} seeds"
    if independent and not all(len(z) == 1 for z in per_seed):
        # the faces of one trace as good as independent: Σ z² scatters over the seeds as a sum of
        # independent t² does (tests/batch_statistics.py). Rigidly shifted Sobol' points (a random
        # digital shift, as before Owen scrambling) made it scatter 3-4 times wider here.
        sums = np.array([np.sum(z**2) for z in per_seed])
        figures = np.array([len(z) for z in per_seed])
        var_t2 = 2 * NU**2 * (NU - 1) / ((NU - 2) ** 2 * (NU - 4))
        ratio = float(np.std(sums - figures * MEAN_Z2, ddof=1) / np.sqrt(np.mean(figures) * var_t2))
        bound = 1.0 + 5.0 / np.sqrt(2 * (n - 1))  # 5 standard errors of a sample standard deviation
        rows.append((label, "Σz² spread", ratio, 1.0, bound - 1.0))
        assert ratio < bound, f"{label}: Σ z² over the figures of a trace scatters {ratio:.2f} times as " \
                              f"widely as for independent figures (bound {bound:.2f}): correlated errors"
    return rows


@pytest.mark.parametrize("emitter", list(EMITTERS))
def test_errors_cover_the_truth_under_the_default_sampling(gl, emitter):
    scene, truths = EMITTERS[emitter]()
    figures = {}
    for seed in SEEDS:
        res = gf.trace(scene, photons=PHOTONS, seed=seed)  # the defaults: stratified, 16 batches
        assert res.settings.batches == BATCHES and res.settings.stratified
        for kind, z in seed_figures(res, truths).items():
            figures.setdefault(kind, []).append(z)
    rows = []
    for kind, per_seed in figures.items():
        rows += check_coverage(per_seed, f"{emitter} per {kind}",
                               independent=not (kind == "face" and truths.get("correlated_faces")))
    for row in rows:
        print("%-28s %-15s %.4f (expected %.4f ± %.4f)" % row)
