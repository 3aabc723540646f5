"""Property test: sweep files as TOML text (the example with bytes, lines or values mutated, and
random documents of tables) either read into a Sweep or raise InputError, nothing else, quickly,
and reading one never imports a module, least of all one the file names (issue 12)."""

import datetime as dt
import importlib
import importlib.metadata
import json
import math
import re
import sys
import time
from contextlib import contextmanager
from pathlib import Path

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from greenflux.core.errors import InputError
from greenflux.core.sweep.scene_registry import scene_names
from greenflux.core.sweep.sweep_file import SECTIONS, SWEEP_KEYS, TRACE_KEYS, Sweep, read_sweep

EXAMPLE = (Path(__file__).parents[2] / "examples" / "sweep_greenhouse.toml").read_text()
EXAMPLES = 150  # per test: four tests of about 2-6 s each here
DEADLINE = dt.timedelta(seconds=2)  # far above a read (~10 ms): a hang or a blow-up fails
# Module names a hostile file might give; none may be imported (some are real, some are not).
MODULES = ["shutil:rmtree", "os:system", "subprocess:run", "builtins:exec", "tabnanny:check", "wave:open",
           "mailbox:mbox", "gf_fuzz_never_imported:builder", "gf_fuzz_never_imported", "tabnanny",
           "importlib:import_module", "greenflux.scenes.sweep_cases:greenhouse_case",
           "greenflux.scenes.sweep_cases:lamp_layout", "greenflux.scenes.paper:complex_scene", "greenhouse_case"]
KEYWORDS = ["lamp", "spacing_m", "crop", "when", "mounting_height_m", "lamp_ppf_umol_s", "latitude_deg",
            "longitude_deg", "utc_offset_h", "tz", "seed", "path", "ignore_errors"]
KEYS = st.one_of(st.sampled_from([*SECTIONS, *SWEEP_KEYS, *TRACE_KEYS, *KEYWORDS]), st.text(max_size=12))
STRINGS = st.one_of(st.sampled_from(MODULES), st.sampled_from(["tomato", "lettuce", "led_red_blue_toplight", "none",
                                                               "Plant *", "", "2024-06-21T12:00+02:00"]),
                    st.text(max_size=20))
SCALARS = st.one_of(STRINGS, st.booleans(), st.integers(-2**70, 2**70), st.integers(-3, 10**7),
                    st.floats(allow_nan=True, allow_infinity=True),
                    st.datetimes(timezones=st.none() | st.just(dt.timezone(dt.timedelta(hours=1)))),
                    st.dates(), st.times())
VALUES = st.recursive(SCALARS, lambda inner: st.lists(inner, max_size=4) | st.dictionaries(KEYS, inner, max_size=3),
                      max_leaves=8)

runs, read = {}, {}


def toml_value(v) -> str:
    """``v`` as a TOML literal (tomllib reads, it does not write)."""
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, float):
        return "nan" if math.isnan(v) else ("inf" if v > 0 else "-inf") if math.isinf(v) else repr(v)
    if isinstance(v, str):
        return toml_string(v)
    if isinstance(v, (dt.datetime, dt.date, dt.time)):
        return v.isoformat()
    if isinstance(v, list):
        return "[" + ", ".join(map(toml_value, v)) + "]"
    if isinstance(v, dict):
        return "{" + ", ".join(f"{toml_string(k)} = {toml_value(x)}" for k, x in v.items()) + "}"
    return str(v)


def toml_string(text: str) -> str:
    # JSON's escapes are TOML's, but for DEL (TOML wants it escaped) and surrogate pairs (not in TOML)
    return json.dumps(text, ensure_ascii=False).replace("\x7f", "\\u007f")


def toml_document(doc: dict) -> str:
    lines = [f"{toml_string(k)} = {toml_value(v)}" for k, v in doc.items() if not isinstance(v, dict)]
    for name, table in doc.items():
        if isinstance(table, dict):
            lines += [f"[{toml_string(name)}]", *(f"{toml_string(k)} = {toml_value(v)}" for k, v in table.items())]
    return "\n".join(lines) + "\n"


@st.composite
def mutated_bytes(draw):
    data = bytearray(EXAMPLE.encode())
    for _ in range(draw(st.integers(1, 6))):
        i = draw(st.integers(0, len(data)))
        op = draw(st.sampled_from(["delete", "insert", "replace", "truncate", "duplicate"]))
        if op == "delete":
            del data[i:i + draw(st.integers(1, 20))]
        elif op == "insert":
            data[i:i] = draw(st.one_of(st.binary(min_size=1, max_size=6), st.sampled_from(
                [b"[", b"]", b"=", b"\"", b"'''", b"\n", b"#", b"{", b".", b"\xff", b"\x00", b"[" * 1500])))
        elif op == "replace" and i < len(data):
            data[i] = draw(st.integers(0, 255))
        elif op == "truncate":
            del data[i:]
        elif op == "duplicate":
            data[i:i] = data[i:i + draw(st.integers(1, 200))]
    return bytes(data)


@st.composite
def mutated_lines(draw):
    lines = EXAMPLE.splitlines()
    for _ in range(draw(st.integers(1, 5))):
        i = draw(st.integers(0, len(lines)))
        op = draw(st.sampled_from(["drop", "duplicate", "swap", "insert"]))
        if op == "drop" and i < len(lines):
            del lines[i]
        elif op == "duplicate" and i < len(lines):
            lines.insert(i, lines[i])
        elif op == "swap" and i + 1 < len(lines):
            lines[i], lines[i + 1] = lines[i + 1], lines[i]
        elif op == "insert":
            lines.insert(i, draw(st.one_of(st.sampled_from([f"[{s}]" for s in (*SECTIONS, "extra", "sweep.x")]),
                                           st.builds(lambda k, v: f"{toml_string(k)} = {toml_value(v)}",
                                                     KEYS, VALUES))))
    return "\n".join(lines).encode()


