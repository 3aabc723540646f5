"""Export of an evaluated Blender depsgraph to a core scene (greenflux.bridge.export), in real bpy.

Scenes are built with the bpy.data API; expected coordinates, sizes and angles are worked out by
hand from the transforms set, not with Blender's matrices.
"""

import math
import time

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.geometry.triangles import triangle_solid_angle_sr

QUAD = [(0, 0, 0), (2, 0, 0), (2, 1, 0), (0, 1, 0)]  # 2 × 1 in XY, normal +Z


def mesh_object(bpy, name, vertices=QUAD, faces=((0, 1, 2, 3),), link=True):
    mesh = bpy.data.meshes.new(name)
    mesh.from_pydata([tuple(v) for v in vertices], [], [tuple(f) for f in faces])
    obj = bpy.data.objects.new(name, mesh)
    if link:
        (link if not isinstance(link, bool) else bpy.context.scene.collection).objects.link(obj)
    return obj


def light_object(bpy, name, kind="POINT", location=(0, 0, 5), rotation=(0, 0, 0), scale=(1, 1, 1), **attrs):
    light = bpy.data.lights.new(name, kind)
    for key, value in attrs.items():
        setattr(light, key, value)
    obj = bpy.data.objects.new(name, light)
    obj.location, obj.rotation_euler, obj.scale = location, rotation, scale
    bpy.context.scene.collection.objects.link(obj)
    return obj


def export(bpy):
    from greenflux.bridge.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get(), bpy.context.scene)


def export_error(bpy):
    from greenflux.bridge.export import ExportError
    with pytest.raises(ExportError) as info:
        export(bpy)
    assert isinstance(info.value, gf.InputError)
    return str(info.value)


def normals(mesh):
    t = mesh.triangles
    n = np.cross(t[:, 1] - t[:, 0], t[:, 2] - t[:, 0])
    return n / np.linalg.norm(n, axis=1, keepdims=True)


# --- geometry ---------------------------------------------------------------------------------

def test_plane_in_world_metres_with_unit_scale(blender):
    bpy = blender
    bpy.context.scene.unit_settings.scale_length = 0.01  # 1 BU = 1 cm
    obj = mesh_object(bpy, "plane")
    obj.location, obj.rotation_euler, obj.scale = (100, 200, 300), (0, 0, math.radians(90)), (3, 3, 3)
    light_object(bpy, "lamp", location=(0, 0, 1000))
    exp = export(bpy)
    mesh = exp.scene.mesh("plane")
    # Rz(90°): (x, y) -> (-y, x); then × 3, + location, × 0.01 m.
    expected = np.array([[1.0, 2.0, 3.0], [1.0, 2.06, 3.0], [0.97, 2.06, 3.0], [0.97, 2.0, 3.0]])
    np.testing.assert_allclose(mesh.vertices, expected, atol=1e-6)
    assert mesh.face_areas_m2().sum() == pytest.approx(2 * 1 * 9 * 1e-4, rel=1e-6)
    (o,) = exp.objects
    assert (o.name, o.object_name, o.is_instance, o.measure, o.writable) == ("plane", "plane", False, "FACE", True)  # Automatic: per face
    assert o.polygon_count == 1 and list(o.polygon_of_triangle) == [0, 0]
    np.testing.assert_allclose(o.polygon_area_m2, [18e-4], rtol=1e-6)
    np.testing.assert_allclose(exp.scene.lamps[0].position, [0, 0, 10.0])
    np.testing.assert_allclose(normals(mesh), [[0, 0, 1]] * 2, atol=1e-6)


def test_mirrored_object_keeps_blender_front_side(blender):
    bpy = blender
    mesh_object(bpy, "mirrored").scale = (-1, 1, 1)
    light_object(bpy, "lamp")
    mesh = export(bpy).scene.mesh("mirrored")
    np.testing.assert_allclose(mesh.vertices[:, 0], [0, -2, -2, 0])
    np.testing.assert_allclose(normals(mesh), [[0, 0, 1]] * 2, atol=1e-6)


