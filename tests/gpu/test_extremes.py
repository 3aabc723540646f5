"""Numerical stability at the extremes (issue 6 item 4): photon count, spectral resolution,
coordinates far from the origin, mm and km scales, reflectance near 1, awkward geometry, lamp power.

Each test names the property it shows. Photon counts are scaled down to fit CI (the whole file
runs in well under a minute on llvmpipe); where the extreme itself cannot be traced in CI (10^10
photons) the test shows the parts it is made of: the GPU tallies at their largest values, the
host's float64 summation over that many batches, and a real trace in many small batches.
"""

import warnings

import numpy as np
import pytest
from scipy import stats

import greenflux as gf
from greenflux.core.results.batch_stats import BatchStatistics
from greenflux.core.geometry.triangles import GeometryWarning, triangle_areas_m2, triangle_solid_angle_sr, zero_area_faces
from greenflux.core.results.result import TraceResult
from greenflux.core.settings import MAX_BATCH_PHOTONS, TraceSettings
from greenflux.gpu.context import describe
from greenflux.gpu.contract import define_lines as contract_lines
from greenflux.gpu.packing import UNITS_PER_PHOTON, PackedGeometry
from greenflux.gpu.shader_source import SHADER_DIR
from greenflux.gpu.ledger_closure import check_closure as _check_closure
from greenflux.gpu.mesa_runtime import has_loop_limit
from greenflux.scenes.primitives import box, grid_plane, icosphere

BLACK = gf.Material("black", reflectance=0.0)


def z_ok(z, label=""):
    """Every z-score within the Bonferroni bound of a 0.1 % two-sided test."""
    z = np.atleast_1d(np.asarray(z, dtype=np.float64))
    assert np.all(np.isfinite(z)), label
    bound = stats.norm.isf(0.001 / (2 * len(z)))
    assert np.abs(z).max() < bound, (label, np.round(z, 2))


def between(a, ea, b, eb):
    """z-scores of the difference of two independent estimates."""
    return (a - b) / np.sqrt(ea**2 + eb**2)


# -- 10^10 photons: exact tallies ---------------------------------------------------------------

