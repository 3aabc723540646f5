"""Linear lamps (core/light/linear_lamp.py) on the GPU: emitted directions by chi-square, and the
irradiance of a plane parallel to the line against the closed form of the aspect-factor method.

Directions: a black per-face icosphere (inward, radius 1 m) around the lamp catches every photon
once. Black faces take a photon's whole power, so each face's power / (P/N) is the count of
photons that reached it: a multinomial sample (unstratified emission) whose cell probabilities
are the lamp's intensity integrated over each face's solid angle, averaged over the segment
(Gauss-Legendre along the line, so the finite length is part of the model). Pearson's statistic
against them has faces - 1 degrees of freedom; the same counts scored against a plausible wrong
sampler must be rejected far beyond that.
"""

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_areas_m2, triangle_midpoint_rule
from greenflux.scenes.primitives import grid_plane, icosphere

from batch_statistics import chi2_bounds, chi2_statistic, max_abs_z_bound
from scattering_scenes import face_probabilities

ALPHA = 1e-3  # per test of a right model
BATCHES = 32
# An asymmetric bar profile from -150° to 120° (zero outside): a sign error in ψ shows.
BAR_PROFILE = ([-150.0, -90.0, -30.0, 0.0, 40.0, 80.0, 120.0], [0.0, 0.3, 1.0, 1.4, 0.9, 0.5, 0.0])


def _unit(v):
    v = np.asarray(v, dtype=np.float64)
    return v / np.linalg.norm(v)


