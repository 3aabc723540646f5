"""Sweep files: a base scene builder, the axes to vary, and trace settings, as TOML.

    [sweep]
    name = "Supplementary light in winter"  # optional: the tables' title
    scene = "greenhouse_case"               # a registered scene builder (core/sweep/scene_registry.py)
    plants = "Plant *"                      # optional: objects summed as "plants"

    [scene]                  # keyword arguments of the builder, the same in every case
    lamp = "led_red_blue_toplight"

    [axes]                   # builder keyword = the values it takes; every combination is a case
    spacing_m = [1.0, 2.0]
    when = [2024-03-20T12:00:00+01:00, 2024-12-21T12:00:00+01:00]
    crop = ["tomato", "lettuce"]

    [trace]                  # gf.trace settings of every case (TraceSettings.make's names)
    photons = 100_000
    seed = 1                 # the same seed in every case: common random numbers across cases

Cases run in the axes' order, the first axis varying slowest. Errors name the file and the field.

``scene`` names a builder of the registry (the project's own, ones registered from Python with
``register_scene``, ones installed packages declare as ``greenflux.scenes`` entry points), never a
module: a sweep file cannot make GreenFlux import or call anything else. The old spelling
"greenflux.scenes.sweep_cases:greenhouse_case" is read as the registered builder it names. The
[scene] and [axes] keys must be keywords the builder takes. The parsed Sweep carries the builder
itself, so Dask workers call the client's builder (pickled by reference: its module must be
importable on the workers, e.g. an installed package; one defined in a script travels by value).
"""

from __future__ import annotations

import datetime as _dt
import inspect
import itertools
import tomllib
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from ..errors import InputError
from .scene_registry import scene_builder, scene_name
from ..settings import TraceSettings

SECTIONS = ("sweep", "scene", "axes", "trace")
SWEEP_KEYS = ("name", "scene", "plants")
TRACE_KEYS = ("photons", "seed", "max_depth", "wavelengths", "min_power", "roulette", "spectral", "batches",
              "dispatch_photons", "stratified", "target_error", "time_limit", "target")
DEFAULT_PLANTS = "Plant *"


@dataclass(frozen=True)
class SweepCase:
    """One combination: ``index`` (0-based, in sweep order) and the axes' ``values``."""

    index: int
    values: dict


@dataclass(frozen=True)
class Sweep:
    """A parsed sweep file (module docstring). ``source`` names it in messages; ``builder`` is
    the registered name of the scene builder and ``build`` (when given) the builder itself."""

    builder: str
    axes: dict
    scene: dict = field(default_factory=dict)
    trace: dict = field(default_factory=dict)
    name: str = "sweep"
    plants: str = DEFAULT_PLANTS
    source: str = "<sweep>"
    build: Callable | None = field(default=None, compare=False, repr=False)

    def cases(self) -> list[SweepCase]:
        """Every combination of the axes' values, the first axis varying slowest."""
        names = list(self.axes)
        return [SweepCase(i, dict(zip(names, combo)))
                for i, combo in enumerate(itertools.product(*(self.axes[n] for n in names)))]

    def builder_kwargs(self, case: SweepCase) -> dict:
        return {**self.scene, **case.values}

    def load_builder(self):
        """The scene builder: ``build``, else the registry's ``builder`` (core/sweep/scene_registry.py)."""
        if self.build is not None:
            return self.build
        return scene_builder(self.builder, f"sweep file {self.source!r}: [sweep] scene")

    def check_builder(self):
        """InputError naming the field unless the builder takes the [scene] and [axes] keywords."""
        check_keywords(self.load_builder(), self.builder, self.scene, self.axes, f"sweep file {self.source!r}")


def read_sweep(path) -> Sweep:
    """Read and check a sweep file (module docstring); InputError names the file and the field."""
    path = Path(path)
    try:
        with open(path, "rb") as f:
            doc = tomllib.load(f)
    except OSError as exc:
        raise InputError(f"sweep file {str(path)!r}: cannot read it ({exc.strerror})") from None
    except tomllib.TOMLDecodeError as exc:
        raise InputError(f"sweep file {str(path)!r}: not valid TOML ({exc})") from None
    except UnicodeDecodeError as exc:  # tomllib decodes the bytes itself and lets this through
        raise InputError(f"sweep file {str(path)!r}: not UTF-8 text (byte {exc.start})") from None
    except RecursionError:  # tomllib parses nested arrays and inline tables recursively
        raise InputError(f"sweep file {str(path)!r}: arrays or tables nested too deeply") from None
    return parse_sweep(doc, source=str(path))