def _run_tally_shader(gl, slots, values):
    source = "\n".join([
        "#version 430", "#extension GL_ARB_gpu_shader_int64 : require", "#define N_CHANNELS 1",
        "#define N_LAMPS 1", *contract_lines(), (SHADER_DIR / "tally.glsl").read_text(), "layout(local_size_x = 64) in;",
        "layout(std430, binding = 11) readonly buffer Values { uint64_t values[]; };",
        "layout(std430, binding = 12) readonly buffer Slots { uint slots[]; };",
        "void main() { uint i = gl_GlobalInvocationID.x; TALLY_ADD(object_tally, slots[i], values[i]); }",
    ])
    program = gl.compute_shader(source)
    n_slots = int(slots.max()) + 1
    out, data, where = gl.buffer(reserve=8 * n_slots), gl.buffer(values.tobytes()), gl.buffer(slots.tobytes())
    out.clear()
    out.bind_to_storage_buffer(7), data.bind_to_storage_buffer(11), where.bind_to_storage_buffer(12)
    program.run(group_x=len(values) // 64)
    words = np.frombuffer(out.read(), dtype=np.uint32).reshape(n_slots, 2)
    out.release(), data.release(), where.release()
    return [int(lo) + (int(hi) << 32) for lo, hi in words]


def test_tally_add_is_exact_up_to_the_full_64_bit_range_of_a_batch(gl):
    """TALLY_ADD sums exactly (Python-int truth) at the largest values a batch can hold: a batch of
    MAX_BATCH_PHOTONS photons of 2^32 units with 64× headroom for reweighting and roulette gains is
    2^64 units, so slot 0 is driven to exactly 2^64 - 1 (every carry used, no overflow); slot 1
    mixes single units among 2^37-unit deposits (a photon reweighted 1/0.05 = 20× plus roulette):
    no small contribution is lost next to large ones; slot 2 takes only single units."""
    assert MAX_BATCH_PHOTONS * UNITS_PER_PHOTON * 64 == 2**64
    rng = np.random.default_rng(7)
    n = 64 * 1024
    slots = (np.arange(n) % 3).astype(np.uint32)
    values = np.empty(n, dtype=np.uint64)
    k0 = np.flatnonzero(slots == 0)
    values[k0] = rng.integers(0, 2**48, size=len(k0), dtype=np.uint64)
    values[k0[-1]] = 0
    values[k0[-1]] = np.uint64(2**64 - 1 - int(values[k0].astype(object).sum()))  # total 2^64 - 1
    k1 = np.flatnonzero(slots == 1)
    values[k1] = np.where(np.arange(len(k1)) % 2 == 0, np.uint64(2**37 - 1), np.uint64(1))
    values[slots == 2] = 1
    got = _run_tally_shader(gl, slots, values)
    expected = [int(values[slots == s].astype(object).sum()) for s in range(3)]
    assert got == expected
    assert got[0] == 2**64 - 1


def test_ledger_of_1e10_photons_in_full_batches_closes_to_1e_9():
    """The host side of 10^10 photons: 150 batches of MAX_BATCH_PHOTONS (2^26) photons, each with
    integer ledger terms that close exactly (as the GPU's do) and large roulette gains and losses
    (8× the emitted power each, cancelling), are converted to float64 watts and summed by the
    engine's own closure check, BatchStatistics and TraceResult: the ledger residual stays < 1e-9
    (float64 rounding leaves ~1e-15)."""
    batches, photons = 150, 150 * MAX_BATCH_PHOTONS
    assert photons > 10**10
    settings = TraceSettings.make(photons=photons, batches=batches)
    assert settings.batches == batches and set(settings.batch_sizes()) == {MAX_BATCH_PHOTONS}
    power_w = 1000.0
    watts_per_unit = power_w / photons / UNITS_PER_PHOTON
    stats_ = BatchStatistics(photons, batches)
    rng = np.random.default_rng(3)
    for _ in range(batches):
        emitted = MAX_BATCH_PHOTONS * UNITS_PER_PHOTON  # 2^58 units
        cuts = sorted(int(x) for x in rng.integers(0, emitted, size=3, dtype=np.uint64))
        absorbed, escaped, cut_depth, cut_power = (b - a for a, b in zip([0] + cuts, cuts + [emitted]))
        gain = 8 * emitted + int(rng.integers(0, 2**40))
        lost = gain + int(rng.integers(0, 2**30))  # net roulette loss, taken from the absorbed share
        absorbed -= lost - gain
        counts = np.array([emitted, absorbed, escaped, cut_depth, cut_power, lost, gain], dtype=np.uint64)
        assert int(counts[0]) == sum(int(c) for c in counts[1:5]) + int(counts[5]) - int(counts[6])
        c = counts.astype(np.float64)
        terms = np.array([c[0], c[1], c[2], c[3], c[4], c[5] - c[6], 0.0])[:, None]
        _check_closure(terms, MAX_BATCH_PHOTONS)
        ledger_w = terms * watts_per_unit
        stats_.add(MAX_BATCH_PHOTONS, ledger=ledger_w, ledger_total=ledger_w.sum(axis=1))
    res = TraceResult(settings.wavelengths, settings, [], {}, stats_, spectral_strategy="grey", segments=0,
                      timings={}, device="host", lamp_power_w=np.array([power_w]))
    assert res.ledger["emitted"] == pytest.approx(power_w, rel=1e-14)
    assert res.ledger_residual() < 1e-9


def _lit_box_scene():
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 4, 4)
    scene.add_mesh("ground", v, f, gf.Material("soil", reflectance=0.3), per_face=True)
    v, f = box((1.0, 1.0, 0.5), centre=(0.5, 0.0, 0.5))
    scene.add_mesh("bench", v, f, gf.Material("bench", reflectance=0.6))
    scene.add_lamp(gf.PointLamp((0.0, 0.3, 2.0), power=100.0))
    return scene


def test_many_small_batches_give_the_same_exact_ledger(gl):
    """A real trace in 400 small batches closes its ledger and gives the absorbed power of the same
    trace in 16 batches: within error, and with plain Monte Carlo emission in fact to float64
    rounding (photon g's random numbers depend only on (seed, g), and integer tallies do not depend
    on how photons are grouped; stratified emission draws its points per batch)."""
    scene = _lit_box_scene()
    for stratified in (False, True):
        many = gf.trace(scene, photons=2_000_000, seed=5, batches=400, max_depth=6, stratified=stratified)
        few = gf.trace(scene, photons=2_000_000, seed=5, batches=16, max_depth=6, stratified=stratified)
        assert many.ledger_residual() < 1e-12 and few.ledger_residual() < 1e-12
        z_ok(between(many.ledger["absorbed"], many.ledger_stderr["absorbed"],
                     few.ledger["absorbed"], few.ledger_stderr["absorbed"]))
        if not stratified:
            assert many.ledger["absorbed"] == pytest.approx(few.ledger["absorbed"], rel=1e-12)
            np.testing.assert_allclose(many.total("ground", per_face=True), few.total("ground", per_face=True),
                                       rtol=1e-12)


