"""The scene builders a sweep file may name (``[sweep] scene``): a registry, never an import path.

A sweep file is data, so it only chooses among builders that code put here on purpose (issue 12):

- the project's own, under short names: "greenhouse_case" (scenes/sweep_cases.py);
- ones registered from Python before the sweep is read::

      from greenflux.core.sweep.scene_registry import register_scene
      register_scene("bench_trial", bench_trial)     # bench_trial(**keywords) -> gf.Scene

- ones an installed package declares in its metadata, in the entry-point group ``greenflux.scenes``
  (its pyproject.toml: ``[project.entry-points."greenflux.scenes"]`` then
  ``bench_trial = "mypackage.scenes:bench_trial"``). Installing the package is the explicit act:
  the metadata is read when a name is looked up, and only the entry point of that name is loaded.

A name is looked up in that order: the project's own, then Python's, then the entry points. A
builder takes keyword arguments (a sweep's [scene] and [axes] keys) and returns a gf.Scene.

Old sweep files wrote ``"module:function"``; :func:`scene_name` still accepts such a spelling
where it is exactly the qualified name of a registered builder, and imports nothing for it.
"""

from __future__ import annotations

import re
from importlib import metadata

from ..errors import InputError

ENTRY_POINT_GROUP = "greenflux.scenes"
# No ':' in a name, so that a name never reads as the old "module:function" spelling.
_NAME = re.compile(r"[A-Za-z_][A-Za-z0-9_.\-]{0,99}\Z")
_BUILTIN = ("greenhouse_case",)  # functions of scenes/sweep_cases.py
_ROOT = __package__.rpartition(".")[0]  # "greenflux", or "bl_ext.<repo>.greenflux" in Blender
_registered: dict = {}


def register_scene(name: str, builder) -> None:
    """Let sweep files name ``builder`` (a callable returning a gf.Scene) as ``name``.

    Registering the same builder again under its name does nothing; InputError for a bad name,
    a builder that is not callable, or a name that already names another builder."""
    if not isinstance(name, str) or not _NAME.match(name):
        raise InputError(f"scene name {name!r}: use letters, digits, '_', '.' or '-', starting with a "
                         "letter or '_' (at most 100 characters, no ':')")
    if not callable(builder):
        raise InputError(f"scene {name!r}: the builder must be callable, got {builder!r}")
    taken = _builtin(name) if name in _BUILTIN else _registered.get(name)
    if taken is not None and taken is not builder:
        raise InputError(f"scene {name!r} is already registered for {_qualified(taken) or taken!r}")
    if name not in _BUILTIN:
        _registered[name] = builder


def unregister_scene(name: str) -> None:
    """Forget a builder registered from Python (the project's own and entry points stay)."""
    _registered.pop(name, None)


def scene_names() -> tuple[str, ...]:
    """Every name a sweep file may use, sorted (entry points are listed, not loaded)."""
    return tuple(sorted({*_BUILTIN, *_registered, *(ep.name for ep in _entry_points())}))


def scene_name(text, where: str = "scene") -> str:
    """The registered name ``text`` stands for: a name, or the "module:function" qualified
    name of a registered builder. InputError naming ``where`` and listing the known names."""
    if isinstance(text, str):
        if ":" not in text and _NAME.match(text) and (text in _BUILTIN or text in _registered
                                                       or any(ep.name == text for ep in _entry_points())):
            return text
        if ":" in text:
            for name, qualified in _qualified_names():
                if text == qualified:
                    return name
    said = "missing" if text is None else f"{text!r} is not a registered scene builder"
    raise InputError(f"{where}: {said} (known: {', '.join(scene_names())}; more through register_scene() "
                     f"or the {ENTRY_POINT_GROUP!r} entry points)")


def scene_builder(name, where: str = "scene"):
    """The builder registered as ``name`` (or under that qualified name, see :func:`scene_name`)."""
    name = scene_name(name, where)
    if name in _BUILTIN:
        return _builtin(name)
    if name in _registered:
        return _registered[name]
    points = {ep.value: ep for ep in _entry_points() if ep.name == name}
    if len(points) > 1:
        raise InputError(f"{where}: scene {name!r} is declared by several installed packages: "
                         + "; ".join(f"{_dist(ep)} ({value})" for value, ep in points.items()))
    (ep,) = points.values()
    try:
        builder = ep.load()
    except Exception as exc:  # the package's own code: whatever it raises, say which one failed
        raise InputError(f"{where}: scene {name!r}: the entry point {ep.value!r} of {_dist(ep)} does not "
                         f"load ({type(exc).__name__}: {exc})") from None
    if not callable(builder):
        raise InputError(f"{where}: scene {name!r}: the entry point {ep.value!r} of {_dist(ep)} is not callable")
    return builder


def _builtin(name: str):
    from ...scenes import sweep_cases  # here, not at the top: scenes/ builds on core/
    return getattr(sweep_cases, name)


def _entry_points():
    """The group's entry points with usable names (metadata only: nothing is imported)."""
    return [ep for ep in metadata.entry_points(group=ENTRY_POINT_GROUP) if _NAME.match(ep.name)]


def _qualified_names():
    """(name, "module:function") pairs of every registered builder, without importing any."""
    for name in _BUILTIN:
        # The spelling old sweep files used, and this installation's own (bl_ext.<repo>.greenflux in Blender).
        yield name, f"greenflux.scenes.sweep_cases:{name}"
        yield name, f"{_ROOT}.scenes.sweep_cases:{name}"
    for name, builder in _registered.items():
        if _qualified(builder):
            yield name, _qualified(builder)
    for ep in _entry_points():
        if ep.name not in _BUILTIN and ep.name not in _registered:  # shadowed ones are never loaded
            yield ep.name, ep.value


def _qualified(builder):
    module, qualname = getattr(builder, "__module__", None), getattr(builder, "__qualname__", None)
    if isinstance(module, str) and isinstance(qualname, str) and "<" not in qualname:  # not a lambda or local
        return f"{module}:{qualname}"
    return None


def _dist(ep) -> str:
    dist = getattr(ep, "dist", None)
    return f"the package {dist.name!r}" if dist is not None else "an installed package"