def test_modifiers_are_applied(blender):
    bpy = blender
    cube = mesh_object(bpy, "cube", [(x, y, z) for x in (0, 1) for y in (0, 1) for z in (0, 1)],
                       [(0, 1, 3, 2), (4, 6, 7, 5), (0, 4, 5, 1), (2, 3, 7, 6), (0, 2, 6, 4), (1, 5, 7, 3)])
    sub = cube.modifiers.new("subdivide", "SUBSURF")
    sub.levels = 2
    row = mesh_object(bpy, "row")
    array = row.modifiers.new("array", "ARRAY")
    array.count, array.use_relative_offset, array.use_constant_offset = 3, False, True
    array.constant_offset_displace = (0, 2, 0)
    light_object(bpy, "lamp")
    exp = export(bpy)
    cube_out, row_out = exp.objects
    assert cube_out.polygon_count == 6 * 16 and len(exp.scene.mesh("cube").faces) == 2 * 96
    assert not cube_out.writable  # the subdivided mesh has other polygons than cube.data
    assert len(exp.scene.mesh("row").faces) == 6 and row_out.polygon_count == 3
    assert exp.scene.mesh("row").vertices[:, 1].max() == pytest.approx(5.0)
    assert not row_out.writable
    assert len(cube.data.polygons) == 6 and len(row.data.polygons) == 1


def test_collection_instances(blender):
    bpy = blender
    source = bpy.data.collections.new("plant")  # not in the scene: seen only through the empties
    mesh_object(bpy, "leaf", link=source).greenflux.measure = "FACE"
    for i, (location, angle) in enumerate((((10, 0, 0), 0.0), ((0, 5, 1), 90.0))):
        empty = bpy.data.objects.new(f"pot{i}", None)
        empty.instance_type, empty.instance_collection = "COLLECTION", source
        empty.location, empty.rotation_euler = location, (0, 0, math.radians(angle))
        bpy.context.scene.collection.objects.link(empty)
    light_object(bpy, "lamp")
    exp = export(bpy)
    assert [o.name for o in exp.objects] == ["pot0/leaf#0", "pot1/leaf#0"]
    # Instances of one mesh share one prototype: memory grows with unique meshes, not copies.
    assert not exp.scene.meshes and len(exp.scene.prototypes) == 1
    assert [i.name for i in exp.scene.instances] == ["pot0/leaf#0", "pot1/leaf#0"]
    for o in exp.objects:
        assert (o.object_name, o.is_instance, o.measure, o.writable) == ("leaf", True, "FACE", False)
    proto = exp.scene.instances[0].prototype
    world = [inst.triangles.reshape(-1, 3) for inst in exp.scene.instances]
    np.testing.assert_allclose(world[0], np.add(QUAD, (10, 0, 0))[proto.faces.ravel()], atol=1e-6)
    np.testing.assert_allclose(world[1], np.array([(0, 5, 1), (0, 7, 1), (-1, 7, 1), (-1, 5, 1)])[proto.faces.ravel()],
                               atol=1e-6)
    assert all(i.per_face for i in exp.scene.instances)


def cubes_on_points(bpy, obj):
    tree = bpy.data.node_groups.new("cubes on points", "GeometryNodeTree")
    tree.interface.new_socket("Geometry", in_out="INPUT", socket_type="NodeSocketGeometry")
    tree.interface.new_socket("Geometry", in_out="OUTPUT", socket_type="NodeSocketGeometry")
    nodes = tree.nodes
    group_in, group_out = nodes.new("NodeGroupInput"), nodes.new("NodeGroupOutput")
    on_points, cube = nodes.new("GeometryNodeInstanceOnPoints"), nodes.new("GeometryNodeMeshCube")
    cube.inputs["Size"].default_value = (0.5, 0.5, 0.5)
    green = bpy.data.materials.new("green")
    green.greenflux.reflectance = 0.1
    set_material = nodes.new("GeometryNodeSetMaterial")
    set_material.inputs["Material"].default_value = green
    tree.links.new(group_in.outputs[0], on_points.inputs["Points"])
    tree.links.new(cube.outputs[0], set_material.inputs["Geometry"])
    tree.links.new(set_material.outputs[0], on_points.inputs["Instance"])
    tree.links.new(on_points.outputs[0], group_out.inputs[0])
    obj.modifiers.new("instances", "NODES").node_group = tree


