"""Spectrum charts of a trace as packed images in real (headless) Blender: one per measured object,
saved inside the .blend (so they survive moving it), replaced by the next trace, removed by Clear
Results; instanced objects get one only when instanced once."""

import os

import numpy as np
import pytest

from greenflux.bridge.charts import CHART_PROPERTY, OWNER_PROPERTY, chart_owners

PHOTONS = 20_000


def _plane(bpy, name, measure, z=0.0, link=True):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([(-1, -1, 0), (1, -1, 0), (1, 1, 0), (-1, 1, 0)], [], [(0, 1, 2, 3)])
    black = bpy.data.materials.get("black") or bpy.data.materials.new("black")
    black.greenflux.reflectance = black.greenflux.transmittance = 0.0
    mesh.materials.append(black)
    obj = bpy.data.objects.new(name, mesh)
    obj.location.z = z
    obj.greenflux.measure = measure
    if link:
        bpy.context.scene.collection.objects.link(obj)
    return obj


def _lamp(bpy):
    light = bpy.data.lights.new("Lamp", "POINT")
    light.greenflux.power_mode, light.greenflux.power_w = "RADIANT", 100.0
    obj = bpy.data.objects.new("Lamp", light)
    obj.location = (0.0, 0.0, 2.0)
    bpy.context.scene.collection.objects.link(obj)


def _scene(bpy):
    """A point lamp over a black plane measured per face and a smaller one measured per object."""
    bpy.context.scene.greenflux.photons = PHOTONS
    ground = _plane(bpy, "Ground", "FACE")
    bench = _plane(bpy, "Bench", "OBJECT", z=0.5)
    bench.scale = (0.3, 0.3, 1.0)
    _lamp(bpy)
    return ground, bench


def _trace(bpy):
    assert bpy.ops.greenflux.trace() == {"FINISHED"}


def _chart(bpy, obj):
    """The object's chart image, checked: packed, named after it, marked as GreenFlux's."""
    image = bpy.data.images[obj[CHART_PROPERTY]]
    assert image.name == f"GreenFlux chart: {obj.name}"
    assert image.packed_file is not None and image.get(OWNER_PROPERTY) == obj.name
    return image


def _chart_images(bpy):
    return sorted(i.name for i in bpy.data.images if i.get(OWNER_PROPERTY) is not None)


def _pixels(image):
    values = np.empty(image.size[0] * image.size[1] * image.channels, dtype=np.float32)
    image.pixels.foreach_get(values)
    return values


def test_trace_packs_a_chart_of_every_measured_object(blender):
    from greenflux.panels.charts import chart_icon_id

    bpy = blender
    ground, bench = _scene(bpy)
    _trace(bpy)
    assert _chart_images(bpy) == ["GreenFlux chart: Bench", "GreenFlux chart: Ground"]
    for obj in (ground, bench):
        image = _chart(bpy, obj)
        width, height = image.size
        assert width > 200 and height > 100  # write_chart's 640 × 360
        # the PNG it was loaded from is gone: only the packed copy holds it
        assert not os.path.exists(image.packed_files[0].filepath)
        assert np.ptp(_pixels(image)) > 0.5  # a drawn chart, not a blank
        assert chart_icon_id(obj) == image.preview.icon_id
    assert CHART_PROPERTY not in bpy.data.objects["Lamp"]


def test_charts_survive_moving_the_blend(blender, tmp_path):
    bpy = blender
    ground, _ = _scene(bpy)
    _trace(bpy)
    before = _pixels(_chart(bpy, ground))
    saved, moved = tmp_path / "saved", tmp_path / "elsewhere"
    saved.mkdir()
    moved.mkdir()
    bpy.ops.wm.save_as_mainfile(filepath=str(saved / "traced.blend"))
    os.replace(saved / "traced.blend", moved / "traced.blend")
    bpy.ops.wm.read_factory_settings(use_empty=True)
    assert _chart_images(bpy) == []
    bpy.ops.wm.open_mainfile(filepath=str(moved / "traced.blend"))
    image = _chart(bpy, bpy.data.objects["Ground"])
    assert tuple(image.size) == (640, 360) and image.has_data  # size loads the packed PNG
    np.testing.assert_array_equal(_pixels(image), before)
    assert _chart_images(bpy) == ["GreenFlux chart: Bench", "GreenFlux chart: Ground"]


