"""Property test (issue 12): bad input files load or raise InputError, and nothing is read outside
their folder.

Bases: the bundled IES files, spectra and preset JSON of presets/lamps/, EULUMDAT files made from
two bundled distributions (none ship), and the spectra rewritten in the other accepted layouts
(semicolons or tabs, decimal commas). Each example mutates one by bytes and lines (flips,
inserted bytes and tokens, deletions, duplicated, dropped, swapped and generated lines,
truncation) or points a file reference (``TILT=``, ``photometry_file``, ``spectrum_file``) at a
target of a list of hostile ones (``..``, absolute paths, symlinks out of and within the folder,
loops, /proc) or at generated text. Checked for every example: the reader returns or raises
:class:`InputError`, nothing else; every file opened during the load (``io.open``, which
``Path.read_*`` use, and ``builtins.open``) lies in the folder it may read; no message quotes the
sentinel written in the files outside. Each test runs a fixed number of derandomized examples and
prints the count and the time (``pytest -s``) and asserts the count.
"""

import contextlib
import io
import json
import os
import re
import shutil
import time
from pathlib import Path
from unittest import mock

import numpy as np
import pytest
from hypothesis import HealthCheck, example, given, settings
from hypothesis import strategies as st

from greenflux.core.light import lamp_presets as lamp_presets_module
from greenflux.core.errors import InputError
from greenflux.core.light.eulumdat import read_eulumdat
from greenflux.core.light.ies import read_ies
from greenflux.core.light.lamp_presets import LAMP_PRESETS_DIR, lamp_preset
from greenflux.core.light.photometry_files import read_photometry
from greenflux.core.spectra.spectrum_io import read_spectrum_csv

from test_photometry_files import ldt_text

SENTINEL = "SENTINEL-c41d-outside-the-folder"
LUMINAIRE, DAYLIGHT = "hps_1000w_reflector", "cie_d65"
TILT_TABLE = "1 4\n0 30 60 90\n1.0 0.9 0.8 0.5\n"
EXAMPLES = {"IES": 400, "EULUMDAT": 300, "spectrum CSV": 600, "lamp preset": 400}
pytestmark = pytest.mark.filterwarnings("error")  # an overflow warning is a bug too


def fuzz_settings(what):
    """A fixed number of derandomized examples; the deadline (per example, which takes ~20 ms)
    only catches a pathological input, with margin for two loaded cores."""
    return settings(max_examples=EXAMPLES[what], deadline=3000, derandomize=True, database=None,
                    suppress_health_check=[HealthCheck.too_slow, HealthCheck.data_too_large])


# ---- the folders: data to fuzz, and outside it, files that must never be read --------------------

@pytest.fixture(scope="module")
def places(tmp_path_factory):
    work = tmp_path_factory.mktemp("input-fuzz")
    data, outside, library = work / "data", work / "outside", work / "library"
    for folder in (data / "sub", outside):
        folder.mkdir(parents=True)
    ies = (LAMP_PRESETS_DIR / LUMINAIRE / f"{LUMINAIRE}.ies").read_bytes()
    (outside / "valid.tlt").write_text(TILT_TABLE)  # valid: only the open record can see it read
    (outside / "secret.txt").write_text(f"{SENTINEL}=/bin/bash\x00\n1 4\n0 30 60 90\n1 1 1 1\n")
    (outside / "lamp.ies").write_bytes(ies)
    shutil.copy(LAMP_PRESETS_DIR / LUMINAIRE / "spectrum.csv", outside / "spectrum.csv")
    shutil.copytree(LAMP_PRESETS_DIR / "daylight", outside / "daylight")
    (data / "tilt.tlt").write_text(TILT_TABLE)
    (data / "sub" / "tilt.tlt").write_text(TILT_TABLE)
    for name in (LUMINAIRE, DAYLIGHT, "daylight"):
        shutil.copytree(LAMP_PRESETS_DIR / name, library / name)
    links = {data / "link_in.tlt": data / "tilt.tlt", data / "link_out.tlt": outside / "valid.tlt",
             data / "link_secret": outside / "secret.txt", data / "loop.tlt": data / "loop.tlt",
             library / LUMINAIRE / "link_in.ies": library / LUMINAIRE / f"{LUMINAIRE}.ies",
             library / LUMINAIRE / "link_out.ies": outside / "lamp.ies",
             library / LUMINAIRE / "link_out.csv": outside / "spectrum.csv",
             library / LUMINAIRE / "link_secret": outside / "secret.txt",
             library / "daylight" / "link_out.csv": outside / "daylight" / "cie_d65.csv"}
    for link, target in links.items():
        link.symlink_to(target)
    lamp_preset(LUMINAIRE, library)  # colour-science imported and its data read before any record
    lamp_preset(DAYLIGHT, library)
    return {"data": data, "outside": outside, "library": library}