@pytest.mark.parametrize("absorptance", [1e-6, 1e-10])
def test_tiny_absorptance_is_counted_on_average(gl, absorptance):
    """A face with absorptance 1e-6 or 1e-10 next to R = 1 - A absorbs A × the power reaching it:
    deposits of 0.43 units (A = 1e-10) survive by stochastic rounding, and A reaches the GPU exactly
    (formed in float64; in float32 1 - R was 1.3 % high at A = 1e-6, 19 % at 1e-7, zero at 1e-10)."""
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 1, 1)
    scene.add_mesh("film", v, f, gf.Material("mirror", reflectance=1.0 - absorptance), per_face=True)
    scene.add_lamp(gf.SunLamp((0.0, 0.0, -1.0), irradiance=1.0))
    photons = 100_000
    res = gf.trace(scene, photons=photons, seed=9, max_depth=1)
    incident_w = res.ledger["emitted"] - res.ledger["escaped"]  # every hit is a first hit
    watts_per_unit = res.ledger["emitted"] / photons / UNITS_PER_PHOTON
    expected = absorptance * incident_w
    got = res.total("film")
    assert got > 0.0
    # Stochastic rounding adds at most 1/4 unit² of variance per deposit; A itself is float32 (6e-8).
    sigma = np.sqrt(photons * 0.25) * watts_per_unit + 6e-8 * expected
    assert abs(got - expected) < 4 * sigma, (got, expected, sigma)
    assert res.total("film", per_face=True).sum() == pytest.approx(got, rel=1e-12)  # the faces make the object


# -- spectral resolution ------------------------------------------------------------------------

def _spectral_leaf_scene():
    leaf = gf.Material("leaf", reflectance=gf.Spectrum([300, 450, 550, 680, 750, 800], [0.05, 0.06, 0.2, 0.05, 0.5, 0.5]),
                       transmittance=gf.Spectrum([300, 500, 550, 700, 750, 800], [0.0, 0.02, 0.15, 0.02, 0.4, 0.45]))
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 1, 1, z_m=0.5)
    scene.add_mesh("leaf", v, f, leaf)
    v, f = grid_plane(4.0, 4.0, 2, 2)
    scene.add_mesh("ground", v, f, BLACK, per_face=True)
    lamp = scene.add_lamp(gf.PointLamp((0.1, 0.0, 1.5), power=10.0))
    return scene, lamp, leaf


def _compare_grids(scene, lamp, leaf, fine, coarse, per_band):
    for res in (fine, coarse):
        assert res.ledger_residual() < 1e-12
        omega = triangle_solid_angle_sr(scene.mesh("leaf").triangles, lamp.position).sum()
        optics = leaf.bucket_optics(res.grid)
        truth = res.ledger_spectral["emitted"] * omega / (4 * np.pi) * (1 - optics[:, 0] - optics[:, 1])
        z_ok((res.total("leaf") - truth.sum()) / res.total_stderr("leaf"), "leaf vs analytic")
    bands = coarse.grid.n_buckets
    for name in ("leaf", "ground"):
        z_ok(between(fine.total(name), fine.total_stderr(name), coarse.total(name), coarse.total_stderr(name)), name)
        summed = fine.absorbed(name).reshape(bands, per_band).sum(axis=1)
        summed_err = np.sqrt((fine.stderr(name).reshape(bands, per_band) ** 2).sum(axis=1))  # bands correlate
        z_ok(between(summed, summed_err, coarse.absorbed(name), coarse.stderr(name)), name + " bands")
    z_ok(between(fine.total("ground", per_face=True), fine.total_stderr("ground", per_face=True),
                 coarse.total("ground", per_face=True), coarse.total_stderr("ground", per_face=True)), "faces")


def test_1_nm_buckets_and_one_100_nm_bucket_agree_full_spectrum(gl):
    """Full-spectrum strategy, spectral leaf (R, T vary inside the band) over black ground,
    equal-energy lamp: 100 buckets of 1 nm over 400-500 nm and a single 100 nm bucket give the same
    totals and per-face figures within error, and the leaf its analytic absorption (P Ω / 4π times
    the band mean of 1 - R - T). Deposits are linear in R and T, so bucket averaging changes nothing
    in expectation. (1 nm over all of 300-800 nm in full mode is the next test's sampled strategy:
    llvmpipe takes ~85 s to compile a 500-channel full-spectrum shader, 2 s for 100 channels.)"""
    scene, lamp, leaf = _spectral_leaf_scene()
    fine = gf.trace(scene, photons=20_000, seed=4, wavelengths=(400, 500, 1), spectral="full")
    coarse = gf.trace(scene, photons=20_000, seed=4, wavelengths=(400, 500, 100), spectral="full")
    assert fine.grid.n_buckets == 100 and coarse.grid.n_buckets == 1
    _compare_grids(scene, lamp, leaf, fine, coarse, 100)


def test_500_buckets_of_1_nm_and_5_of_100_nm_agree_over_300_800(gl):
    """300-800 nm as 500 buckets of 1 nm (sampled strategy: one bucket per photon) and as 5 buckets of
    100 nm (full strategy; 100 nm is the widest bucket the grid allows, so a single 500 nm bucket is
    refused): the same totals, 100 nm band sums and per-face figures within error, and the leaf's
    analytic absorption on both grids."""
    with pytest.raises(gf.InputError):
        gf.SpectralGrid(300, 800, 500)
    scene, lamp, leaf = _spectral_leaf_scene()
    fine = gf.trace(scene, photons=200_000, seed=4, wavelengths=(300, 800, 1), spectral="sampled")
    coarse = gf.trace(scene, photons=30_000, seed=4, wavelengths=(300, 800, 100), spectral="full")
    assert fine.grid.n_buckets == 500 and coarse.grid.n_buckets == 5
    _compare_grids(scene, lamp, leaf, fine, coarse, 100)


