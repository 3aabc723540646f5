"""Leaf materials in real (headless) Blender: a leaf preset or PROSPECT-D traits become the core
material's spectra, their R/T curves are drawn as the material's preview, and a traced leaf absorbs
what its absorptance says.

The analytic check: a single leaf under an isotropic point lamp; every photon reaching it is
absorbed with probability 1 − R − T of its bucket and otherwise leaves the scene, so each bucket's
absorbed power is P_bucket Ω / 4π × (1 − R − T).
"""

import json

import numpy as np

from blender_helpers import add_object, assert_calibrated, grid_mesh, light
from greenflux.core.geometry.triangles import triangle_solid_angle_sr
from greenflux.core.optics.leaf_presets import leaf_preset
from greenflux.core.optics.prospect import prospect_d
from greenflux.core.spectra.spectrum import SpectralGrid

LAMP_AT = (0.0, 0.0, 1.0)
POWER_W = 100.0


def export(bpy):
    from greenflux.bridge.export import export_scene
    return export_scene(bpy.context.evaluated_depsgraph_get(), bpy.context.scene)


def leaf_object(bpy, source="LEAF", **settings):
    mesh, vertices, faces = grid_mesh(bpy, "Leaf", n=2, size=0.6)
    material = bpy.data.materials.new("leaf")
    for key, value in {"source": source, **settings}.items():
        setattr(material.greenflux, key, value)
    mesh.materials.append(material)
    obj = add_object(bpy, "Leaf", mesh)
    obj.greenflux.measure = "OBJECT"
    return obj, material, vertices, faces


def test_a_leaf_preset_leaf_absorbs_what_its_optics_say(blender):
    bpy = blender
    scene = bpy.context.scene
    scene.greenflux.photons, scene.greenflux.seed = 100_000, 2
    obj, material, vertices, faces = leaf_object(bpy, leaf_preset="tomato")
    lamp = light(bpy, location=LAMP_AT)
    lamp.data.greenflux.power_mode, lamp.data.greenflux.power_w = "RADIANT", POWER_W
    grid = SpectralGrid(300, 800, 5)
    expected_optics = leaf_preset("tomato").material("x").bucket_optics(grid)
    core_material = export(bpy).scene.mesh("Leaf").material
    np.testing.assert_allclose(core_material.bucket_optics(grid), expected_optics, rtol=0, atol=1e-12)
    # its R/T/A curves were drawn when the preset was chosen
    assert material["greenflux_preview"] == "GreenFlux optics: leaf"
    assert bpy.data.images["GreenFlux optics: leaf"].packed_file is not None

    assert bpy.ops.greenflux.trace() == {"FINISHED"}
    entry = json.loads(scene.greenflux.result_json)["objects"]["Leaf"]
    quads = vertices[faces]
    omega = float(np.sum(triangle_solid_angle_sr(quads[:, [0, 1, 2]], LAMP_AT)
                         + triangle_solid_angle_sr(quads[:, [0, 2, 3]], LAMP_AT)))
    absorptance = 1.0 - expected_optics[:, 0] - expected_optics[:, 1]
    expected = POWER_W / grid.n_buckets * omega / (4 * np.pi) * absorptance  # equal energy per bucket
    assert_calibrated(entry["spectrum_w"], entry["spectrum_stderr_w"], expected, scene.greenflux.batches,
                      independent=False)
    assert_calibrated([entry["absorbed_w"]], [entry["absorbed_stderr_w"]], [expected.sum()], scene.greenflux.batches)


def test_prospect_traits_make_the_material_and_its_preview(blender):
    bpy = blender
    traits = dict(prospect_n=1.8, prospect_cab=55.0, prospect_car=11.0, prospect_anth=2.0, prospect_cbrown=0.1,
                  prospect_cw=0.015, prospect_cm=0.006)
    obj, material, _, _ = leaf_object(bpy, "PROSPECT", **traits)
    light(bpy).data.energy = 10.0
    grid = SpectralGrid(300, 800, 5)
    reference = prospect_d(**{k[len("prospect_"):]: v for k, v in traits.items()}, extend_below_400_nm=True)
    np.testing.assert_allclose(export(bpy).scene.mesh("Leaf").material.bucket_optics(grid),
                               reference.material("x").bucket_optics(grid), rtol=0, atol=1e-6)
    name = material["greenflux_preview"]
    image = bpy.data.images[name]
    assert image.size[0] > 200 and image.get("greenflux_preview_of") == "leaf"
    assert len([i for i in bpy.data.images if i.get("greenflux_preview_of")]) == 1  # each change replaced it
    material.greenflux.source = "GREY"  # no leaf, no preview
    assert "greenflux_preview" not in material and name not in bpy.data.images


def test_a_leaf_with_a_grey_back(blender):
    bpy = blender
    obj, material, _, _ = leaf_object(bpy, leaf_preset="lettuce", back="GREY", reflectance_back=0.2,
                                      transmittance_back=0.1)
    light(bpy).data.energy = 10.0
    optics = export(bpy).scene.mesh("Leaf").material.bucket_optics(SpectralGrid(300, 800, 5))
    np.testing.assert_allclose(optics[:, 2:], [[0.2, 0.1]] * 100, atol=1e-9)
    assert optics[:, 0].max() > 0.3  # the front stays the leaf's (near-infrared plateau)
