"""Bad scenes and settings fail with an error naming the culprit, before anything is traced."""

import datetime

import numpy as np
import pytest

import greenflux as gf
from greenflux.gpu.context import create_context
from greenflux.scenes.primitives import grid_plane


class NoContext:
    """Stands in for the GL context to prove validation happens before any GPU work."""

    def __getattr__(self, name):
        raise AssertionError(f"the GL context was used ({name}) although the input was invalid")


def plane_scene(material=None, lamp=None):
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 1, 1)
    scene.add_mesh("bench", v, f, material or gf.Material("grey"))
    scene.add_lamp(lamp or gf.PointLamp((0, 0, 1), power=10.0))
    return scene


def test_empty_scene():
    with pytest.raises(gf.InputError, match="empty"):
        gf.trace(gf.Scene(), photons=100, context=NoContext())


def test_scene_without_lamps():
    scene = gf.Scene()
    v, f = grid_plane(1.0, 1.0, 1, 1)
    scene.add_mesh("bench", v, f, gf.Material("grey"))
    with pytest.raises(gf.InputError, match="no lamps"):
        gf.trace(scene, photons=100, context=NoContext())


@pytest.mark.parametrize("bad", [np.nan, np.inf, -np.inf])
def test_non_finite_vertex_names_object_and_vertex(bad):
    v, f = grid_plane(1.0, 1.0, 1, 1)
    v[2, 1] = bad
    with pytest.raises(gf.InputError, match=r"object 'leaf 7'.*vertex 2"):
        gf.Scene().add_mesh("leaf 7", v, f, gf.Material("grey"))


def test_face_index_out_of_range():
    v, f = grid_plane(1.0, 1.0, 1, 1)
    f[1, 2] = 99
    with pytest.raises(gf.InputError, match=r"object 'stem'.*face 1"):
        gf.Scene().add_mesh("stem", v, f, gf.Material("grey"))


def test_messages_show_the_numbers_as_written_under_any_numpy():
    """numpy 2 (Blender 5.1) reprs its scalars as np.float64(nan); the culprit's value must read
    the same as under numpy 1.26."""
    from greenflux.core.light.photometry import Photometry
    v, f = grid_plane(1.0, 1.0, 1, 1)
    bad_v, bad_f = v.copy(), f.copy()
    bad_v[2, 1], bad_f[1, 2] = np.nan, 99
    cd = np.ones((2, 3))
    cd[:, 1] = -1.0
    when = datetime.datetime(2024, 6, 21, 12, tzinfo=datetime.timezone.utc)
    for make, shown in (
            (lambda: gf.Scene().add_mesh("leaf", bad_v, f, gf.Material("grey")), "(0.5, nan, 0.0)"),
            (lambda: gf.Scene().add_mesh("stem", v, bad_f, gf.Material("grey")), "(0, 3, 99)"),
            (lambda: gf.Spectrum([400.0, np.nan], [1.0, 2.0]), "index 1 is nan;"),
            (lambda: gf.Spectrum([400.0, 500.0], [1.0, np.inf]), "(500 nm) is inf"),
            (lambda: Photometry([0.0, 360.0], [0.0, 90.0, 180.0], cd), "γ=90 is -1.0;"),
            (lambda: gf.solar_position(99.0, 5.0, when), "got 99.0"),
            (lambda: gf.solar_position([10.0, 99.0], 5.0, when), "got 99.0")):
        with pytest.raises(gf.InputError) as err:
            make()
        assert shown in str(err.value) and "np." not in str(err.value)


def test_duplicate_object_name():
    scene = plane_scene()
    v, f = grid_plane(1.0, 1.0, 1, 1)
    with pytest.raises(gf.InputError, match="'bench' is already"):
        scene.add_mesh("bench", v, f, gf.Material("grey"))


def test_reflectance_plus_transmittance_above_one_names_material_and_wavelength():
    nm = np.array([300.0, 600.0, 800.0])
    leaf = gf.Material("bad leaf", reflectance=gf.Spectrum(nm, [0.4, 0.7, 0.4]), transmittance=0.4)
    with pytest.raises(gf.InputError, match=r"'bad leaf'.*600 nm"):
        gf.trace(plane_scene(leaf), photons=100, context=NoContext())