def _sphere_counts(lamp, photons, seed):
    scene = gf.Scene()
    v, f = icosphere(1.0, 2, inward=True)
    scene.add_mesh("sphere", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(lamp)
    res = gf.trace(scene, photons=photons, seed=seed, batches=8, stratified=False, wavelengths=(400, 700, 100))
    counts = res.total("sphere", per_face=True) / (lamp.power / photons)
    assert np.allclose(counts, np.rint(counts), atol=1e-6)  # integer tallies: whole photons
    assert counts.sum() == photons and res.ledger["escaped"] == 0.0
    return np.rint(counts), v[f], res


def _face_masses(lamp, tris, density, nodes=16):
    """Probability of each face: density (directions from a point of the line, world → per sr)
    integrated over the face's solid angle, averaged over the segment by Gauss-Legendre."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    mass = 0.0
    for xi, wi in zip(x, w):
        point = lamp.position + 0.5 * xi * lamp.length_m * lamp.axis
        mass = mass + 0.5 * wi * face_probabilities(tris - point, density)
    return mass


def _pearson(counts, mass):
    """Pearson's chi-square and its p-value; cells expecting < 5 photons pooled into one."""
    expected = mass / mass.sum() * counts.sum()
    small = expected < 5.0
    obs = np.append(counts[~small], counts[small].sum())
    exp = np.append(expected[~small], expected[small].sum())
    if exp[-1] == 0.0:
        assert obs[-1] == 0.0, f"{obs[-1]} photons where the lamp emits nothing"
        obs, exp = obs[:-1], exp[:-1]
    chi2 = float(np.sum((obs - exp) ** 2 / exp))
    return chi2, float(stats.chi2.sf(chi2, len(obs) - 1)), len(obs) - 1


@pytest.mark.parametrize("case", ["cosine", "table"])
def test_emitted_directions_follow_the_distribution(gl, case):
    """1e6 photons into 320 faces, about 6,000 a lit face. Right model: p > 1e-3. Wrong samplers,
    scored on the same counts, must lie beyond the chi-square's 1e-12 quantile (~330): the
    cosine lamp against sin λ drawn uniform (I⊥(ψ) without the cos λ), the bar against ψ
    mirrored (binormal flipped). Measured: cosine χ² 205 on 176 degrees of freedom (p 0.067),
    uniform sin λ 7.8e4; bar χ² 264 on 255 (p 0.33), mirrored 7.7e6."""
    axis = _unit((1.0, 0.4, 0.2))
    normal = (0.2, 0.1, -1.0)  # made perpendicular to the axis by the lamp
    lamp = gf.LinearLamp((0.02, -0.03, 0.01), axis, 0.3, power=2.0, normal=normal,
                         distribution="cosine" if case == "cosine" else BAR_PROFILE)
    grid = gf.SpectralGrid(400, 700, 100)

    def density(d):
        return lamp.intensity_w_sr(d, grid) / lamp.power

    if case == "cosine":
        def wrong(d):  # I⊥(ψ) alone: sin λ uniform instead of the disc's x
            psi, _ = lamp.angles(d)
            return lamp.transverse_intensity(psi) / (2.0 * np.pi)
    else:
        def wrong(d):  # ψ → -ψ
            mirrored = d - 2.0 * np.outer(d @ lamp.binormal, lamp.binormal)
            return density(mirrored)

    photons = 1_000_000
    counts, tris, res = _sphere_counts(lamp, photons, seed=41 if case == "cosine" else 42)
    chi2, p, dof = _pearson(counts, _face_masses(lamp, tris, density))
    bad, _, _ = _pearson(counts, _face_masses(lamp, tris, wrong))
    assert p > ALPHA, f"chi-square {chi2:.1f} on {dof} degrees of freedom (p = {p:.2g})"
    assert bad > stats.chi2.isf(1e-12, dof), f"a wrong sampler fits too well: {bad:.1f} on {dof}"
    assert res.ledger_residual() < 1e-12


def parallel_plane_irradiance_w_m2(lamp, points, plane_normal, grid):
    """Irradiance on a surface parallel to the line (normal m ⊥ t) from the linear lamp, W/m².

    For a receiver point P at distance D from the line's extension, e the unit vector from the
    line to P and s the position along the line from P's foot point, every element sends P its
    intensity at the same transverse angle ψ_P of e, and at the longitudinal angle λ with cos λ
    = D/r, r² = s² + D²; the receiver sees it at cos θ = D (-e·m) / r. With I1 = P / (L (π/2)
    ∫ I⊥ dψ) the intensity per unit length at I⊥ = 1,

        E = I1 I⊥(ψ_P) (-e·m) D² ∫ ds / (s² + D²)²
          = I1 I⊥(ψ_P) (-e·m) / (2D) · [s D / (s² + D²) + atan(s / D)] from s1 to s2,

    the bracket being twice the aspect factor of a class-A (cosine) linear source (IES Lighting
    Handbook's aspect-factor method; J. B. Murdoch, Illumination Engineering, 1985)."""
    p = np.asarray(points, dtype=np.float64) - lamp.start
    along = p @ lamp.axis
    radial = p - along[:, None] * lamp.axis
    d = np.linalg.norm(radial, axis=1)
    e = radial / d[:, None]
    psi = np.arctan2(e @ lamp.binormal, e @ lamp.normal)
    facing = np.clip(-(e @ np.asarray(plane_normal)), 0.0, None)
    s1, s2 = -along, lamp.length_m - along

    def bracket(s):
        return s * d / (s * s + d * d) + np.arctan(s / d)

    i1 = lamp.bucket_power_w(grid).sum() / (lamp.length_m * 0.5 * np.pi * lamp.transverse_integral())
    return i1 * lamp.transverse_intensity(psi) * facing / (2.0 * d) * (bracket(s2) - bracket(s1))


@pytest.mark.parametrize("case", ["cosine", "table"])
def test_irradiance_under_a_bar_matches_the_aspect_factor_formula(gl, case):
    """A 1.2 m bar 0.5 m over a black 3 m × 2 m floor of 48 faces (the bar turned 20° in plan;
    the profile bar also tilted 25° about its axis): each face absorbs ∫ E dA of the closed
    form (centroid rule, 1024 points a face: within 1.5e-4 of the 4096-point rule, against
    Monte Carlo errors of 0.4-5 %). z-scores with the engine's batch-means errors: max |z| below
    its Bonferroni bound and Σ z² inside the scaled chi-square interval (tests/batch_statistics.py),
    both at 0.2 %. Measured: cosine Σ z² 55.0, max |z| 3.1; bar Σ z² 58.1, max |z| 2.7; interval
    (23.8, 92.3), bound 4.77."""
    turn = np.radians(20.0)
    axis = (np.cos(turn), np.sin(turn), 0.0)
    tilt = np.radians(25.0 if case == "table" else 0.0)
    side = np.cross((0.0, 0.0, 1.0), axis)
    normal = -np.cos(tilt) * np.array([0.0, 0.0, 1.0]) + np.sin(tilt) * side
    lamp = gf.LinearLamp((0.2, -0.1, 0.5), axis, 1.2, power=60.0, normal=normal,
                         distribution="cosine" if case == "cosine" else BAR_PROFILE)
    scene = gf.Scene()
    v, f = grid_plane(3.0, 2.0, 6, 4)
    scene.add_mesh("floor", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(lamp)
    res = gf.trace(scene, photons=400_000, seed=51 if case == "cosine" else 52, batches=BATCHES)
    tris = v[f]
    ab = triangle_midpoint_rule(32)
    points = tris[:, None, 0] + ab[None, :, :1] * (tris[:, None, 1] - tris[:, None, 0]) \
        + ab[None, :, 1:] * (tris[:, None, 2] - tris[:, None, 0])
    e = parallel_plane_irradiance_w_m2(lamp, points.reshape(-1, 3), (0.0, 0.0, 1.0), res.grid)
    truth = e.reshape(len(tris), -1).mean(axis=1) * triangle_areas_m2(tris)
    got, err = res.total("floor", per_face=True), res.total_stderr("floor", per_face=True)
    z = (got - truth) / err
    n = len(z)
    assert np.abs(z).max() < max_abs_z_bound(n, BATCHES, 0.002), np.round(z, 2)
    lo, hi = chi2_bounds(n, BATCHES, 0.002)
    assert lo < chi2_statistic(got, err, truth) < hi, (chi2_statistic(got, err, truth), lo, hi)
    # The ledger closes: all 60 W emitted, absorbed + escaped.
    assert res.ledger["emitted"] == pytest.approx(60.0, rel=1e-12)
    assert res.ledger_residual() < 1e-12
    assert res.ledger["absorbed"] == pytest.approx(truth.sum(), abs=4 * res.ledger_stderr["absorbed"])