TARGETS = ["tilt.tlt", "sub/tilt.tlt", "link_in.tlt", "link_out.tlt", "link_secret", "loop.tlt",
           "../outside/valid.tlt", "../outside/secret.txt", "OUTSIDE/valid.tlt", "OUTSIDE/secret.txt",
           "sub/../../outside/valid.tlt", "../data/tilt.tlt", "/proc/self/environ", "/etc/passwd",
           "../" * 12 + "etc/passwd", "/dev/zero", ".", "..", "", "sub", "a\x00b", "x" * 300, "INCLUDE", "NONE",
           # the preset's own names and others
           f"{LUMINAIRE}.ies", "spectrum.csv", "link_in.ies", "link_out.ies", "link_out.csv",
           "../../outside/lamp.ies", "OUTSIDE/lamp.ies", "OUTSIDE/spectrum.csv", f"../{DAYLIGHT}/preset.json",
           "../daylight/cie_d65.csv", "../daylight/link_out.csv", "../../outside/daylight/cie_d65.csv",
           "OUTSIDE/daylight/cie_d65.csv", "../daylight/../../outside/daylight/cie_d65.csv",
           f"../{LUMINAIRE}/spectrum.csv"]
TARGET = st.one_of(st.sampled_from(TARGETS), st.text(max_size=20))


@contextlib.contextmanager
def recorded_opens():
    """The names of the files opened by ``io.open`` (``Path.read_*``) or ``open`` meanwhile."""
    opened, real_open = [], io.open

    def recording_open(file, *args, **kwargs):
        if isinstance(file, (str, bytes, os.PathLike)):
            opened.append(os.fsdecode(file))
        return real_open(file, *args, **kwargs)

    with mock.patch("io.open", recording_open), mock.patch("builtins.open", recording_open):
        yield opened


def loads_or_input_error(load, *folders):
    """``load()`` returns or raises InputError, opening files only in ``folders``; the message
    does not quote the sentinel. Anything else fails the example."""
    with recorded_opens() as opened:
        try:
            result, message, outcome = load(), "", "loaded"
        except InputError as exc:
            result, message, outcome = None, str(exc), "refused"
    OUTCOMES[outcome] += 1
    allowed = [Path(f).resolve() for f in folders]
    for name in opened:
        assert "\x00" not in name, f"opened a name with a NUL: {name!r}"
        assert any(Path(name).resolve().is_relative_to(f) for f in allowed), f"read {name!r} outside {folders}"
    assert SENTINEL not in message and "/bin/bash" not in message, message
    return result


COUNTS: dict = {}
OUTCOMES = {"loaded": 0, "refused": 0}


def run_counted(what, fuzz):
    """Run the hypothesis test ``fuzz``, print how many examples it ran and in what time, and
    check that it ran all it was asked for."""
    COUNTS[what] = 0
    OUTCOMES.update(loaded=0, refused=0)
    start = time.perf_counter()
    fuzz()
    print(f"\n{what} fuzz: {COUNTS[what]} examples in {time.perf_counter() - start:.1f} s "
          f"(reads: {OUTCOMES['loaded']} loaded, {OUTCOMES['refused']} refused)")
    assert COUNTS[what] >= EXAMPLES[what]


