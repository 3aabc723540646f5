"""Geometry read as buffer textures (gpu/buffer_textures.py): the same photons, the same answers to
the last bit as through storage buffers, for flat scenes, instances and sensors; the storage path
where the context cannot address the buffers or the user asks for it."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.gpu import buffer_textures
from greenflux.scenes.greenhouse import sensor_grid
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
