"""register() and unregister() are symmetric: after unregister nothing of GreenFlux is left on
Blender's types, and register -> unregister -> register works (as disabling and re-enabling the
extension does). The ``blender`` fixture registers first and unregisters last; the cycles are
run explicitly inside."""


import greenflux
from greenflux import operators, panels, properties
from greenflux.panels import charts

OWNERS = ("Scene", "Material", "Light", "Object")


def greenflux_classes():
    return properties.classes + operators.classes + panels.classes


def assert_registered(bpy):
    for owner in OWNERS:
        assert "greenflux" in getattr(bpy.types, owner).bl_rna.properties, owner
    for cls in greenflux_classes():
        assert cls.is_registered, cls.__name__
    for cls in panels.classes:
        assert getattr(bpy.types, cls.bl_idname) is cls
    assert charts.is_open()


def assert_nothing_left(bpy):
    for owner in OWNERS:
        owner_type = getattr(bpy.types, owner)
        assert not hasattr(owner_type, "greenflux"), owner
        assert "greenflux" not in owner_type.bl_rna.properties, owner
    for cls in greenflux_classes():
        assert not cls.is_registered, cls.__name__
    leftovers = [n for n in dir(bpy.types) if n.startswith("GREENFLUX_") or "greenflux" in n.lower()]
    assert leftovers == []
    assert dir(bpy.ops.greenflux) == []
    assert not charts.is_open()


def test_unregister_leaves_nothing_and_register_again_works(blender):
    assert_registered(blender)
    greenflux.unregister()
    assert_nothing_left(blender)
    greenflux.register()
    assert_registered(blender)
    greenflux.unregister()
    assert_nothing_left(blender)
    greenflux.register()  # the fixture unregisters at the end
    assert blender.context.scene.greenflux.photons == 1_000_000


def test_settings_survive_re_registering(blender):
    mat = blender.data.materials.new("leaf")
    mat.greenflux.source, mat.greenflux.reflectance = "GREY", 0.125
    blender.context.scene.greenflux.photons = 12_345
    greenflux.unregister()
    greenflux.register()
    assert mat.greenflux.reflectance == 0.125
    assert blender.context.scene.greenflux.photons == 12_345