def test_geometry_nodes_instances_on_points(blender):
    bpy = blender
    obj = mesh_object(bpy, "field")
    obj.location = (0, 0, 1)
    cubes_on_points(bpy, obj)
    light_object(bpy, "lamp")
    exp = export(bpy)  # the object's own (empty) mesh is no error: it only instances
    assert [o.name for o in exp.objects] == [f"field/field#{n}" for n in range(4)]
    assert not exp.scene.meshes and len(exp.scene.prototypes) == 1  # four cubes, one stored
    centres = sorted(tuple(np.round(i.triangles.reshape(-1, 3).mean(axis=0), 9)) for i in exp.scene.instances)
    assert centres == sorted((x, y, 1.0) for x, y, _ in QUAD)
    for inst, o in zip(exp.scene.instances, exp.objects):
        m = inst.prototype
        assert len(m.faces) == 12 and o.polygon_count == 6 and o.is_instance and not o.writable
        assert np.ptp(inst.triangles.reshape(-1, 3), axis=0) == pytest.approx([0.5, 0.5, 0.5])
        np.testing.assert_allclose(o.polygon_area_m2, 0.25)
        assert {m.materials[i].name for i in m.face_materials} == {"green"}
        assert m.material.reflectance == 0.1


def test_collection_instance_of_a_geometry_nodes_object(blender):
    bpy = blender
    source = bpy.data.collections.new("plant")
    cubes_on_points(bpy, mesh_object(bpy, "stem", link=source))
    for i in range(2):
        empty = bpy.data.objects.new(f"pot{i}", None)
        empty.instance_type, empty.instance_collection, empty.location = "COLLECTION", source, (5 * i, 0, 0)
        bpy.context.scene.collection.objects.link(empty)
    light_object(bpy, "lamp")
    names = [o.name for o in export(bpy).objects]
    assert names == [f"pot{i}/stem#{n}" for i in range(2) for n in range(4)]


def test_particle_instances_and_hidden_emitter(blender):
    bpy = blender
    leaf = mesh_object(bpy, "leaf", [(0, 0, 0), (0.1, 0, 0), (0, 0.1, 0)], [(0, 1, 2)], link=False)
    emitter = mesh_object(bpy, "emitter")
    system = emitter.modifiers.new("hair", "PARTICLE_SYSTEM").particle_system.settings
    system.type, system.count, system.render_type, system.instance_object = "HAIR", 5, "OBJECT", leaf
    emitter.show_instancer_for_viewport = False
    mesh_object(bpy, "hidden").hide_set(True)
    light_object(bpy, "lamp")
    light_object(bpy, "hidden lamp").hide_set(True)
    exp = export(bpy)
    assert [o.name for o in exp.objects] == [f"emitter/leaf#{n}" for n in range(5)]
    assert [lamp.name for lamp in exp.scene.lamps] == ["lamp"]


def test_bevelled_curve_is_traced_and_a_path_is_not(blender):
    bpy = blender
    for name, bevel in (("pipe", 0.1), ("path", 0.0)):
        curve = bpy.data.curves.new(name, "CURVE")
        curve.dimensions, curve.bevel_depth = "3D", bevel
        spline = curve.splines.new("POLY")
        spline.points.add(1)
        spline.points[1].co = (1, 0, 0, 1)
        bpy.context.scene.collection.objects.link(bpy.data.objects.new(name, curve))
    light_object(bpy, "lamp")
    (pipe,) = export(bpy).objects
    assert pipe.name == "pipe/pipe#0" and pipe.object_name == "pipe" and not pipe.writable
    assert pipe.polygon_area_m2.sum() == pytest.approx(2 * math.pi * 0.1, rel=0.1)  # a 1 m tube, 0.1 m radius


def test_big_mesh_exports_fast(blender):
    import bmesh
    bpy = blender
    mesh = bpy.data.meshes.new("big")
    bm = bmesh.new()
    bmesh.ops.create_grid(bm, x_segments=300, y_segments=300, size=10.0)
    bm.to_mesh(mesh)
    bm.free()
    bpy.context.scene.collection.objects.link(bpy.data.objects.new("big", mesh))
    light_object(bpy, "lamp")
    start = time.perf_counter()
    exp = export(bpy)
    seconds = time.perf_counter() - start
    assert len(exp.scene.mesh("big").faces) == 2 * 300 * 300
    assert seconds < 3.0, f"{seconds:.2f} s for 179k triangles"


