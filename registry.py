"""Registering a module's ``classes`` tuple with Blender (bpy is imported only when called)."""


def register_classes(classes):
    import bpy
    for cls in classes:
        bpy.utils.register_class(cls)


def unregister_classes(classes):
    import bpy
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
