"""Illuminance (lx) of sensor cells (issue 17 item 1): a point lamp over a black floor gives each
cell E_v = K · I Ω / A, K the lamp's luminous efficacy in the traced buckets (CIE 1924 V(λ) of
colour-science, K_m = 683 lm/W), within the errors the result reports; K itself is colour-science's
luminous efficacy of the continuous spectrum to the bucket model's accuracy."""

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.light.lamp_output import luminous_efficacy_lm_w
from greenflux.core.results.result_plant import PLANT_FIGURES, plant_weights
from greenflux.scenes.primitives import grid_plane
from test_sensors import point_lamp_over_black_floor

WHITE_LED = gf.Spectrum([380, 440, 450, 460, 500, 560, 620, 700, 780], [0, 0.3, 1.0, 0.3, 0.3, 0.8, 0.6, 0.1, 0],
                        name="white LED shape")


@pytest.mark.parametrize("sensor_direct", ["photons", "shadow_rays"])
def test_cells_read_the_analytic_illuminance(gl, sensor_direct):
    scene, _, _, _, _, irradiance_w_m2 = point_lamp_over_black_floor(6, size_m=3.0, power_w=50.0,
                                                                      spectrum=WHITE_LED)
    res = gf.trace(scene, photons=200_000, seed=4, batches=20, sensor_direct=sensor_direct)
    grid = res.grid
    share = grid.bucket_integrals(WHITE_LED) / WHITE_LED.integral()
    k_buckets = float(share @ plant_weights(grid)[:, PLANT_FIGURES.index("lm")])
    # energy flat within 5 nm buckets against the spectrum's own shape: 3.1e-4 apart here
    assert k_buckets == pytest.approx(luminous_efficacy_lm_w(WHITE_LED), rel=1e-3)
    truth = k_buckets * irradiance_w_m2
    z = (res.illuminance_lx("up") - truth) / res.illuminance_stderr_lx("up")
    assert np.abs(z).max() < stats.t.isf(0.001 / 36, 19)
    assert res.illuminance_coverage() == pytest.approx(1.0, abs=1e-6)  # 300-800 nm holds V(λ)
    lm = res.luminous_flux_lm("up", per_face=False)
    assert lm == pytest.approx(float(np.sum(res.illuminance_lx("up") * res.sensor_areas_m2("up"))), rel=1e-9)


def test_a_narrow_range_says_what_it_loses(gl):
    scene = gf.Scene()
    v, f = grid_plane(2.0, 2.0, 1, 1)
    scene.add_mesh("floor", v, f, gf.Material("grey", reflectance=0.5))
    scene.add_lamp(gf.PointLamp((0, 0, 1), power=1.0))
    res = gf.trace(scene, photons=5_000, wavelengths=(500, 600, 10))
    assert 0.6 < res.illuminance_coverage() < 0.8  # V(λ) has about 70 % of its area in 500-600 nm