@pytest.mark.parametrize("make", [lambda: gf.PointLamp((0, 0, 1), power=-1.0),
                                  lambda: gf.SpotLamp((0, 0, 1), (0, 0, -1), 20.0, power=-5.0),
                                  lambda: gf.PointLamp((0, 0, 1), photon_flux_umol_s=-3.0),
                                  lambda: gf.SunLamp((0, 0, -1), irradiance=float("nan"))])
def test_negative_or_nan_power(make):
    with pytest.raises(gf.InputError, match="lamp"):
        make()


@pytest.mark.parametrize("width", [0.5, 101, 0])
def test_bucket_width_outside_1_to_100_nm(width):
    with pytest.raises(gf.InputError, match="width_nm"):
        gf.trace(plane_scene(), photons=100, wavelengths=(300, 800, width), context=NoContext())


@pytest.mark.parametrize("field, kwargs", [("photons", {"photons": 0}), ("max_depth", {"max_depth": 0}),
                                           ("seed", {"seed": -1}), ("min_power", {"min_power": 1.5}),
                                           ("spectral", {"spectral": "rgb"})])
def test_bad_settings_name_the_field(field, kwargs):
    with pytest.raises(gf.InputError, match=field):
        gf.trace(plane_scene(), **{"photons": 100, **kwargs}, context=NoContext())


def test_lamps_outside_the_traced_range():
    spd = gf.Spectrum([900.0, 1000.0], [1.0, 1.0], name="infrared")
    scene = plane_scene(lamp=gf.PointLamp((0, 0, 1), power=10.0, spectrum=spd))
    with pytest.raises(gf.InputError, match="no power inside the traced wavelength range"):
        gf.trace(scene, photons=100, context=NoContext())


def test_no_usable_gl_context():
    with pytest.raises(gf.GLContextError, match=r"egl: .*Install Mesa"):
        create_context("egl", libegl="/nonexistent/libEGL.so.1")
    with pytest.raises(gf.GLContextError, match="osmesa"):
        create_context("osmesa", library="/nonexistent/libOSMesa.so.8")
    with pytest.raises(gf.GLContextError, match="unknown GL backend"):
        create_context("vulkan")


INTEGER_SETTINGS = {"photons": 2_000, "max_depth": 12, "seed": 7, "batches": 8, "dispatch_photons": 4_096}


@pytest.mark.parametrize("field", INTEGER_SETTINGS)
@pytest.mark.parametrize("kind", [np.int64, np.int32, np.uint16, float, np.float64])
def test_integer_settings_take_any_integral_number(field, kind):
    """numpy integers and integral floats (1e4, 20000.0) are the integers they hold (issue 12
    item 8: photons=np.int64(20000) was refused while photons=1e4 passed)."""
    given = gf.TraceSettings.make(**{**INTEGER_SETTINGS, field: kind(INTEGER_SETTINGS[field])})
    plain = gf.TraceSettings.make(**INTEGER_SETTINGS)
    assert given == plain and type(getattr(given, field)) is int


@pytest.mark.parametrize("field", INTEGER_SETTINGS)
@pytest.mark.parametrize("value", [1.5, np.float32(2.5), True, np.bool_(True), "100", float("nan"), float("inf"), None])
def test_integer_settings_refuse_what_is_not_an_integral_number(field, value):
    if field == "photons" and value is None:  # None is photons' documented default
        return
    with pytest.raises(gf.InputError, match=rf"^{field} must be an integer, got "):
        gf.trace(plane_scene(), **{**INTEGER_SETTINGS, field: value}, context=NoContext())


def test_real_settings_take_numpy_scalars():
    s = gf.TraceSettings.make(photons=2_000, roulette=np.float32(0.25), target_error=np.float32(0.5),
                              time_limit=np.int64(60))
    assert (s.roulette, s.target_error, s.time_limit) == (0.25, 0.5, 60.0)
    assert all(type(x) is float for x in (s.roulette, s.target_error, s.time_limit))