def parse_sweep(doc: dict, source: str = "<sweep>") -> Sweep:
    """A Sweep from a parsed TOML document (see read_sweep)."""
    where = f"sweep file {source!r}"
    _known(doc, SECTIONS, where, "section")
    for section in SECTIONS:
        if not isinstance(doc.get(section, {}), dict):
            raise InputError(f"{where}: [{section}] must be a table")
    head = doc.get("sweep", {})
    _known(head, SWEEP_KEYS, f"{where}, [sweep]", "key")
    builder = scene_name(head.get("scene"), f"{where}: [sweep] scene")  # registered names only: no import
    for key in ("name", "plants"):
        if key in head and not (isinstance(head[key], str) and head[key]):
            raise InputError(f"{where}: [sweep] {key} must be a non-empty string, got {head[key]!r}")
    axes = doc.get("axes", {})
    if not axes:
        raise InputError(f"{where}: [axes] must name at least one builder keyword and the values it takes")
    for name, values in axes.items():
        if not isinstance(values, list) or not values:
            raise InputError(f"{where}: [axes] {name} must be a non-empty list of values, got {values!r}")
        if len(set(map(value_text, values))) != len(values):
            raise InputError(f"{where}: [axes] {name} lists a value twice: {values!r}")
    scene = doc.get("scene", {})
    both = sorted(set(scene) & set(axes))
    if both:
        raise InputError(f"{where}: {both[0]!r} is both fixed in [scene] and varied in [axes]")
    build = scene_builder(builder, f"{where}: [sweep] scene")
    check_keywords(build, builder, scene, axes, where)
    trace = doc.get("trace", {})
    _known(trace, TRACE_KEYS, f"{where}, [trace]", "setting")
    trace = {k: tuple(v) if isinstance(v, list) else v for k, v in trace.items()}  # wavelengths, target
    check_trace(trace, f"{where}, [trace]")
    return Sweep(builder, dict(axes), dict(scene), trace, head.get("name", Path(source).stem),
                 head.get("plants", DEFAULT_PLANTS), source, build)


def check_keywords(builder, name: str, scene: dict, axes: dict, where: str):
    """InputError naming the field unless ``builder`` (registered as ``name``) takes every
    [scene] and [axes] key as a keyword and gets every argument it has no default for."""
    try:
        params = list(inspect.signature(builder).parameters.values())
    except (TypeError, ValueError):  # no signature to read (some C functions): the call will tell
        return
    keywords = [p.name for p in params if p.kind in (p.POSITIONAL_OR_KEYWORD, p.KEYWORD_ONLY)]
    if not any(p.kind is p.VAR_KEYWORD for p in params):
        for section, table in (("scene", scene), ("axes", axes)):
            for key in table:
                if key not in keywords:
                    raise InputError(f"{where}: [{section}] {key}: the scene builder {name!r} takes no keyword "
                                     f"{key!r} (it takes: {', '.join(keywords) or 'none'})")
    for p in params:
        if p.default is not p.empty or p.kind in (p.VAR_POSITIONAL, p.VAR_KEYWORD):
            continue
        if p.kind is p.POSITIONAL_ONLY:
            raise InputError(f"{where}: the scene builder {name!r} needs {p.name!r} by position, which a sweep "
                             "cannot give (a builder takes keywords)")
        if p.name not in scene and p.name not in axes:
            raise InputError(f"{where}: the scene builder {name!r} needs {p.name!r}: set it in [scene] or [axes]")


def check_trace(options: dict, where: str) -> TraceSettings:
    """The settings ``options`` make (gf.trace's keyword names), or InputError naming ``where``."""
    try:
        return TraceSettings.make(**options)
    except (InputError, TypeError) as exc:
        raise InputError(f"{where}: {exc}") from None


def value_text(value) -> str:
    """An axis value as the tables write it: date-times in ISO 8601, numbers as TOML wrote them."""
    if isinstance(value, (_dt.datetime, _dt.date, _dt.time)):
        return value.isoformat()
    return str(value)


def _known(table: dict, allowed, where: str, what: str):
    unknown = [k for k in table if k not in allowed]
    if unknown:
        raise InputError(f"{where}: unknown {what} {unknown[0]!r} (known: {', '.join(allowed)})")