# ---- mutations ------------------------------------------------------------------------------------

GENERATED_LINE = st.text(st.sampled_from(list("0123456789.,;\t -+eE#[]=TILNCUDEOR\x00é")), max_size=40)
TOKENS = [b"0", b"-1", b"1e308", b"1e999", b"NaN", b"inf", b"abc", b";", b",", b"\t", b"\n", b"\r", b"#", b"\x00",
          b"TILT=INCLUDE", b"TILT=../outside/secret.txt", b"[MORE] ", b"999999999", b"0,5", b"1.000,5", b"\xff\xfe"]


@st.composite
def mutated(draw, bases):
    """A base (bytes) with 1 to 4 byte or line mutations."""
    data = bytearray(draw(st.sampled_from(bases)))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["flip", "insert", "token", "delete", "truncate", "duplicate line",
                                   "drop line", "swap lines", "generated line"]))
        i = draw(st.integers(0, max(len(data) - 1, 0)))
        if op == "flip" and data:
            data[i] = draw(st.integers(0, 255))
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=8))
        elif op == "token":
            data[i:i] = draw(st.sampled_from(TOKENS))
        elif op == "delete":
            del data[i:i + draw(st.integers(1, 64))]
        elif op == "truncate":
            del data[i:]
        else:
            lines = data.split(b"\n")
            k = draw(st.integers(0, len(lines) - 1))
            if op == "duplicate line":
                lines[k:k] = [lines[k]] * draw(st.integers(1, 50))
            elif op == "drop line":
                del lines[k]
            elif op == "swap lines":
                j = draw(st.integers(0, len(lines) - 1))
                lines[k], lines[j] = lines[j], lines[k]
            else:
                lines[k:k] = [draw(GENERATED_LINE).encode("utf-8")]
            data = bytearray(b"\n".join(lines))
    return bytes(data)


# ---- IES and EULUMDAT -------------------------------------------------------------------------------

IES_FILES = sorted(LAMP_PRESETS_DIR.glob("*/*.ies"))
IES_BASES = [p.read_bytes() for p in IES_FILES]
IES_BASES += [re.sub(rb"TILT=NONE", b"TILT=tilt.tlt", IES_BASES[0]), re.sub(rb"TILT=NONE", b"TILT=INCLUDE\r\n"
                                                                           + TILT_TABLE.encode(), IES_BASES[1])]


@st.composite
def ies_files(draw):
    data = draw(mutated(IES_BASES))
    if draw(st.integers(0, 2)) == 0:  # a third of them name a tilt file
        tilt = b"TILT=" + draw(TARGET).encode("utf-8", "surrogatepass")
        data = re.sub(rb"TILT=[^\r\n]*", lambda _: tilt, data, count=1)
    return data


def test_ies_files_load_or_raise_input_error_and_read_only_their_folder(places):
    data = places["data"]

    @fuzz_settings("IES")
    @given(raw=ies_files())
    @example(raw=IES_BASES[0].replace(b"TILT=NONE", b"TILT=../outside/valid.tlt"))  # would load, unseen
    @example(raw=IES_BASES[0].replace(b"TILT=NONE", b"TILT=OUTSIDE/secret.txt"))  # would be quoted
    def fuzz(raw):
        COUNTS["IES"] += 1
        raw = raw.replace(b"OUTSIDE", str(places["outside"]).encode())
        path = data / "lamp.ies"
        path.write_bytes(raw)
        p = loads_or_input_error(lambda: read_ies(path, type_b_step_deg=5.0), data)
        if p is not None:
            assert np.isfinite(p.luminous_flux_lm) and p.c_angles_deg[-1] == 360.0
        loads_or_input_error(lambda: read_photometry(path), data)

    run_counted("IES", fuzz)