# --- materials ---------------------------------------------------------------------------------

def test_material_slots_map_per_face(blender):
    bpy = blender
    obj = mesh_object(bpy, "bench", [(x, y, 0) for x in range(4) for y in (0, 1)],
                      [(0, 2, 3, 1), (2, 4, 5, 3), (4, 6, 7, 5)])
    leaf = bpy.data.materials.new("leaf")
    leaf.greenflux.reflectance, leaf.greenflux.transmittance = 0.6, 0.4  # float32 sum must still be <= 1
    leaf.greenflux.back, leaf.greenflux.reflectance_back = "GREY", 0.1
    obj.data.materials.append(leaf)
    obj.data.materials.append(None)  # an empty slot
    obj.data.polygons.foreach_set("material_index", [0, 1, 5])  # 5: beyond the slots → the last
    other = mesh_object(bpy, "other")
    other.data.materials.append(leaf)
    mesh_object(bpy, "bare")
    light_object(bpy, "lamp")
    exp = export(bpy)
    bench = exp.scene.mesh("bench")
    faces = [bench.materials[i] for i in bench.face_materials]
    assert [m.name for m in faces] == ["leaf", "leaf", "default grey", "default grey", "default grey", "default grey"]
    core_leaf = faces[0]
    assert (core_leaf.reflectance, core_leaf.transmittance) == (0.6, 0.4)
    assert (core_leaf.reflectance_back, core_leaf.transmittance_back) == (0.1, 0.0)
    assert exp.scene.mesh("other").material is core_leaf  # one core material per bpy material
    grey = exp.scene.mesh("bare").material
    assert grey is faces[2] and (grey.reflectance, grey.transmittance) == (0.5, 0.0)


def test_linked_duplicates_measured_per_face_share_their_mesh(blender):
    bpy = blender
    first = mesh_object(bpy, "first")
    second = bpy.data.objects.new("second", first.data)
    bpy.context.scene.collection.objects.link(second)
    second.location = (0, 3, 0)
    first.greenflux.measure = second.greenflux.measure = "FACE"
    light_object(bpy, "lamp")
    exp = export(bpy)
    assert sorted(o.name for o in exp.objects) == ["first", "second"] and all(o.writable for o in exp.objects)
    assert [w for w in exp.warnings if "share the mesh" in w and "'first'" in w and "'second'" in w]


# Blender 4.5+ warns on "//" paths unless the property has options={"PATH_SUPPORTS_BLEND_RELATIVE"}
# (properties.py); the export resolves them either way.
@pytest.mark.filterwarnings("ignore:.*blend relative")
def test_material_spectra_from_preset_and_files(blender, tmp_path):
    bpy = blender
    (tmp_path / "r.csv").write_text("# leaf\nwavelength_nm,value\n400,0.1\n800,0.5\n")
    (tmp_path / "t.csv").write_text("400,0.2\n800,0.3\n")
    preset, files = bpy.data.materials.new("patch"), bpy.data.materials.new("measured")
    preset.greenflux.source, preset.greenflux.reflectance_preset = "PRESET", "foliage"
    preset.greenflux.transmittance = 0.25
    files.greenflux.source = "FILE"
    files.greenflux.reflectance_file = "//r.csv"  # relative to the saved .blend
    files.greenflux.transmittance_file = str(tmp_path / "t.csv")
    for name, material in (("a", preset), ("b", files)):
        mesh_object(bpy, name).data.materials.append(material)
    light_object(bpy, "lamp")
    bpy.ops.wm.save_as_mainfile(filepath=str(tmp_path / "greenhouse.blend"))
    exp = export(bpy)
    a, b = exp.scene.mesh("a").material, exp.scene.mesh("b").material
    assert a.reflectance.name == "ColorChecker foliage" and a.transmittance == 0.25
    assert b.reflectance(600.0) == pytest.approx(0.3) and b.transmittance(600.0) == pytest.approx(0.25)
    files.greenflux.transmittance_file = ""  # no transmittance file: the grey value
    files.greenflux.transmittance = 0.125
    assert export(bpy).scene.mesh("b").material.transmittance == 0.125


