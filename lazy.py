"""A package's public names, imported on first use (PEP 562 module ``__getattr__``/``__dir__``).

Enabling the extension must not wait for colour-science, SciPy, matplotlib or moderngl: Blender
imports the package to call ``register()``, and only a trace, a chart or a preset's spectrum needs
them. The package states where each public name lives; the defining module is imported the first
time the name is looked up, and the object is then stored on the package, so ``gf.Material`` and
``from greenflux import Material`` give the very object of ``greenflux.core.optics.material``.
"""

from __future__ import annotations

import importlib


def lazy_attributes(package: str, namespace: dict, exports: dict[str, tuple[str, ...]]):
    """``(__getattr__, __dir__)`` for the package ``package`` whose globals are ``namespace``:
    ``exports`` maps a module (relative to the package, as ``".core.optics.material"``) to the public
    names it defines."""
    where = {name: module for module, names in exports.items() for name in names}

    def __getattr__(name):
        module = where.get(name)
        if module is None:
            raise AttributeError(f"module {package!r} has no attribute {name!r}")
        value = getattr(importlib.import_module(module, package), name)
        namespace[name] = value  # found by ordinary lookup from now on
        return value

    def __dir__():
        return sorted(set(namespace) | set(where))

    return __getattr__, __dir__
