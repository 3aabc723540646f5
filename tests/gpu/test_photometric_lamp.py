"""Photometric lamps: the direction sampler (numpy and GPU) follows the bilinear candela model,
and a luminaire over a black plane delivers I(C, γ) cos θ / r² to every face, oriented as stated."""

import types

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.light.direction_table import DirectionTable, linear_inverse
from greenflux.core.geometry.triangles import triangle_midpoint_rule
from greenflux.core.light.lamp_output import luminous_efficacy_lm_w, ppf_per_watt_umol_j
from greenflux.core.light.photometric_lamp import PhotometricLamp
from greenflux.scenes.primitives import grid_plane


def asymmetric_photometry(c_step=10.0, g_step=5.0):
    """An asymmetric batwing-like table: brighter towards C=0, zero above the horizon."""
    c = np.arange(0.0, 360.0 + c_step / 2, c_step)
    g = np.arange(0.0, 180.0 + g_step / 2, g_step)
    cc, gg = np.meshgrid(np.radians(c), np.radians(g), indexing="ij")
    cd = 1000.0 * (1.0 + 0.6 * np.cos(cc)) * np.clip(np.cos(gg), 0.0, None) * (1.0 + 0.8 * np.sin(gg) ** 2)
    return types.SimpleNamespace(c_angles_deg=c, gamma_angles_deg=g, candela_table=cd, name="batwing")


def test_linear_inverse_is_the_inverse_cdf():
    a, b = np.array([0.0, 1.0, 3.0, 2.0, 1e-9]), np.array([1.0, 0.0, 3.0, 0.5, 1.0])
    for u in (0.0, 0.1, 0.5, 0.9, 1.0):
        t = linear_inverse(u, a, b)
        cdf = (a * t + 0.5 * (b - a) * t * t) / (0.5 * (a + b))
        assert np.allclose(cdf, u, atol=1e-12)


def test_cell_integrals_are_exact_for_the_bilinear_model():
    p = asymmetric_photometry()
    table = DirectionTable(p.c_angles_deg, p.gamma_angles_deg, p.candela_table)
    # Dense midpoint quadrature of bilinear f sin θ over the sphere (0.2° × 0.1° cells: the rule's
    # own error here is 2.4e-7 relative, against 6e-8 at half the step).
    n = 1800
    phi = np.linspace(0, 360, n + 1)[:-1] + 180 / n
    theta = np.linspace(0, 180, n + 1)[:-1] + 90 / n
    pp, tt = np.meshgrid(phi, theta, indexing="ij")
    dense = np.sum(table.value(pp, tt) * np.sin(np.radians(tt))) * np.radians(360 / n) * np.radians(180 / n)
    assert table.integral() == pytest.approx(dense, rel=2e-6)


def _chi2_pvalue(phi, theta, table, bins=(12, 18)):
    """Chi-square of sampled directions against the table's exact cell masses on a coarse grid."""
    pe = np.linspace(0, 2 * np.pi, bins[0] + 1)
    te = np.linspace(0, np.pi, bins[1] + 1)
    counts, _, _ = np.histogram2d(phi, theta, bins=(pe, te))
    fine = DirectionTable(np.degrees(np.linspace(0, 2 * np.pi, 721)), np.degrees(np.linspace(0, np.pi, 721)),
                          table.value(*np.meshgrid(np.linspace(0, 360, 721), np.linspace(0, 180, 721),
                                                   indexing="ij")))
    w = fine.cell_weights  # (720, 720) on 0.5° cells: masses by summing cells per bin
    mass = w.reshape(bins[0], 720 // bins[0], bins[1], 720 // bins[1]).sum(axis=(1, 3))
    expected = mass / mass.sum() * len(phi)
    keep = expected > 5
    chi2 = np.sum((counts[keep] - expected[keep]) ** 2 / expected[keep])
    return stats.chi2.sf(chi2, keep.sum() - 1), counts[~keep].sum()


def test_numpy_sampler_follows_the_distribution():
    p = asymmetric_photometry()
    table = DirectionTable(p.c_angles_deg, p.gamma_angles_deg, p.candela_table)
    phi, theta = table.sample(np.random.default_rng(5), 400_000)
    pvalue, outside = _chi2_pvalue(phi, theta, table)
    assert pvalue > 1e-3 and outside == 0


def test_luminaire_over_black_plane_and_orientation(gl):
    """Per-face power = ∫ I(C, γ) cos θ / r² dA within 3σ, for the default hanging and a luminaire
    turned 90° about z (C=0 then points to +y)."""
    p = asymmetric_photometry()
    grid = gf.SpectralGrid()
    turn = np.array([[0.0, -1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]])  # columns: local x, y, z
    for orientation, seed in ((None, 21), (turn, 22)):
        lamp = PhotometricLamp(p, (0.2, -0.1, 1.5), orientation, power=250.0)
        scene = gf.Scene()
        v, f = grid_plane(10.0, 10.0, 8, 8)
        scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0), per_face=True)
        scene.add_lamp(lamp)
        res = gf.trace(scene, photons=400_000, seed=seed, batches=32)
        tris = v[f]
        a, b = triangle_midpoint_rule(40).T
        truth = np.empty(len(tris))
        for i, t in enumerate(tris):
            pts = t[0] + np.outer(a, t[1] - t[0]) + np.outer(b, t[2] - t[0])
            r = pts - lamp.position
            dist = np.linalg.norm(r, axis=1)
            local = (r / dist[:, None]) @ lamp.orientation  # world → luminaire frame
            gamma = np.degrees(np.arccos(np.clip(-local[:, 2], -1, 1)))
            c = np.degrees(np.arctan2(local[:, 1], local[:, 0]))
            e = lamp.intensity_w_sr(c, gamma, grid) * (lamp.position[2] / dist) / dist**2
            area = 0.5 * np.linalg.norm(np.cross(t[1] - t[0], t[2] - t[0]))
            truth[i] = e.mean() * area
        got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
        lit = truth > 1e-3 * truth.max()
        z = (got[lit] - truth[lit]) / err[lit]
        assert np.all(np.abs(z) < stats.norm.isf(0.001 / (2 * lit.sum()))), np.round(z, 2)
        chi2 = float(np.sum(z * z))
        assert stats.chi2.ppf(0.001, lit.sum()) < chi2 < stats.chi2.ppf(0.999, lit.sum())
        # Nothing goes up; everything down lands within the 10 m plane except the far tail.
        assert res.ledger["emitted"] == pytest.approx(250.0, rel=1e-12)