def _ldt_from(ies_path):
    """A EULUMDAT text of a bundled IES distribution (lamp flux 2000 lm, so cd/klm = cd / 2)."""
    p = read_photometry(ies_path)
    c, g, cd = p.c_angles_deg, p.gamma_angles_deg, p.candela_table
    if c.size == 2:  # rotationally symmetric
        return ldt_text(1, np.array([0.0]), g, cd[:1] / 2.0)
    return ldt_text(0, c[:-1], g, cd[:-1] / 2.0)


LDT_BASES = [_ldt_from(LAMP_PRESETS_DIR / n / f"{n}.ies").encode("latin-1")
             for n in (LUMINAIRE, "led_white_toplight")]


def test_ldt_bases_are_valid():
    for base in LDT_BASES:
        assert read_eulumdat(base.decode("latin-1")).luminous_flux_lm > 0


def test_ldt_files_load_or_raise_input_error_and_read_only_their_folder(places):
    data = places["data"]

    @fuzz_settings("EULUMDAT")
    @given(raw=mutated(LDT_BASES))
    def fuzz(raw):
        COUNTS["EULUMDAT"] += 1
        path = data / "lamp.ldt"
        path.write_bytes(raw)
        p = loads_or_input_error(lambda: read_eulumdat(path), data)
        if p is not None:
            assert np.isfinite(p.luminous_flux_lm) and p.gamma_angles_deg[-1] == 180.0
        loads_or_input_error(lambda: read_photometry(path), data)

    run_counted("EULUMDAT", fuzz)


# ---- spectrum CSV -----------------------------------------------------------------------------------

CSV_FILES = [LAMP_PRESETS_DIR / LUMINAIRE / "spectrum.csv", LAMP_PRESETS_DIR / "led_white_toplight" / "spectrum.csv",
             LAMP_PRESETS_DIR / "daylight" / "cie_d65.csv"]
LAYOUTS = {"semicolons, decimal commas": (";", ","), "semicolons": (";", "."), "tabs, decimal commas": ("\t", ","),
           "tabs": ("\t", "."), "blanks": ("   ", ".")}


def _layout(text, separator, mark):
    """``text`` (comma-separated, decimal points) with another separator and decimal mark."""
    lines = []
    for line in text.splitlines():
        if line.startswith("#"):
            lines.append(line)
        else:
            lines.append(separator.join(f.replace(".", mark) for f in line.split(",")))
    return "\n".join(lines) + "\n"


@pytest.mark.parametrize("layout", LAYOUTS)
@pytest.mark.parametrize("path", CSV_FILES, ids=lambda p: p.parent.name + "/" + p.name)
def test_bundled_spectra_read_alike_in_every_accepted_layout(tmp_path, path, layout):
    original = read_spectrum_csv(path)
    copy = tmp_path / "spd.csv"
    copy.write_text(_layout(path.read_text(), *LAYOUTS[layout]))
    again = read_spectrum_csv(copy)
    np.testing.assert_array_equal(again.wavelengths_nm, original.wavelengths_nm)
    np.testing.assert_array_equal(again.values, original.values)


CSV_BASES = [p.read_bytes() for p in CSV_FILES]
CSV_BASES += [_layout(CSV_FILES[0].read_text(), *LAYOUTS[k]).encode() for k in ("semicolons, decimal commas",
                                                                               "tabs, decimal commas", "blanks")]
CSV_GENERATED = st.lists(GENERATED_LINE, max_size=12).map(lambda ls: "\n".join(ls).encode("utf-8"))


