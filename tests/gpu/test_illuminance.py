"""Illuminance (lx) of sensor cells (issue 17 item 1): a point lamp over a black floor gives each
cell E_v = K · I Ω / A, K the lamp's luminous efficacy in the traced buckets (CIE 1924 V(λ) of
colour-science, K_m = 683 lm/W), within the errors the result reports; K itself is colour-science's
luminous efficacy of the continuous spectrum to the bucket model's accuracy."""

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.geometry.sensor import sensor_grid
from greenflux.core.geometry.triangles import triangle_solid_angle_sr
from greenflux.core.light.lamp_output import luminous_efficacy_lm_w
from greenflux.core.results.result_plant import PLANT_FIGURES, plant_weights
from greenflux.scenes.primitives import grid_plane

WHITE_LED = gf.Spectrum([380, 440, 450, 460, 500, 560, 620, 700, 780], [0, 0.3, 1.0, 0.3, 0.3, 0.8, 0.6, 0.1, 0],
                        name="white LED shape")


@pytest.mark.parametrize("sensor_direct", ["photons", "shadow_rays"])
def test_cells_read_the_analytic_illuminance(gl, sensor_direct):
    scene = gf.Scene()
    v, f = grid_plane(20.0, 20.0, 2, 2)
    scene.add_mesh("floor", v, f, gf.Material("black", reflectance=0.0))
    lamp = scene.add_lamp(gf.PointLamp((0.3, -0.2, 2.0), power=50.0, spectrum=WHITE_LED))
    gv, gf_, two, cells = sensor_grid(3.0, 3.0, 6, 6, height_m=0.5)
    scene.add_sensor("grid", gv, gf_, two, cells)
    res = gf.trace(scene, photons=200_000, seed=4, batches=20, sensor_direct=sensor_direct)
    grid = res.grid
    share = grid.bucket_integrals(WHITE_LED) / WHITE_LED.integral()
    k_buckets = float(share @ plant_weights(grid)[:, PLANT_FIGURES.index("lm")])
    # energy flat within 5 nm buckets against the spectrum's own shape: 3.1e-4 apart here
    assert k_buckets == pytest.approx(luminous_efficacy_lm_w(WHITE_LED), rel=1e-3)
    omega = np.bincount(cells, weights=triangle_solid_angle_sr(gv[gf_], lamp.position), minlength=36)
    truth = k_buckets * 50.0 / (4 * np.pi) * omega / res.sensor_areas_m2("grid")
    z = (res.illuminance_lx("grid") - truth) / res.illuminance_stderr_lx("grid")
    assert np.abs(z).max() < stats.t.isf(0.001 / 36, 19)
    assert res.illuminance_coverage() == pytest.approx(1.0, abs=1e-6)  # 300-800 nm holds V(λ)
    lm = res.luminous_flux_lm("grid", per_face=False)
    assert lm == pytest.approx(float(np.sum(res.illuminance_lx("grid") * res.sensor_areas_m2("grid"))), rel=1e-9)


def test_a_narrow_range_says_what_it_loses(gl):
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 1, 1)
    scene.add_mesh("floor", v, f, gf.Material("grey", reflectance=0.5))
    scene.add_lamp(gf.PointLamp((0, 0, 1), power=1.0))
    res = gf.trace(scene, photons=5_000, wavelengths=(500, 600, 10))
    assert 0.6 < res.illuminance_coverage() < 0.8  # V(λ) has about 70 % of its area in 500-600 nm