@st.composite
def mutated_values(draw):
    lines = EXAMPLE.splitlines()
    assigned = [i for i, line in enumerate(lines) if re.match(r"\w+ *=", line)]
    for _ in range(draw(st.integers(1, 4))):
        i = draw(st.sampled_from(assigned))
        key = lines[i].split("=", 1)[0].strip()
        lines[i] = f"{key} = {toml_value(draw(VALUES))}"
    return "\n".join(lines).encode()


TRACE_VALUES = st.one_of(st.integers(1, 20_000), st.sampled_from([[350, 800, 10], [400, 700, 100], True]), VALUES)


@st.composite
def random_documents(draw):
    if draw(st.booleans()):  # any tables of any values
        doc = draw(st.dictionaries(KEYS, st.one_of(st.dictionaries(KEYS, VALUES, max_size=5), VALUES), max_size=5))
    else:  # the four sections with likely keys, so that the checks past [sweep] scene run too
        sometimes = lambda s: st.one_of(s, VALUES)  # noqa: E731
        scene = st.one_of(st.just("greenhouse_case"), st.sampled_from(MODULES))
        doc = {"sweep": {"scene": draw(scene),
                         **draw(st.dictionaries(st.sampled_from(SWEEP_KEYS[::2]), sometimes(STRINGS), max_size=2))},
               "axes": draw(st.dictionaries(st.sampled_from(KEYWORDS), sometimes(st.lists(SCALARS, min_size=1,
                                                                                          max_size=3)), max_size=3)),
               "scene": draw(st.dictionaries(st.sampled_from(KEYWORDS), SCALARS, max_size=2)),
               "trace": draw(st.dictionaries(st.sampled_from(TRACE_KEYS), TRACE_VALUES, max_size=3))}
    return toml_document(doc).encode()


@contextmanager
def no_imports(text: str):
    """Fails unless the block imports nothing: no import_module call and no module new in
    sys.modules that ``text`` names."""
    calls, real = [], (importlib.import_module, importlib.metadata.import_module)

    def refuse(name, package=None):
        calls.append(name)
        raise ImportError(f"the fuzz test refuses to import {name!r}")

    before = set(sys.modules)
    importlib.import_module = importlib.metadata.import_module = refuse
    try:
        yield
    finally:
        importlib.import_module, importlib.metadata.import_module = real
    new = set(sys.modules) - before
    assert not calls, f"reading the sweep file called import_module{calls}"
    named = [m for m in new if any(part in text for part in m.split("."))]
    assert not named, f"reading the sweep file imported {named}"


def check_reads(path: Path, data: bytes) -> bool:
    """True if ``data`` reads into a Sweep, False if it is refused with InputError."""
    path.write_bytes(data)
    text = data.decode("utf-8", "replace")
    t0 = time.perf_counter()
    with no_imports(text):
        try:
            sweep = read_sweep(path)
        except InputError as exc:
            assert str(path) in str(exc)  # the message names the file
            sweep = None
        else:
            assert isinstance(sweep, Sweep) and sweep.builder in scene_names() and callable(sweep.build)
    assert time.perf_counter() - t0 < 1.0
    return sweep is not None


@pytest.fixture(scope="module")
def sweep_path(tmp_path_factory):
    read_sweep(Path(__file__).parents[2] / "examples" / "sweep_greenhouse.toml")  # the builders' imports, once
    scene_names()
    path = tmp_path_factory.mktemp("fuzz") / "fuzzed.toml"
    yield path
    print("\nsweep fuzz examples:", ", ".join(f"{k} {v}" for k, v in runs.items()))


def fuzz(name, strategy, *examples):
    """A test of ``strategy``'s documents; it counts the examples it ran and needs EXAMPLES of them."""
    @settings(max_examples=EXAMPLES, deadline=DEADLINE, database=None)
    @given(data=strategy)
    def run(path, data):
        runs[name] = runs.get(name, 0) + 1
        read[name] = read.get(name, 0) + check_reads(path, data)

    for e in examples:
        run = example(data=e)(run)

    def test(sweep_path):
        runs[name] = read[name] = 0
        t0 = time.perf_counter()
        run(sweep_path)
        print(f"\n{name}: {runs[name]} examples in {time.perf_counter() - t0:.1f} s ({read[name]} read into a "
              f"Sweep, the others refused with InputError)")
        assert runs[name] >= EXAMPLES
    test.__name__ = f"test_{name}_read_or_raise_input_error"
    return test


test_bytes = fuzz("mutated_bytes", mutated_bytes(), b"a = " + b"[" * 2000, EXAMPLE.encode() + b"\xff\xfe",
                  b"\x00" * 10)
test_lines = fuzz("mutated_lines", mutated_lines())
test_values = fuzz("mutated_values", mutated_values(),
                   EXAMPLE.replace('"greenhouse_case"', '"shutil:rmtree"').replace("seed = 1 ", "path = '/' ").encode())
test_documents = fuzz("random_documents", random_documents())


def test_the_import_check_catches_an_import():
    with pytest.raises(AssertionError, match="called import_module"):
        with no_imports("tabnanny"):
            with pytest.raises(ImportError):
                importlib.import_module("tabnanny")
    sys.modules.pop("wave", None)
    with pytest.raises(AssertionError, match=r"imported \['wave'\]"):
        with no_imports("wave:open"):
            __import__("wave")  # an import statement's own way in