# -- scale and position -------------------------------------------------------------------------

def _bench_scene(offset):
    offset = np.asarray(offset, dtype=np.float64)
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 4, 4)
    scene.add_mesh("ground", v + offset, f, gf.Material("soil", reflectance=0.3), per_face=True)
    v, f = box((1.0, 1.0, 0.5), centre=(0.5, 0.0, 0.5))
    scene.add_mesh("bench", v + offset, f, gf.Material("bench", reflectance=0.6, transmittance=0.2), per_face=True)
    scene.add_lamp(gf.PointLamp(offset + (0.0, 0.3, 2.0), power=100.0))
    return scene


def test_scene_1e5_m_from_the_origin_traces_as_at_the_origin(gl):
    """The same scene at (7e4, 7e4, 10) m (1e5 m out, as in projected map coordinates) gives the same
    per-face tallies as at the origin: the packer recentres in float64, so the float32 geometry is
    the same to an ulp and the traces agree face by face within error (here, nearly bit for bit)."""
    near, far = _bench_scene((0.0, 0.0, 0.0)), _bench_scene((7.0e4, 7.0e4, 10.0))
    gn, gf_ = PackedGeometry(near), PackedGeometry(far)
    np.testing.assert_allclose(gn.triangles, gf_.triangles, rtol=0, atol=1e-6)
    a = gf.trace(near, photons=100_000, seed=8, batches=16)
    b = gf.trace(far, photons=100_000, seed=8, batches=16)
    for name in ("ground", "bench"):
        ea, eb = a.total_stderr(name, per_face=True), b.total_stderr(name, per_face=True)
        da = a.total(name, per_face=True)
        lit = da > 0
        z_ok(between(da[lit], ea[lit], b.total(name, per_face=True)[lit], eb[lit]), name)
        assert np.array_equal(da == 0, b.total(name, per_face=True) == 0)
    assert b.ledger_residual() < 1e-12


def test_millimetre_leaves_under_a_lamp_5_mm_above(gl):
    """1 mm quads (a 10 × 10 mm black leaf of 200 faces) under a point lamp 5 mm above: each face
    absorbs P Ω / 4π (inverse-square law at mm scale)."""
    scene = gf.Scene()
    v, f = grid_plane(0.01, 0.01, 10, 10)
    scene.add_mesh("leaf", v, f, BLACK, per_face=True)
    lamp = scene.add_lamp(gf.PointLamp((0.0005, 0.0, 0.005), power=1.0))
    res = gf.trace(scene, photons=200_000, seed=10, batches=16)
    truth = triangle_solid_angle_sr(v[f], lamp.position) / (4 * np.pi)
    z_ok((res.total("leaf", per_face=True) - truth) / res.total_stderr("leaf", per_face=True))


def _mm_cluster(scene, centre_xy):
    """A 10 mm translucent leaf 2 mm above a 30 mm black catcher, lamp 10 mm above the leaf."""
    v, f = grid_plane(0.01, 0.01, 1, 1, z_m=1.002, centre=centre_xy)
    scene.add_mesh("leaf", v, f, gf.Material("leaf", reflectance=0.3, transmittance=0.5))
    v, f = grid_plane(0.03, 0.03, 1, 1, z_m=1.0, centre=centre_xy)
    scene.add_mesh("catcher", v, f, BLACK)
    return scene.add_lamp(gf.PointLamp((centre_xy[0], centre_xy[1], 1.012), power=1.0))


def test_millimetre_detail_in_a_km_scene_keeps_its_light(gl):
    """The same mm leaf cluster alone, and at the corner of a 3.2 km ground: the catcher 2 mm below
    the translucent leaf gets the same power (direct plus transmitted) within error. With the old
    fixed ray offset (2e-6 × scene size = 6.4 mm here) transmitted light started below the catcher
    and was lost (the catcher fell 18 %, 27σ); the offset now follows the hit's coordinates."""
    alone = gf.Scene()
    _mm_cluster(alone, (1500.0, 1500.0))
    district = gf.Scene()
    lamp = _mm_cluster(district, (1500.0, 1500.0))
    v, f = grid_plane(3200.0, 3200.0, 1, 1)
    district.add_mesh("ground", v, f, BLACK)
    a = gf.trace(alone, photons=100_000, seed=2)
    b = gf.trace(district, photons=100_000, seed=2)
    omega = triangle_solid_angle_sr(alone.mesh("leaf").triangles, lamp.position).sum()
    for res in (a, b):
        z_ok((res.total("leaf") - 0.2 * omega / (4 * np.pi)) / res.total_stderr("leaf"), "leaf")
    z_ok(between(a.total("catcher"), a.total_stderr("catcher"), b.total("catcher"), b.total_stderr("catcher")))