# --- lights ------------------------------------------------------------------------------------

def test_each_light_type_maps_to_its_lamp(blender):
    bpy = blender
    bpy.context.scene.unit_settings.scale_length = 0.5
    mesh_object(bpy, "floor")
    x90 = (math.radians(90), 0, 0)  # Rx(90°): local -Z → world +Y, local +Y → world +Z
    light_object(bpy, "point", "POINT", location=(2, 4, 6), energy=50.0)
    light_object(bpy, "spot", "SPOT", location=(0, 0, 8), rotation=x90, energy=80.0,
                 spot_size=math.radians(60), spot_blend=0.2)
    light_object(bpy, "sun", "SUN", rotation=x90, energy=3.0)
    light_object(bpy, "square", "AREA", rotation=x90, scale=(2, 3, 1), energy=10.0, shape="SQUARE", size=1.5)
    light_object(bpy, "rect", "AREA", scale=(2, 3, 1), energy=11.0, shape="RECTANGLE", size=2.0, size_y=0.5)
    light_object(bpy, "disk", "AREA", scale=(2, 2, 1), energy=12.0, shape="DISK", size=1.0)
    light_object(bpy, "ellipse", "AREA", rotation=x90, energy=13.0, shape="ELLIPSE", size=4.0, size_y=1.0,
                 spread=math.radians(60))
    exp = export(bpy)
    lamps = {lamp.name: lamp for lamp in exp.scene.lamps}
    assert len(lamps) == 7
    lights = [w for w in exp.warnings if "has no material" not in w]  # the floor's is the checklist's
    assert [w for w in lights if "'ellipse'" in w and "Spread (60°) is ignored" in w] and len(lights) == 1

    point = lamps["point"]
    assert isinstance(point, gf.PointLamp) and point.power == 50.0
    np.testing.assert_allclose(point.position, [1, 2, 3])
    spot = lamps["spot"]
    assert isinstance(spot, gf.SpotLamp) and spot.power == 80.0
    np.testing.assert_allclose(spot.position, [0, 0, 4])
    np.testing.assert_allclose(spot.direction, [0, 1, 0], atol=1e-7)
    assert spot.half_angle == 30.0 and spot.soft_edge == pytest.approx(6.0)
    sun = lamps["sun"]
    assert isinstance(sun, gf.SunLamp) and sun.irradiance == 3.0  # W/m²: not unit-scaled
    np.testing.assert_allclose(sun.direction, [0, 1, 0], atol=1e-7)

    for name in ("square", "rect", "disk", "ellipse"):
        assert isinstance(lamps[name], gf.AreaLamp)
    # sizes × object scale × 0.5 m per BU
    assert lamps["square"].size == pytest.approx((1.5 * 2 * 0.5, 1.5 * 3 * 0.5))
    assert lamps["rect"].size == pytest.approx((2.0 * 2 * 0.5, 0.5 * 3 * 0.5))
    assert lamps["disk"].radius == pytest.approx(0.5 * 2 * 0.5)
    assert lamps["ellipse"].radius == pytest.approx((2.0 * 0.5, 0.5 * 0.5))
    assert [lamps[n].power for n in ("square", "rect", "disk", "ellipse")] == [10.0, 11.0, 12.0, 13.0]
    np.testing.assert_allclose(lamps["rect"].direction, [0, 0, -1], atol=1e-7)
    for name in ("square", "ellipse"):  # facing +Y, height edge (up) along world +Z
        kind, origin, axis, u, v, _ = lamps[name].emitter(None)
        np.testing.assert_allclose(axis, [0, 1, 0], atol=1e-7)
        np.testing.assert_allclose(v / np.linalg.norm(v), [0, 0, 1], atol=1e-7)
    _, _, _, u, v, _ = lamps["ellipse"].emitter(None)
    assert (np.linalg.norm(u), np.linalg.norm(v)) == pytest.approx((1.0, 0.25))
    np.testing.assert_allclose(lamps["ellipse"].position, [0, 0, 2.5])


