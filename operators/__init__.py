"""Blender operators (bpy only here). The Trace operator arrives with the Blender add-on work;
until then this module registers no classes, so enabling the extension is harmless."""

classes = ()


def register():
    import bpy
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister():
    import bpy
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
