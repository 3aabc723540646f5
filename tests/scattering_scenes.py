"""A black per-face dome around a small scattering patch, lit by a narrow spot: the power each
dome face absorbs measures the patch's scattering direction density (a virtual
gonioreflectometer), and helpers to integrate a density over the faces and to judge the fit."""

import numpy as np

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_midpoint_rule, triangle_solid_angle_sr

DOME_RADIUS_M = 1.0
PATCH_HALF_M = 2e-3  # 0.2 % of the radius: the patch is a point to within the statistics
SPOT_HEIGHT_M = 0.05
SPOT_HALF_ANGLE_DEG = 1.0  # lights a disc of radius 0.9 mm, inside the patch


def dome(cos_edges, sectors, below=False):
    """(vertices, faces) of a dome of radius DOME_RADIUS_M over the patch at the origin: rings
    between the polar cosines ``cos_edges`` (1 at the pole, falling to 0 at the horizon), each
    cut into ``sectors`` azimuth sectors (a fan at the pole, two triangles per quad below it).
    Vertices lie on the sphere, so the flat faces together cover the hemisphere seen from the
    origin exactly. ``below``: the mirror image under the patch (z < 0)."""
    cos_edges = np.asarray(cos_edges, dtype=np.float64)
    phi = 2 * np.pi * np.arange(sectors) / sectors
    verts = [(0.0, 0.0, 1.0)]
    for c in cos_edges[1:]:
        s = np.sqrt(max(0.0, 1.0 - c * c))
        verts += [(s * np.cos(p), s * np.sin(p), c) for p in phi]
    faces = []
    ring = lambda k, j: 1 + (k - 1) * sectors + j % sectors  # vertex j of ring edge k (k >= 1)
    for j in range(sectors):
        faces.append((0, ring(1, j), ring(1, j + 1)))
    for k in range(1, len(cos_edges) - 1):
        for j in range(sectors):
            a, b, c, d = ring(k, j), ring(k, j + 1), ring(k + 1, j), ring(k + 1, j + 1)
            faces += [(a, c, d), (a, d, b)]
    v = DOME_RADIUS_M * np.array(verts)
    if below:
        v[:, 2] *= -1.0
    return v, np.array(faces, dtype=np.int64)


def patch_scene(material, domes, spot_direction=(0.0, 0.0, -1.0)):
    """A 4 mm square ``material`` patch at the origin (normal +z), each of ``domes`` (name →
    (vertices, faces)) black and measured per face, and a 1 W spot of half angle 1° on the
    patch from 5 cm along -``spot_direction``. Returns the scene."""
    scene = gf.Scene()
    a = PATCH_HALF_M
    pv = np.array([(-a, -a, 0.0), (a, -a, 0.0), (a, a, 0.0), (-a, a, 0.0)])
    scene.add_mesh("patch", pv, np.array([(0, 1, 2), (0, 2, 3)]), material)
    black = gf.Material("black", reflectance=0.0)
    for name, (v, f) in domes.items():
        scene.add_mesh(name, v, f, black, per_face=True)
    d = np.asarray(spot_direction, dtype=np.float64)
    scene.add_lamp(gf.SpotLamp(-SPOT_HEIGHT_M * d, d, half_angle=SPOT_HALF_ANGLE_DEG, power=1.0))
    return scene


def face_probabilities(triangles, density, order=24):
    """∫ density(ω) dΩ over each face's solid angle seen from the origin, (faces,): composite
    centroid rule on the flat face (dΩ = |n·x| dA / |x|³), its weights rescaled so each face's
    sum is its exact solid angle (Van Oosterom & Strackee). ``density``: (m, 3) unit vectors → (m,)
    per steradian."""
    tris = np.asarray(triangles, dtype=np.float64)
    ab = triangle_midpoint_rule(order)
    e1, e2 = tris[:, 1] - tris[:, 0], tris[:, 2] - tris[:, 0]
    x = tris[:, None, 0] + ab[None, :, :1] * e1[:, None] + ab[None, :, 1:] * e2[:, None]
    r = np.linalg.norm(x, axis=2)
    normal = np.cross(e1, e2)
    w = np.abs(np.einsum("fmk,fk->fm", x, normal)) / r**3
    w *= (triangle_solid_angle_sr(tris, (0.0, 0.0, 0.0)) / w.sum(axis=1))[:, None]
    dirs = x / r[..., None]
    return np.sum(w * density(dirs.reshape(-1, 3)).reshape(w.shape), axis=1)


def cosine_density(dirs, axis=(0.0, 0.0, 1.0)):
    """Lambert: cos θ / π per sr about ``axis`` (zero behind it)."""
    return np.maximum(dirs @ np.asarray(axis), 0.0) / np.pi


def sin2_power_density(power, axis=(0.0, 0.0, 1.0)):
    """The density of a cosine draw whose u1 is raised to ``power`` (sin²θ = u1^power): the
    CDF of s = sin²θ is s^(1/power), so p(ω) = F'(s) cos θ / π."""
    def density(dirs):
        c = np.maximum(dirs @ np.asarray(axis), 0.0)
        s = np.clip(1.0 - c * c, 1e-300, 1.0)
        return (1.0 / power) * s ** (1.0 / power - 1.0) * c / np.pi
    return density


def uniform_hemisphere_density(dirs, axis=(0.0, 0.0, 1.0)):
    """1 / (2π) per sr on the side of ``axis``."""
    return np.where(dirs @ np.asarray(axis) > 0.0, 1.0 / (2 * np.pi), 0.0)


def phong_density(exponent):
    """(e + 1) / (2π) cos^e θ about +z: the lobe cos_a = u^(1/(e+1)) draws."""
    return lambda dirs: (exponent + 1) / (2 * np.pi) * np.maximum(dirs[:, 2], 0.0) ** exponent