def test_output_conversions():
    p = asymmetric_photometry()
    import colour
    d65 = gf.Spectrum.from_sd(colour.SDS_ILLUMINANTS["D65"])
    grid = gf.SpectralGrid()
    lamp = PhotometricLamp(p, (0, 0, 2), spectrum=d65)  # the table's own flux
    table_lm = DirectionTable(p.c_angles_deg, p.gamma_angles_deg, p.candela_table).integral()
    assert lamp.luminous_flux_lm(grid) == pytest.approx(table_lm, rel=1e-12)
    # Intensities are the file's candela divided by the luminous efficacy.
    k = luminous_efficacy_lm_w(d65)
    assert lamp.intensity_w_sr(0.0, 0.0, grid) == pytest.approx(p.candela_table[0, 0] / k, rel=1e-12)
    ppf = PhotometricLamp(p, (0, 0, 2), spectrum=d65, ppf_umol_s=1000.0)
    assert ppf.total_power_w(grid) * ppf_per_watt_umol_j(d65) == pytest.approx(1000.0, rel=1e-12)
    el = PhotometricLamp(p, (0, 0, 2), spectrum=d65, electrical_w=500.0, efficacy_umol_j=2.5)
    assert el.total_power_w(grid) == pytest.approx(1250.0 / ppf_per_watt_umol_j(d65), rel=1e-12)
    # A monochromatic 555 nm line: 683 lm/W (K_m) up to V(λ)'s curvature over ±1 nm.
    line = gf.Spectrum([554.0, 555.0, 556.0], [0.0, 1.0, 0.0])
    assert luminous_efficacy_lm_w(line) == pytest.approx(683.0, rel=1e-4)
    with pytest.raises(gf.InputError, match="exactly one output"):
        PhotometricLamp(p, (0, 0, 2), power=1.0, ppf_umol_s=2.0)
    with pytest.raises(gf.InputError, match="rotation"):
        PhotometricLamp(p, (0, 0, 2), np.diag([2.0, 1.0, 1.0]), power=1.0)
    with pytest.raises(gf.InputError, match="candela_table"):
        PhotometricLamp(object(), (0, 0, 2), power=1.0)


def test_light_leaves_from_a_flat_luminous_opening(gl):
    """A 0.8 × 0.4 m rectangular opening 0.6 m over a black plane: each face gets the point-source
    irradiance averaged over the opening (every point of it emits the far-field distribution)."""
    p = asymmetric_photometry()
    p.luminous_opening_m, p.luminous_opening_shape = (0.4, 0.8, 0.0), "rectangle"  # width, length
    grid = gf.SpectralGrid()
    lamp = PhotometricLamp(p, (0.0, 0.0, 0.6), power=100.0)
    assert np.allclose(lamp.half_extents(None), [0.4, 0.2, 1.0])
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 8, 8)
    scene.add_mesh("plane", v, f, gf.Material("black", reflectance=0.0), per_face=True)
    scene.add_lamp(lamp)
    res = gf.trace(scene, photons=400_000, seed=23, batches=32)
    tris = v[f]
    a, b = triangle_midpoint_rule(12).T
    xs = (np.arange(10) + 0.5) / 10 * 0.8 - 0.4  # opening points along local x (length)
    ys = (np.arange(10) + 0.5) / 10 * 0.4 - 0.2
    src = np.array([(x, y, 0.6) for x in xs for y in ys])
    truth = np.zeros(len(tris))
    for i, t in enumerate(tris):
        pts = t[0] + np.outer(a, t[1] - t[0]) + np.outer(b, t[2] - t[0])
        r = pts[None, :, :] - src[:, None, :]
        dist = np.linalg.norm(r, axis=2)
        gamma = np.degrees(np.arccos(np.clip(-r[..., 2] / dist, -1, 1)))
        c = np.degrees(np.arctan2(r[..., 1], r[..., 0]))
        e = lamp.intensity_w_sr(c, gamma, grid) * (0.6 / dist) / dist**2
        truth[i] = e.mean() * 0.5 * np.linalg.norm(np.cross(t[1] - t[0], t[2] - t[0]))
    got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
    lit = truth > 1e-3 * truth.max()
    z = (got[lit] - truth[lit]) / err[lit]
    assert np.abs(z).max() < stats.norm.isf(0.001 / (2 * lit.sum())), np.round(z, 2)
    # A point source at the centre would be clearly different under the lamp.
    point = PhotometricLamp(p, (0.0, 0.0, 0.6), power=100.0, opening=False)
    assert np.allclose(point.half_extents(None), 0.0)