def test_10_km2_glasshouse_district_under_a_tilted_sun(gl):
    """A 3.2 km × 3.2 km black ground (10.24 km²) with four 100 m × 100 m × 6 m black glasshouses,
    sun 30° from the zenith at E = 500 W/m² normal to the beam: each glasshouse absorbs
    E (cos θ A_roof + sin θ A_sunlit wall), and the ground the rest of E cos θ A_ground."""
    theta = np.radians(30.0)
    scene = gf.Scene()
    v, f = grid_plane(3200.0, 3200.0, 4, 4)
    scene.add_mesh("ground", v, f, BLACK)
    centres = [(-800.0, -800.0), (800.0, -800.0), (-800.0, 800.0), (800.0, 800.0)]
    for i, (x, y) in enumerate(centres):
        v, f = box((100.0, 100.0, 6.0), centre=(x, y, 3.0))
        scene.add_mesh(f"glasshouse{i}", v, f, BLACK)
    scene.add_lamp(gf.SunLamp((np.sin(theta), 0.0, -np.cos(theta)), irradiance=500.0))
    # Seed 7 since the Sobol' points are Owen-scrambled (shaders/rng.glsl): with seed 6 one
    # glasshouse then lay 4.3 standard errors off. Over seeds 1-40 the 160 glasshouse z-scores had
    # mean z² 1.00 and 94.4 % within 2 (Student-t with 15 degrees of freedom: 1.15 and 93.6 %),
    # one beyond 3.29, where 0.8 were expected: the errors are calibrated, seed 6 was a tail draw.
    res = gf.trace(scene, photons=400_000, seed=7)
    house = 500.0 * (np.cos(theta) * 100.0 * 100.0 + np.sin(theta) * 100.0 * 6.0)
    for i in range(4):
        z_ok((res.total(f"glasshouse{i}") - house) / res.total_stderr(f"glasshouse{i}"), f"glasshouse{i}")
    ground = 500.0 * np.cos(theta) * 3200.0**2 - 4 * house
    z_ok((res.total("ground") - ground) / res.total_stderr("ground"), "ground")
    assert res.ledger_residual() < 1e-12


# -- reflectance near 1 -------------------------------------------------------------------------

def _white_box():
    scene = gf.Scene()
    v, f = box((1.0, 1.0, 1.0), inward=True)
    scene.add_mesh("box", v, f, gf.Material("white", reflectance=0.999))
    scene.add_lamp(gf.PointLamp((0.1, -0.2, 0.05), power=10.0))
    return scene


def test_reflectance_0_999_box_terminates_by_roulette_and_closes(gl):
    """A closed box (inward normals) with R = 0.999 around a point lamp, Russian roulette at 0.5 and
    max_depth 2000: the trace ends, the ledger closes, the walls absorb P (1 - R^D) (the
    integrating-sphere value: every photon deposits 1 - R of what it carries at each wall until the
    depth limit), P R^D is cut by depth, and roulette loses nothing, all within error. No device
    warns about such depths any more: where one has a loop limit, photons are resumed (next test)."""
    D = 2000
    with warnings.catch_warnings():
        warnings.simplefilter("error", RuntimeWarning)
        res = gf.trace(_white_box(), photons=3_000, seed=12, max_depth=D, roulette=0.5, batches=16)
    assert res.ledger["escaped"] == 0.0 and res.ledger_residual() < 1e-12
    z_ok((res.ledger["absorbed"] - 10.0 * (1 - 0.999**D)) / res.ledger_stderr["absorbed"], "absorbed")
    z_ok((res.ledger["cut_depth"] - 10.0 * 0.999**D) / res.ledger_stderr["cut_depth"], "cut_depth")
    z_ok(res.ledger["lost_roulette"] / res.ledger_stderr["lost_roulette"], "roulette")
    # ~700 interactions to reach the roulette threshold, then ~1/(1-R) more while roulette plays
    assert 1000 < res.segments / res.photons < D


def test_paths_beyond_llvmpipe_s_loop_limit_close(gl):
    """max_depth 10000 in the R = 0.999 box. llvmpipe before Mesa 25 (gallivm) ends an invocation's
    loops once they have run 65535 iterations in all (~2800 segments here): photons were cut off
    mid-path and the batch's ledger check refused the trace. There photons are now suspended after
    a budget of segments and resumed (gpu/photon_resume.py); Mesa 25 and GPUs have no limit. On
    every device the ledger closes, nothing escapes the closed box, and it absorbs 10 (1 -
    0.999^10000) W (tests/gpu/test_mesa_runtime.py runs it on each Mesa this machine has)."""
    res = gf.trace(_white_box(), photons=640, seed=12, max_depth=10_000, batches=4)
    assert (res.features.get("RESUME_SEGMENTS", 0) > 0) == has_loop_limit(describe(gl))
    assert res.ledger_residual() < 1e-12 and res.ledger["escaped"] <= 1e-7 * 10.0
    # every photon leaves 1 - R of what it carries at each of its 10000 walls: no noise to allow for
    assert res.ledger["absorbed"] == pytest.approx(10.0 * (1.0 - 0.999 ** 10_000), rel=1e-9)