def test_a_second_trace_replaces_the_charts(blender):
    bpy = blender
    ground, bench = _scene(bpy)
    _trace(bpy)
    first = _pixels(_chart(bpy, ground))
    bpy.context.scene.greenflux.seed += 1
    bench.greenflux.measure = "NONE"  # no longer measured: its old chart goes too
    _trace(bpy)
    assert _chart_images(bpy) == ["GreenFlux chart: Ground"] and len(bpy.data.images) == 1
    assert CHART_PROPERTY not in bench
    assert not np.array_equal(_pixels(_chart(bpy, ground)), first)  # another seed, another chart


def test_clear_results_removes_the_charts(blender):
    from greenflux.panels.charts import chart_icon_id

    bpy = blender
    ground, bench = _scene(bpy)
    _trace(bpy)
    assert bpy.ops.greenflux.clear_results() == {"FINISHED"}
    assert len(bpy.data.images) == 0
    assert CHART_PROPERTY not in ground and CHART_PROPERTY not in bench
    assert chart_icon_id(ground) is None


@pytest.mark.parametrize("copies", [1, 2])
def test_an_instanced_object_gets_its_chart_only_when_instanced_once(blender, copies):
    bpy = blender
    bpy.context.scene.greenflux.photons = PHOTONS
    _plane(bpy, "Ground", "FACE")
    leaf = _plane(bpy, "Leaf", "OBJECT", link=False)
    leaf.scale = (0.2, 0.2, 1.0)
    plants = bpy.data.collections.new("Plants")  # not in the scene: seen only through instancers
    plants.objects.link(leaf)
    for i in range(copies):
        bench = bpy.data.objects.new(f"Bench{i}", None)
        bench.instance_type, bench.instance_collection = "COLLECTION", plants
        bench.location = (0.5 * i, 0.0, 0.5)
        bpy.context.scene.collection.objects.link(bench)
    _lamp(bpy)
    _trace(bpy)
    if copies == 1:
        assert _chart(bpy, leaf).size[0] > 200
    else:
        assert CHART_PROPERTY not in leaf
    assert _chart_images(bpy) == ["GreenFlux chart: Ground"] + (["GreenFlux chart: Leaf"] if copies == 1 else [])
    assert not any(CHART_PROPERTY in bpy.data.objects[f"Bench{i}"] for i in range(copies))


def test_chart_owners():
    entries = [("Ground", "Ground", False), ("A/Leaf#0", "Leaf", True), ("B/Pot#0", "Pot", True),
               ("C/Pot#0", "Pot", True), ("D/Stem#0", "Stem", True), ("Stem", "Stem", False)]
    # an object's own entry wins over its instances; several instances and no own entry: none
    assert chart_owners(entries) == {"Ground": "Ground", "Leaf": "A/Leaf#0", "Stem": "Stem"}


def test_a_chart_that_cannot_be_drawn_is_reported_and_leaves_the_blend_unharmed(blender, monkeypatch):
    from greenflux.bridge import charts

    def full_disk(path, result, name, object_name=None):
        raise OSError(28, "No space left on device")

    bpy = blender
    _scene(bpy)
    monkeypatch.setattr(charts, "write_chart", full_disk)
    with pytest.raises(RuntimeError, match="spectrum chart of object 'Bench'|spectrum chart of object 'Ground'"):
        bpy.ops.greenflux.trace()
    assert bpy.context.scene.greenflux.result_json == "" and len(bpy.data.images) == 0


def test_chart_icons_are_served_between_register_and_unregister_only(blender):
    """Replaces the file-based preview collection's test: the charts are user data (packed
    images) and stay in the .blend when the add-on is disabled; only the icons stop."""
    import greenflux
    from greenflux.panels import charts

    bpy = blender
    obj = _plane(bpy, "Ground", "FACE")
    image = bpy.data.images.new("GreenFlux chart: Ground", 8, 4)
    obj[CHART_PROPERTY] = image.name
    assert charts.chart_icon_id(obj) == image.preview.icon_id
    greenflux.unregister()
    assert charts.chart_icon_id(obj) is None and bpy.data.images.get(image.name) is not None
    greenflux.register()
    assert charts.chart_icon_id(obj) is not None
