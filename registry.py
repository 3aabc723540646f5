"""Registering a module's ``classes`` tuple with Blender (bpy is imported only when called)."""


def register_classes(classes):
    """Register ``classes`` in order; when one fails, those already registered are unregistered
    again before the error goes on, so a failed enable leaves nothing of GreenFlux on bpy types."""
    import bpy
    done = []
    try:
        for cls in classes:
            done.append(cls)
            bpy.utils.register_class(cls)
    except Exception:
        # A class whose property Blender refused can stay registered itself: it goes too.
        unregister_classes([cls for cls in done if getattr(cls, "is_registered", False)])
        raise


def unregister_classes(classes):
    import bpy
    for cls in reversed(classes):
        bpy.utils.unregister_class(cls)