def test_power_modes_and_spectra(blender, tmp_path):
    bpy = blender
    mesh_object(bpy, "floor")
    radiant = light_object(bpy, "radiant", energy=1000.0).data
    radiant.greenflux.power_mode, radiant.greenflux.power_w = "RADIANT", 123.0
    radiant.greenflux.spectrum_preset = "CIE D65"
    photons = light_object(bpy, "photons").data
    photons.greenflux.power_mode, photons.greenflux.photon_flux_umol_s = "PHOTON", 456.0
    (tmp_path / "led.csv").write_text("wavelength_nm,value\n440,0\n450,1\n460,0\n")
    photons.greenflux.spectrum_source, photons.greenflux.spectrum_file = "FILE", str(tmp_path / "led.csv")
    sun = light_object(bpy, "sun", "SUN", energy=5.0).data
    sun.greenflux.power_mode, sun.greenflux.photon_flux_umol_s = "PHOTON", 1500.0
    lamps = {lamp.name: lamp for lamp in export(bpy).scene.lamps}
    assert lamps["radiant"].power == 123.0 and lamps["radiant"].spectrum.name == "CIE D65"
    assert lamps["photons"].power is None and lamps["photons"].photon_flux_umol_s == 456.0
    assert lamps["photons"].spectrum(450.0) == 1.0 and lamps["photons"].spectrum(470.0) == 0.0
    assert lamps["sun"].photon_flux_umol_s == 1500.0 and lamps["sun"].spectrum is None  # equal energy


# --- bad input ---------------------------------------------------------------------------------

def test_empty_mesh_is_an_error(blender):
    bpy = blender
    mesh_object(bpy, "wire", [(0, 0, 0), (1, 0, 0)], [])
    light_object(bpy, "lamp")
    assert "'wire'" in export_error(bpy) and "no faces" in export_error(bpy)


def test_missing_and_malformed_spectrum_files(blender, tmp_path):
    bpy = blender
    material = bpy.data.materials.new("glass")
    material.greenflux.source, material.greenflux.reflectance_file = "FILE", str(tmp_path / "missing.csv")
    mesh_object(bpy, "pane").data.materials.append(material)
    lamp = light_object(bpy, "lamp").data
    message = export_error(bpy)
    assert "'glass'" in message and "missing.csv" in message
    material.greenflux.source = "GREY"
    (tmp_path / "bad.csv").write_text("wavelength_nm,value\n400,1\n500,one\n")
    lamp.greenflux.spectrum_source, lamp.greenflux.spectrum_file = "FILE", str(tmp_path / "bad.csv")
    message = export_error(bpy)
    assert "'lamp'" in message and "bad.csv" in message and "line 3" in message


def test_zero_power_lights_and_no_lights(blender):
    bpy = blender
    mesh_object(bpy, "floor")
    assert "no lights" in export_error(bpy)
    light_object(bpy, "dark", energy=0.0)
    message = export_error(bpy)
    assert "no lights" in message and "'dark'" in message
    light_object(bpy, "bright", energy=10.0)
    exp = export(bpy)
    assert [lamp.name for lamp in exp.scene.lamps] == ["bright"]
    assert any("'dark'" in w and "zero" in w for w in exp.warnings)


def test_light_whose_spectrum_misses_the_traced_range_is_skipped(blender, tmp_path):
    bpy = blender
    mesh_object(bpy, "floor")
    (tmp_path / "ir.csv").write_text("900,1\n1000,1\n")
    heater = light_object(bpy, "heater").data
    heater.greenflux.spectrum_source, heater.greenflux.spectrum_file = "FILE", str(tmp_path / "ir.csv")
    message = export_error(bpy)
    assert "no lights" in message and "'heater'" in message
    light_object(bpy, "lamp")
    exp = export(bpy)
    assert [lamp.name for lamp in exp.scene.lamps] == ["lamp"]
    assert [w for w in exp.warnings if "'heater'" in w and "300-800 nm" in w]


def test_zero_area_and_non_manifold_warnings(blender):
    bpy = blender
    mesh_object(bpy, "flat", [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0, 0)], [(0, 1, 2, 3), (0, 1, 4)])
    # three faces on the edge 0-1
    mesh_object(bpy, "fin", [(0, 0, 0), (1, 0, 0), (0, 1, 0), (0, -1, 0), (0, 0, 1)], [(0, 1, 2), (0, 1, 3), (0, 1, 4)])
    light_object(bpy, "lamp")
    exp = export(bpy)
    assert len(exp.scene.mesh("flat").faces) == 3  # the zero-area face is kept
    assert [w for w in exp.warnings if "'flat'" in w and "1 of 2 faces have zero area" in w]
    assert [w for w in exp.warnings if "'fin'" in w and "non-manifold" in w]
    assert not [w for w in exp.warnings if "'flat'" in w and "non-manifold" in w]