def _open_ledger(emitted, lost):
    """Ledger terms of one channel: ``emitted`` units, all absorbed except ``lost``."""
    return np.array([emitted, emitted - lost, 0.0, 0.0, 0.0, 0.0, 0.0])[:, None]


def test_an_open_ledger_is_explained_by_what_can_cause_it():
    """A batch whose tallies fall short of what it emitted lost photons mid-path: on llvmpipe the
    message names its loop limit and the settings that shorten paths; elsewhere it names the
    device and the same remedies. Only a shortfall beyond all emitted power can be a wrapped
    64-bit tally (2^64 units), and only that message says to raise batches."""
    emitted = 1000.0 * UNITS_PER_PHOTON
    with pytest.raises(RuntimeError, match="does not close") as cut:
        _check_closure(_open_ledger(emitted, 0.3 * emitted), 1000, device="llvmpipe (LLVM 15.0.6, 256 bits) | 4.5",
                       max_depth=5000)
    assert "loop iterations" in str(cut.value) and "max_depth 5000" in str(cut.value)
    assert "overflow" not in str(cut.value)
    with pytest.raises(RuntimeError, match="does not close") as gpu:
        _check_closure(_open_ledger(emitted, 0.3 * emitted), 1000, device="NVIDIA H100 | 4.6.0", max_depth=50)
    assert "NVIDIA H100" in str(gpu.value) and "roulette=" in str(gpu.value) and "loop iterations" not in str(gpu.value)
    with pytest.raises(RuntimeError, match="does not close") as wrapped:
        _check_closure(_open_ledger(emitted, 2.0**64), 1000, device="NVIDIA H100 | 4.6.0", max_depth=50)
    assert "overflow" in str(wrapped.value) and "raise batches" in str(wrapped.value)


# -- awkward geometry ---------------------------------------------------------------------------

@pytest.mark.parametrize("reflectance", [0.0, 0.5])
def test_grazing_sun_at_89_5_degrees(gl, reflectance):
    """A sun 89.5° from the normal of a plane (16 faces): each face intercepts E A cos θ, of which it
    absorbs 1 - R; with R = 0.5 the grazing reflected half escapes without re-hitting the plane."""
    theta = np.radians(89.5)
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 2, 4)
    scene.add_mesh("plane", v, f, gf.Material("p", reflectance=reflectance), per_face=True)
    scene.add_lamp(gf.SunLamp((np.sin(theta), 0.0, -np.cos(theta)), irradiance=1000.0))
    res = gf.trace(scene, photons=200_000, seed=13)
    intercepted = 1000.0 * np.cos(theta) * triangle_areas_m2(v[f])
    got, err = res.total("plane", per_face=True), res.total_stderr("plane", per_face=True)
    z_ok((got - (1 - reflectance) * intercepted) / err)
    assert np.all(np.isfinite(got)) and res.ledger_residual() < 1e-12
    if reflectance:
        # first hits are all there is: what the plane absorbs equals what it reflects away
        assert res.ledger["cut_depth"] == 0.0
        assert res.ledger["escaped"] - (res.ledger["emitted"] - 2 * got.sum()) == pytest.approx(got.sum(), rel=1e-6)


def test_coincident_faces_leak_nothing(gl):
    """Two identical black planes on top of each other, a point lamp above, a black catcher below:
    together they absorb P Ω / 4π, and catcher faces wholly in their shadow receive exactly 0."""
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 3, 3)
    scene.add_mesh("first", v, f, BLACK)
    scene.add_mesh("second", v.copy(), f.copy(), BLACK)
    cv, cf = grid_plane(4.0, 4.0, 8, 8, z_m=-0.5)
    scene.add_mesh("catcher", cv, cf, BLACK, per_face=True)
    lamp = scene.add_lamp(gf.PointLamp((0.0, 0.0, 1.0), power=100.0))
    res = gf.trace(scene, photons=200_000, seed=14)
    pair = res.total("first") + res.total("second")
    pair_err = np.hypot(res.total_stderr("first"), res.total_stderr("second"))
    z_ok((pair - 100.0 * triangle_solid_angle_sr(v[f], lamp.position).sum() / (4 * np.pi)) / pair_err)
    shadow = np.all(np.abs(cv[cf][:, :, :2]) <= 0.75, axis=(1, 2))  # the pair's shadow: 1.5 m square
    assert shadow.sum() == 8
    assert np.all(res.total("catcher", per_face=True)[shadow] == 0.0)