def test_spectrum_csv_files_load_or_raise_input_error(places):
    data = places["data"]

    @fuzz_settings("spectrum CSV")
    @given(raw=st.one_of(mutated(CSV_BASES), mutated(CSV_BASES), CSV_GENERATED))
    def fuzz(raw):
        COUNTS["spectrum CSV"] += 1
        path = data / "spd.csv"
        path.write_bytes(raw)
        s = loads_or_input_error(lambda: read_spectrum_csv(path), data)
        if s is not None:
            assert np.all(np.diff(s.wavelengths_nm) > 0) and np.all(np.isfinite(s.values))

    run_counted("spectrum CSV", fuzz)


# ---- lamp preset JSON ---------------------------------------------------------------------------------

PRESET_DOCS = {name: json.loads((LAMP_PRESETS_DIR / name / "preset.json").read_text(encoding="utf-8"))
               for name in (LUMINAIRE, DAYLIGHT)}
JSON_VALUE = st.recursive(st.none() | st.booleans() | st.integers() | st.integers(10 ** 300, 10 ** 500) | st.floats()
                          | st.text(max_size=12),
                          lambda inner: st.lists(inner, max_size=3) | st.dictionaries(st.text(max_size=5), inner,
                                                                                       max_size=3), max_leaves=6)


@st.composite
def preset_files(draw):
    """(preset name, preset.json bytes): half with a file field pointed at a target and nothing
    else changed, half with fields set to any JSON, dropped or scaled; a fifth of all with the JSON
    text then mutated by bytes."""
    name = draw(st.sampled_from(sorted(PRESET_DOCS)))
    doc = json.loads(json.dumps(PRESET_DOCS[name]))
    if draw(st.booleans()):
        fields = [["photometry_file"], ["spectrum_file"], ["photometry_file", "spectrum_file"]]
        for key in draw(st.sampled_from(fields)):
            doc[key] = draw(TARGET)
    else:
        for _ in range(draw(st.integers(1, 3))):
            key = draw(st.sampled_from(sorted(doc)))
            op = draw(st.sampled_from(["value", "drop", "scale"]))
            if op == "value":
                doc[key] = draw(JSON_VALUE)
            elif op == "drop":
                doc.pop(key, None)
            elif isinstance(doc.get(key), (int, float)) and not isinstance(doc.get(key), bool):
                doc[key] = doc[key] * draw(st.sampled_from([0.0, -1.0, 0.999, 1.01, 1e300, float("inf")]))
    raw = json.dumps(doc).encode("utf-8", "surrogatepass")
    if draw(st.integers(0, 4)) == 0:
        raw = draw(mutated([raw]))
    return name, raw


def _preset(name, **fields):
    return name, json.dumps({**PRESET_DOCS[name], **fields}).encode()


def test_lamp_preset_files_load_or_raise_input_error_and_read_only_their_folders(places):
    library = places["library"]

    @fuzz_settings("lamp preset")
    @given(preset=preset_files())
    @example(preset=_preset(LUMINAIRE, photometry_file="link_out.ies"))
    @example(preset=_preset(LUMINAIRE, spectrum_file="OUTSIDE/secret.txt"))
    @example(preset=_preset(DAYLIGHT, spectrum_file="OUTSIDE/daylight/cie_d65.csv"))
    @example(preset=_preset(LUMINAIRE, electrical_w=10 ** 400))
    def fuzz(preset):
        COUNTS["lamp preset"] += 1
        name, raw = preset
        raw = raw.replace(b"OUTSIDE", json.dumps(str(places["outside"]))[1:-1].encode())
        (library / name / "preset.json").write_bytes(raw)
        lamp_presets_module._cache.clear()  # a rewrite within one clock tick keeps the file's stamp
        folders = (library / name,) + ((library / "daylight",) if name == DAYLIGHT else ())
        loads_or_input_error(lambda: lamp_preset(name, library), *folders)

    try:
        run_counted("lamp preset", fuzz)
    finally:
        for name, doc in PRESET_DOCS.items():  # the library as it was, for any later test
            (library / name / "preset.json").write_text(json.dumps(doc), encoding="utf-8")
        lamp_presets_module._cache.clear()