def test_scope_collection(blender):
    bpy = blender
    props = bpy.context.scene.greenflux
    props.scope = "COLLECTION"
    crops, shelf = bpy.data.collections.new("crops"), bpy.data.collections.new("shelf")
    bpy.context.scene.collection.children.link(crops)
    crops.children.link(shelf)
    mesh_object(bpy, "outside")
    mesh_object(bpy, "tomato", link=crops)
    mesh_object(bpy, "basil", link=shelf)
    light_object(bpy, "lamp")  # lights count wherever they are
    assert "no collection" in export_error(bpy)
    props.collection = crops
    exp = export(bpy)
    assert sorted(o.name for o in exp.objects) == ["basil", "tomato"] and len(exp.scene.lamps) == 1
    props.collection = bpy.data.collections.new("empty")
    assert "'empty'" in export_error(bpy)


def test_export_leaves_blend_data_unchanged(blender):
    bpy = blender
    cube = mesh_object(bpy, "cube")
    cube.modifiers.new("subdivide", "SUBSURF").levels = 2
    bpy.context.scene.unit_settings.scale_length = 0.1
    light_object(bpy, "lamp")
    before = {m.name: (len(m.vertices), len(m.polygons), len(m.attributes), m.is_evaluated) for m in bpy.data.meshes}
    counts = (len(bpy.data.meshes), len(bpy.data.objects), len(bpy.data.materials))
    export(bpy)
    export(bpy)
    assert {m.name: (len(m.vertices), len(m.polygons), len(m.attributes), m.is_evaluated)
            for m in bpy.data.meshes} == before
    assert (len(bpy.data.meshes), len(bpy.data.objects), len(bpy.data.materials)) == counts
    assert bpy.context.scene.unit_settings.scale_length == pytest.approx(0.1)


def test_settings_from_props(blender):
    from greenflux.bridge.light_model import settings_from_props
    props = blender.context.scene.greenflux
    props.photons, props.max_depth, props.seed, props.batches = 20_000, 7, 3, 8
    props.wavelength_min_nm, props.wavelength_max_nm, props.bucket_width_nm = 400.0, 700.0, 12.5
    props.cutoff, props.roulette_threshold, props.spectral = "ROULETTE", 0.05, "SAMPLED"
    settings = settings_from_props(props)
    assert settings == gf.TraceSettings.make(photons=20_000, max_depth=7, seed=3, wavelengths=(400.0, 700.0, 12.5),
                                             min_power=0.0, roulette=0.05, spectral="sampled", batches=8,
                                             stratified=True)
    assert settings.wavelengths.n_buckets == 24
    props.cutoff, props.min_power = "MIN_POWER", 0.002
    assert settings_from_props(props).min_power == 0.002 and settings_from_props(props).roulette == 0.0


# --- end to end ----------------------------------------------------------------------------------

def test_point_light_over_black_plane_traces_to_the_solid_angle(blender, gl):
    bpy = blender
    plane = mesh_object(bpy, "plane", [(-2, -2, 0), (2, -2, 0), (2, 2, 0), (-2, 2, 0)])
    black = bpy.data.materials.new("black")
    black.greenflux.reflectance = 0.0
    plane.data.materials.append(black)
    lamp = light_object(bpy, "lamp", location=(0.5, 0.3, 1.5)).data
    lamp.greenflux.power_mode, lamp.greenflux.power_w = "RADIANT", 100.0
    exp = export(bpy)
    res = gf.trace(exp.scene, photons=50_000, seed=5)
    truth = 100.0 / (4 * math.pi) * triangle_solid_angle_sr(exp.scene.mesh("plane").triangles, (0.5, 0.3, 1.5)).sum()
    assert res.total("plane") == pytest.approx(truth, abs=4 * res.total_stderr("plane"))