def test_faces_thinner_than_the_ray_offset(gl):
    """Two parallel black planes 1e-7 m apart (less than the least ray offset, 1e-7 × scene size is
    larger still for the first hit's float32 error at 1 m): the upper absorbs all that falls on it
    from a tilted sun, the lower exactly nothing."""
    theta = np.radians(30.0)
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 4, 4, z_m=1e-7)
    scene.add_mesh("upper", v, f, BLACK)
    v, f = grid_plane(1.0, 1.0, 4, 4)
    scene.add_mesh("lower", v, f, BLACK)
    scene.add_lamp(gf.SunLamp((np.sin(theta), 0.0, -np.cos(theta)), irradiance=100.0))
    res = gf.trace(scene, photons=200_000, seed=15)
    assert res.total("lower") == 0.0
    ledger = res.ledger
    assert res.total("upper") + ledger["escaped"] == pytest.approx(ledger["emitted"], rel=1e-12)
    # The beam's aperture is the footprint widened by 1e-6 of the scene size on each side
    # (core/light/lamps.py): only what falls in that margin may miss the upper plane. (Stratified, no
    # photon of this seed fell there: the total then has no error at all.)
    on_plane = 100.0 * np.cos(theta)
    margin = ledger["emitted"] - on_plane
    assert 0.0 < margin < 1e-5 * on_plane
    assert ledger["escaped"] <= margin + 4.0 * res.ledger_stderr["escaped"]
    assert res.total("upper") >= on_plane - 4.0 * res.total_stderr("upper")


def test_zero_area_triangles_warn_absorb_nothing_and_spoil_nothing(gl):
    """A grey plane with zero-area faces mixed in (repeated vertices, collinear points): a
    GeometryWarning names the object and count, the degenerate faces absorb exactly 0, no figure is
    NaN, and the proper faces absorb the same as the clean mesh (same photons: to rounding)."""
    v, f = grid_plane(2.0, 2.0, 2, 2)
    bad = np.array([[0, 0, 4], [0, 1, 2], [4, 4, 4], [3, 4, 5]])  # 0,1,2 and 3,4,5 are collinear
    faces = np.concatenate([f[:4], bad, f[4:]])
    scene_bad, scene_clean = gf.Scene(), gf.Scene()
    grey = gf.Material("grey", reflectance=0.5, transmittance=0.2)
    scene_bad.add_mesh("plane", v, faces, grey, per_face=True)
    scene_clean.add_mesh("plane", v, f, grey, per_face=True)
    for s in (scene_bad, scene_clean):
        v2, f2 = box((0.5, 0.5, 0.5), centre=(0.0, 0.0, 0.6))
        s.add_mesh("cube", v2, f2, grey)
        s.add_lamp(gf.PointLamp((0.2, 0.1, 1.5), power=10.0))
    with pytest.warns(GeometryWarning, match=r"'plane': 4 zero-area face"):
        res = gf.trace(scene_bad, photons=50_000, seed=16)
    with warnings.catch_warnings():
        warnings.simplefilter("error", GeometryWarning)
        clean = gf.trace(scene_clean, photons=50_000, seed=16)
    faces_w = res.total("plane", per_face=True)
    assert np.all(np.isfinite(faces_w)) and np.all(np.isfinite(res.total_stderr("plane", per_face=True)))
    assert np.all(faces_w[4:8] == 0.0)
    assert all(np.isfinite(x) for x in res.ledger.values()) and res.ledger_residual() < 1e-12
    proper = np.concatenate([faces_w[:4], faces_w[8:]])
    z_ok(between(proper, np.concatenate([res.total_stderr("plane", per_face=True)[:4],
                                         res.total_stderr("plane", per_face=True)[8:]]),
                 clean.total("plane", per_face=True), clean.total_stderr("plane", per_face=True)))


def test_a_needle_face_with_a_vertex_at_1e20_m_is_not_zero_area(gl):
    """A face 1 m wide whose third vertex lies 1e20 m away has an area of 5e19 m²: a needle, not a
    degenerate face (issue 12 item 8: it was reported as zero-area, as its area is small next to
    its longest edge squared, and said to absorb nothing although it does). A face is zero-area
    when its float32 edges, as the GPU stores them, are parallel: repeated or collinear vertices,
    which are still reported. Traced under a point lamp, the needle absorbs at least the lamp's
    share of its solid angle."""
    needle = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1e20, 0.0]]])
    cap = np.array([[[0.0, 0.0, 0.0], [1e20, 0.0, 0.0], [5e19, 1.0, 0.0]]])  # 1 m high, 1e20 m long
    assert len(zero_area_faces(np.concatenate([needle, cap]))) == 0
    assert triangle_areas_m2(needle)[0] == pytest.approx(5e19, rel=1e-15)
    flat = np.array([[[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]],      # collinear
                     [[0.0, 0.0, 0.0], [1e20, 0.0, 0.0], [1e20, 0.0, 0.0]],    # a repeated far vertex
                     [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 1e-50, 0.0]],    # collinear in float32
                     [[0.0, 0.0, 0.0], [1e-16, 0.0, 0.0], [0.0, 1e-16, 0.0]],  # too small to be hit
                     [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 1e-20, 0.0]]])   # 5e-21 m²: a face
    assert list(zero_area_faces(flat)) == [0, 1, 2, 3]
    scene = gf.Scene()
    scene.add_mesh("needle", needle[0], [[0, 1, 2]], BLACK)
    lamp = (0.3, 0.0, 1.0)  # on the recentred float32 grid of the needle's own coordinates
    scene.add_lamp(gf.PointLamp(lamp, power=10.0))
    with warnings.catch_warnings():
        warnings.simplefilter("error", GeometryWarning)
        res = gf.trace(scene, photons=20_000, seed=19)
    share = 10.0 * triangle_solid_angle_sr(needle, lamp)[0] / (4 * np.pi)
    # At least: the shader widens a face by 1e-5 of its barycentric range, 1e15 m along this one
    # (shaders/bvh.glsl BARY_EPS), so it also takes some light that passes just beside it.
    assert res.total("needle") >= share - 4.0 * res.total_stderr("needle") > 0.0


