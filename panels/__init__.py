"""Blender panels (bpy only here). The material, light, light-model and results panels arrive with
the Blender add-on work; until then this module registers no classes."""

classes = ()


def register():
    import bpy
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister():
    import bpy
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
