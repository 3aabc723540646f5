"""How the GPU reads the geometry and schedules the photons must not change a bit of the answer:
buffer textures (gpu/buffer_textures.py) against storage buffers, persistent lanes
(gpu/persistent_lanes.py) against one photon per invocation, 4-wide against binary BVH nodes
(gpu/packing.py pack_wide_nodes), for flat scenes, instances and
sensors, full and one-channel spectra; the storage path where the context cannot address the
buffers; bad choices refused by name."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.gpu import buffer_textures, packing, persistent_lanes
from greenflux.gpu.mesa_runtime import has_loop_limit
from greenflux.scenes.greenhouse import sensor_grid
from greenflux.scenes.paper import complex_scene
from greenflux.scenes.primitives import grid_plane, icosphere


def _scene():
    """Spheres (one as an instance), a floor, a sensor grid, a spot lamp: every read path."""
    scene = gf.Scene()
    v, f = grid_plane(4.0, 4.0, 4, 4)
    scene.add_mesh("floor", v, f, gf.Material("floor", reflectance=0.4), per_face=True)
    sv, sf = icosphere(0.3, 2)
    grey = gf.Material("grey", reflectance=0.5, transmittance=0.2)
    scene.add_mesh("ball", sv + (0.5, 0.2, 0.6), sf, grey, per_face=True)
    scene.add_prototype("ball", sv, sf, grey)
    placement = np.eye(4)
    placement[:3, 3] = (-0.6, -0.4, 0.8)
    scene.add_instance("ball copy", "ball", placement)
    scene.add_sensor("grid", *sensor_grid(3.0, 3.0, 6, 6, height_m=1.4))
    scene.add_lamp(gf.SpotLamp((0.0, 0.0, 3.0), (0, 0, -1), half_angle=50.0, power=300.0))
    return scene


def _answers(res):
    return (np.array([res.total(name) for name in res.objects]), res.total("floor", per_face=True),
            res.irradiance("grid"), np.array(list(res.ledger.values())))


@pytest.mark.parametrize("spectral", ["auto", "full"])
def test_texture_reads_give_the_storage_reads_answers_to_the_bit(gl, monkeypatch, spectral):
    scene = _scene()
    runs = {}
    for reads in ("storage", "texture"):
        monkeypatch.setenv(buffer_textures.READS_ENV, reads)
        runs[reads] = gf.trace(scene, photons=40_000, seed=5, spectral=spectral, wavelengths=(400, 700, 20))
    assert runs["texture"].features["GEOMETRY_TEXTURES"] is True
    assert runs["storage"].features["GEOMETRY_TEXTURES"] is False
    assert runs["texture"].segments == runs["storage"].segments
    for a, b in zip(_answers(runs["storage"]), _answers(runs["texture"])):
        np.testing.assert_array_equal(a, b)
    assert runs["texture"].irradiance("grid").sum() > 0.0
    assert runs["texture"].ledger_residual() < 1e-12


def test_buffers_beyond_the_contexts_texel_limit_are_read_as_storage(gl, monkeypatch):
    """A context that addresses fewer texels than the nodes take (GL 4.3 promises only 65 536)
    traces through the storage buffers, with the same answers."""
    scene = _scene()
    default = gf.trace(scene, photons=20_000, seed=6)
    monkeypatch.setattr(buffer_textures, "max_texels", lambda ctx: 16)
    limited = gf.trace(scene, photons=20_000, seed=6)
    assert default.features["GEOMETRY_TEXTURES"] and not limited.features["GEOMETRY_TEXTURES"]
    for a, b in zip(_answers(default), _answers(limited)):
        np.testing.assert_array_equal(a, b)


def test_the_context_reports_a_texel_limit(gl):
    with gl:
        assert buffer_textures.max_texels(gl) >= 65536  # OpenGL 4.3's least GL_MAX_TEXTURE_BUFFER_SIZE


def test_an_unknown_read_choice_is_refused_by_name(gl, monkeypatch):
    monkeypatch.setenv(buffer_textures.READS_ENV, "images")
    with pytest.raises(ValueError, match="GREENFLUX_GEOMETRY_READS='images'"):
        gf.trace(_scene(), photons=1000, seed=1)


@pytest.mark.parametrize("spectral", ["sampled", "full"])
def test_persistent_lanes_give_one_photon_per_invocations_answers_to_the_bit(gl, monkeypatch, spectral):
    """3 workgroups (192 lanes, about 100 photons each, so lanes start photons mid-dispatch) against
    one photon per invocation."""
    scene = _scene()
    runs = {}
    for groups in ("0", "3"):
        monkeypatch.setenv(persistent_lanes.LANE_GROUPS_ENV, groups)
        runs[groups] = gf.trace(scene, photons=20_000, seed=7, spectral=spectral, wavelengths=(400, 700, 20),
                                dispatch_photons=20_000)
    assert runs["3"].features["PERSISTENT_LANES"] and not runs["0"].features["PERSISTENT_LANES"]
    assert runs["3"].segments == runs["0"].segments
    for a, b in zip(_answers(runs["0"]), _answers(runs["3"])):
        np.testing.assert_array_equal(a, b)


def test_persistent_lanes_are_the_default_only_on_llvmpipe_without_a_loop_limit(gl, monkeypatch):
    monkeypatch.delenv(persistent_lanes.LANE_GROUPS_ENV, raising=False)
    llvmpipe_25 = "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 25.0.7 | Mesa"
    llvmpipe_22 = "llvmpipe (LLVM 15.0.6, 256 bits) | 4.5 (Core Profile) Mesa 22.3.6 | Mesa/X.org"
    nvidia = "NVIDIA H100 80GB HBM3/PCIe/SSE2 | 4.6.0 NVIDIA 550.54.15 | NVIDIA Corporation"
    monkeypatch.setenv("LP_NUM_THREADS", "3")
    assert persistent_lanes.lane_groups(llvmpipe_25) == 3 * persistent_lanes.GROUPS_PER_THREAD
    assert persistent_lanes.lane_groups(llvmpipe_22) == 0 and persistent_lanes.lane_groups(nvidia) == 0
    res = gf.trace(_scene(), photons=2000, seed=1)
    assert res.features["PERSISTENT_LANES"] == (not has_loop_limit(res.device) and "llvmpipe" in res.device)


@pytest.mark.parametrize("value", ["many", "-2"])
def test_a_bad_lane_group_count_is_refused_by_name(gl, monkeypatch, value):
    monkeypatch.setenv(persistent_lanes.LANE_GROUPS_ENV, value)
    with pytest.raises(ValueError, match="GREENFLUX_LANE_GROUPS"):
        gf.trace(_scene(), photons=1000, seed=1)


@pytest.mark.parametrize("spectral", ["auto", "full"])
def test_wide_nodes_give_the_binary_nodes_answers_with_half_the_visits(gl, monkeypatch, spectral):
    """The paper's cubes (300 of them) with a sensor grid: the same photons meet the same
    triangles whichever tree they walk, in about half the node visits. (Only which of two
    triangles at exactly the same distance wins may differ: here on llvmpipe the answers are the
    same to the bit; the test allows what such ties could move, within the errors.) Instanced
    scenes keep binary nodes."""
    scene = complex_scene(cubes=300)
    scene.add_sensor("grid", *sensor_grid(4.0, 4.0, 8, 8, height_m=2.5))
    runs = {}
    for width in ("2", "4"):
        monkeypatch.setenv(packing.BVH_WIDTH_ENV, width)
        runs[width] = gf.trace(scene, photons=40_000, seed=8, spectral=spectral, wavelengths=(400, 700, 20),
                               count_traversal=True)
    binary, wide = runs["2"], runs["4"]
    assert wide.features["WIDE_BVH"] and not binary.features["WIDE_BVH"]
    assert wide.segments == pytest.approx(binary.segments, rel=1e-3)
    for name in binary.objects:
        assert abs(wide.total(name) - binary.total(name)) <= 4 * np.hypot(wide.total_stderr(name),
                                                                         binary.total_stderr(name)) + 1e-12, name
    np.testing.assert_allclose(wide.irradiance("grid"), binary.irradiance("grid"),
                               atol=float(4 * binary.irradiance_stderr("grid").max()) + 1e-12)
    visits = wide.traversal["node_visits"] / binary.traversal["node_visits"]
    assert 0.4 < visits < 0.65, visits
    assert wide.traversal["triangle_tests"] <= binary.traversal["triangle_tests"]
    monkeypatch.setenv(packing.BVH_WIDTH_ENV, "4")
    assert not gf.trace(_scene(), photons=2000, seed=1).features["WIDE_BVH"]  # instances: binary
    monkeypatch.delenv(packing.BVH_WIDTH_ENV)
    assert not gf.trace(scene, photons=2000, seed=1).features["WIDE_BVH"]  # binary by default


def test_an_unknown_bvh_width_is_refused_by_name(gl, monkeypatch):
    monkeypatch.setenv(packing.BVH_WIDTH_ENV, "8")
    with pytest.raises(ValueError, match="GREENFLUX_BVH_WIDTH='8'"):
        gf.trace(complex_scene(cubes=10), photons=1000, seed=1)