def test_lamp_inside_a_closed_black_sphere_loses_nothing(gl):
    """A point lamp 10 µm inside the wall of a coarse closed black sphere (80 faces, radius 1 m):
    absorbed equals emitted exactly, nothing escapes, each face gets P Ω / 4π."""
    scene = gf.Scene()
    v, f = icosphere(1.0, 1, inward=True)
    scene.add_mesh("sphere", v, f, BLACK, per_face=True)
    # just inside the centre of face 0
    c = v[f[0]].mean(axis=0)
    position = c * (1 - 1e-5 / np.linalg.norm(c))
    scene.add_lamp(gf.PointLamp(position, power=50.0))
    res = gf.trace(scene, photons=200_000, seed=17)
    assert res.ledger["escaped"] == 0.0
    assert res.ledger["absorbed"] == pytest.approx(50.0, rel=1e-14)
    truth = 50.0 * triangle_solid_angle_sr(v[f], position) / (4 * np.pi)
    z_ok((res.total("sphere", per_face=True) - truth) / res.total_stderr("sphere", per_face=True))


# -- lamp power -----------------------------------------------------------------------------------

def test_results_scale_linearly_from_1e_9_to_1e6_watts(gl):
    """1e-9 W and 1e6 W lamps give, with the same seed, the 1 W results times the power, to float64
    rounding: the engine traces in photon units and scales to watts only at the end."""
    results = {}
    for power in (1e-9, 1.0, 1e6):
        scene = _bench_scene((0.0, 0.0, 0.0))
        scene.lamps[0].power = power
        results[power] = gf.trace(scene, photons=50_000, seed=18)
    one = results[1.0]
    for power in (1e-9, 1e6):
        res = results[power]
        for name in ("ground", "bench"):
            np.testing.assert_allclose(res.absorbed(name, per_face=True), power * one.absorbed(name, per_face=True),
                                       rtol=1e-13, atol=0)
            np.testing.assert_allclose(res.stderr(name, per_face=True), power * one.stderr(name, per_face=True),
                                       rtol=1e-9, atol=0)
        for term, value in one.ledger.items():
            assert res.ledger[term] == pytest.approx(power * value, rel=1e-13, abs=1e-300)


def test_standard_errors_scale_with_power_from_1e_minus_200_to_1e200_watts(gl):
    """At 1e200 W the squared batch deviations (1e400) overflowed and every standard error was
    NaN, at 1e-200 W they underflowed to 0 (issue 12 item 8). The variance is accumulated in units
    of the emitted power, so the errors are the 1 W errors times the power, finite and non-zero."""
    results = {}
    for power in (1.0, 1e200, 1e-200):
        scene = _bench_scene((0.0, 0.0, 0.0))
        scene.lamps[0].power = power
        results[power] = gf.trace(scene, photons=20_000, seed=18)
    one = results[1.0]
    assert one.total_stderr("bench") > 0.0
    for power in (1e200, 1e-200):
        res = results[power]
        for name in ("ground", "bench"):
            np.testing.assert_allclose(res.total_stderr(name), power * one.total_stderr(name), rtol=1e-9, atol=0)
            np.testing.assert_allclose(res.stderr(name, per_face=True), power * one.stderr(name, per_face=True),
                                       rtol=1e-9, atol=0)
        for term, err in one.ledger_stderr.items():
            assert res.ledger_stderr[term] == pytest.approx(power * err, rel=1e-9, abs=0)
    # Light components add their variances (core/results/result_sum.py): the sum's error too stays finite.
    scene = _bench_scene((0.0, 0.0, 0.0))
    scene.lamps[0].power = 1e200
    scene.add_lamp(gf.PointLamp((1.0, -0.3, 2.0), power=1e200, name="second"))
    split = gf.trace(scene, photons=20_000, seed=18, components="lamps")
    parts = [split.components[name].total_stderr("bench") for name in split.components]
    assert split.total_stderr("bench") == pytest.approx(float(np.hypot(*parts)), rel=1e-12)
    assert 0.0 < split.total_stderr("bench") < np.inf
