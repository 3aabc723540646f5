"""Input files stay in their place and in their size (issue 12, defects 3 and 5).

A file named by a data file (an IES ``TILT=`` file, a lamp preset's ``spectrum_file`` and
``photometry_file``) must lie in the referencing file's folder or below it, ``..`` and symlinks
followed; anything else is refused with an error naming the referencing file and the field and
quoting nothing of the other file. Photometric files above the size limit are refused before they
are read, and an IES file's label lines are read in linear time.
"""

import hashlib
import json
import re
import shutil
import subprocess
import sys

import numpy as np
import pytest

from greenflux.core.light.eulumdat import read_eulumdat
from greenflux.core.errors import InputError
from greenflux.core.light.ies import MAX_PHOTOMETRIC_FILE_BYTES, read_ies
from greenflux.core.light.lamp_presets import LAMP_PRESETS_DIR, lamp_preset
from greenflux.core.light.photometry import PhotometryFileError
from greenflux.core.light.photometry_files import read_photometry

from test_photometry_files import V_FULL, ies_text

SENTINEL = "SENTINEL-6b1f-do-not-echo"
TILT_TABLE = "1 4\n0 30 60 90\n1.0 0.9 0.8 0.5\n"
CD = np.full((1, V_FULL.size), 100.0)


@pytest.fixture
def places(tmp_path):
    """(data folder, outside folder): the outside one holds a valid tilt table and a sentinel file."""
    inside, outside = tmp_path / "lamp", tmp_path / "outside"
    inside.mkdir()
    outside.mkdir()
    (outside / "valid.tlt").write_text(TILT_TABLE)
    (outside / "secret.txt").write_text(f"{SENTINEL}=/bin/bash\x00HOME=/root\n")
    return inside, outside


def _ies(folder, tilt):
    path = folder / "lamp.ies"
    path.write_text(ies_text(V_FULL, [0.0], CD, tilt=tilt))
    return path


# ---- IES TILT= files ---------------------------------------------------------------------------

@pytest.mark.parametrize("target", ["../outside/valid.tlt", "../outside/secret.txt", "ABSOLUTE/valid.tlt",
                                    "ABSOLUTE/secret.txt", "../lamp/../outside/valid.tlt"])
@pytest.mark.parametrize("reader", [read_ies, read_photometry])
def test_tilt_file_outside_the_folder_is_refused(places, target, reader):
    inside, outside = places
    path = _ies(inside, target.replace("ABSOLUTE", str(outside)))
    with pytest.raises(PhotometryFileError, match=r"lamp\.ies' line 4: TILT=.* outside the folder") as info:
        reader(path)
    assert SENTINEL not in str(info.value) and "/bin/bash" not in str(info.value)


@pytest.mark.parametrize("link_to", ["valid.tlt", "secret.txt"])
def test_tilt_symlink_out_of_the_folder_is_refused(places, link_to):
    inside, outside = places
    (inside / "lamp.tlt").symlink_to(outside / link_to)
    with pytest.raises(PhotometryFileError, match="TILT=.* outside the folder") as info:
        read_ies(_ies(inside, "lamp.tlt"), tilt_deg=30.0)
    assert SENTINEL not in str(info.value)


def test_tilt_file_below_the_folder_or_linked_within_it_is_read(places):
    inside, _ = places
    (inside / "tilt").mkdir()
    (inside / "tilt" / "lamp.tlt").write_text(TILT_TABLE)
    assert read_ies(_ies(inside, "tilt/lamp.tlt"), tilt_deg=30.0).candela_table[0, 0] == pytest.approx(90.0)
    (inside / "link.tlt").symlink_to(inside / "tilt" / "lamp.tlt")
    assert read_ies(_ies(inside, "link.tlt"), tilt_deg=60.0).candela_table[0, 0] == pytest.approx(80.0)
    # the folder itself reached through a link: the tilt file is still beside the IES file
    (inside.parent / "alias").symlink_to(inside, target_is_directory=True)
    assert read_ies(inside.parent / "alias" / "lamp.ies", tilt_deg=60.0).candela_table[0, 0] == pytest.approx(80.0)


@pytest.mark.parametrize("spec", ["/proc/self/environ", "../../../../../../../../etc/passwd", "a\x00b.tlt",
                                  "x" * 5000])
def test_hostile_tilt_names_raise_photometry_file_error(places, spec):
    inside, _ = places
    path = inside / "lamp.ies"
    path.write_text(ies_text(V_FULL, [0.0], CD, tilt=spec), encoding="utf-8")
    with pytest.raises(PhotometryFileError) as info:
        read_ies(path)
    assert "SHELL" not in str(info.value) and "root:" not in str(info.value)
    assert len(str(info.value)) < 600 + len(str(path))


# ---- lamp preset files ---------------------------------------------------------------------------

@pytest.fixture
def library(tmp_path):
    """A copy of one luminaire, one daylight preset and the daylight spectra, and a folder beside it."""
    lib = tmp_path / "library"
    for name in ("hps_1000w_reflector", "cie_d65", "daylight"):
        shutil.copytree(LAMP_PRESETS_DIR / name, lib / name)
    outside = tmp_path / "outside"
    shutil.copytree(LAMP_PRESETS_DIR / "hps_1000w_reflector", outside)  # valid files, in the wrong place
    shutil.copytree(LAMP_PRESETS_DIR / "daylight", outside / "daylight")
    (outside / "secret.txt").write_text(f"{SENTINEL}\n400,1\n")
    return lib, outside


def _edit(lib, name, **fields):
    path = lib / name / "preset.json"
    doc = json.loads(path.read_text(encoding="utf-8"))
    doc.update(fields)
    path.write_text(json.dumps(doc), encoding="utf-8")


@pytest.mark.parametrize("field, value", [
    ("photometry_file", "../../outside/hps_1000w_reflector.ies"),
    ("photometry_file", "OUTSIDE/hps_1000w_reflector.ies"),
    ("photometry_file", "OUTSIDE/secret.txt"),
    ("photometry_file", "../cie_d65/preset.json"),
    ("spectrum_file", "../../outside/spectrum.csv"),
    ("spectrum_file", "OUTSIDE/secret.txt"),
])
def test_luminaire_file_outside_its_folder_is_refused(library, field, value):
    lib, outside = library
    _edit(lib, "hps_1000w_reflector", **{field: value.replace("OUTSIDE", str(outside))})
    with pytest.raises(InputError, match=rf"hps_1000w_reflector/preset\.json'?: field '{field}' .*outside") as info:
        lamp_preset("hps_1000w_reflector", lib)
    assert SENTINEL not in str(info.value)


@pytest.mark.parametrize("file", ["spectrum.csv", "hps_1000w_reflector.ies"])
def test_luminaire_file_linked_out_of_its_folder_is_refused(library, file):
    lib, outside = library
    (lib / "hps_1000w_reflector" / file).unlink()
    (lib / "hps_1000w_reflector" / file).symlink_to(outside / file)
    with pytest.raises(InputError, match=r"preset\.json'?: field '\w+_file' .*outside"):
        lamp_preset("hps_1000w_reflector", lib)


def test_daylight_spectrum_must_come_from_the_librarys_daylight_folder(library):
    lib, outside = library
    assert lamp_preset("cie_d65", lib).spectrum is not None  # "../daylight/cie_d65.csv" is the library's own
    _edit(lib, "cie_d65", spectrum_file=str(outside / "daylight" / "cie_d65.csv"))
    with pytest.raises(InputError, match=r"cie_d65/preset\.json'?: field 'spectrum_file' .*outside"):
        lamp_preset("cie_d65", lib)
    _edit(lib, "cie_d65", spectrum_file="../../outside/daylight/cie_d65.csv")
    with pytest.raises(InputError, match="field 'spectrum_file' .*outside"):
        lamp_preset("cie_d65", lib)


def test_preset_field_values_are_quoted_short(library):
    lib, _ = library
    _edit(lib, "hps_1000w_reflector", electrical_w="w" * 100_000)
    with pytest.raises(InputError, match="'electrical_w' must be a finite number") as info:
        lamp_preset("hps_1000w_reflector", lib)
    assert len(str(info.value)) < 600
    _edit(lib, "hps_1000w_reflector", electrical_w=1050.0, photometry_file="p" * 100_000 + ".ies")
    with pytest.raises(InputError, match="'photometry_file'") as info:
        lamp_preset("hps_1000w_reflector", lib)
    assert len(str(info.value)) < 600 + len(str(lib))


def test_preset_number_too_large_for_a_float_is_an_input_error(library):
    lib, _ = library
    path = lib / "hps_1000w_reflector" / "preset.json"
    text = path.read_text(encoding="utf-8")
    path.write_text(re.sub(r'"electrical_w": [^,]+', '"electrical_w": 1' + "0" * 400, text, count=1), encoding="utf-8")
    with pytest.raises(InputError, match=r"'electrical_w' must be a finite number > 0, got 10000.*\.\.\."):
        lamp_preset("hps_1000w_reflector", lib)


# ---- size limit and linear label lines -------------------------------------------------------------

def _oversized(path, n_bytes):
    with open(path, "wb") as f:
        f.truncate(n_bytes)  # a sparse file: no disk or time spent on its content
    return path


@pytest.mark.parametrize("reader, name", [(read_ies, "big.ies"), (read_eulumdat, "big.ldt"),
                                          (read_photometry, "big.ies")])
def test_photometric_file_above_the_limit_is_refused_before_reading(tmp_path, reader, name):
    path = _oversized(tmp_path / name, MAX_PHOTOMETRIC_FILE_BYTES + 1)
    with pytest.raises(PhotometryFileError, match=rf"{name}': .*{MAX_PHOTOMETRIC_FILE_BYTES + 1:,} bytes.*"
                                                  rf"limit of {MAX_PHOTOMETRIC_FILE_BYTES:,} bytes"):
        reader(path)


def test_file_at_the_limit_is_read(tmp_path):
    text = ies_text(V_FULL, [0.0], CD)
    path = tmp_path / "padded.ies"
    pad = MAX_PHOTOMETRIC_FILE_BYTES - len(text.encode()) - 1
    head, rest = text.split("\n", 1)
    path.write_bytes(f"{head}\n{'[OTHER] ' + 'x' * (pad - 8)}\n{rest}".encode())
    assert path.stat().st_size == MAX_PHOTOMETRIC_FILE_BYTES
    assert len(read_ies(path).keywords["OTHER"]) == pad - 8


MORE_LINES = 900_000
_MORE_SCRIPT = """
import hashlib, sys
from greenflux.core.light.ies import read_ies
text = read_ies(sys.argv[1]).keywords["OTHER"]
print(len(text.splitlines()), hashlib.sha256(text.encode()).hexdigest())
"""


def test_many_more_lines_are_read_whole_and_in_linear_time(tmp_path):
    """900k [MORE] lines (13.5 MB, below the limit): every line kept, in order. The reader that
    rebuilt the keyword text on every line (quadratic) took 0.2 s for 20k such lines, 2 s for 80k
    and 9.5 s for 200k on the machine this was written on, and ran past the 40 s timeout on this
    file; the linear one reads it in about 2 s. The subprocess's timeout is the only bound on time
    here, a generous one: a regression fails instead of making the run minutes slower, and no
    durations are compared."""
    parts = [f"p{k:06d}" for k in range(MORE_LINES)]
    text = ies_text(V_FULL, [0.0], CD, label=("[TEST] T-1", f"[OTHER] {parts[0]}",
                                              *(f"[MORE] {p}" for p in parts[1:]), "[LAMP] L"))
    path = tmp_path / "more.ies"
    path.write_text(text)
    assert path.stat().st_size < MAX_PHOTOMETRIC_FILE_BYTES
    try:
        run = subprocess.run([sys.executable, "-c", _MORE_SCRIPT, str(path)], capture_output=True, text=True,
                             timeout=40)
    except subprocess.TimeoutExpired:
        pytest.fail(f"reading {MORE_LINES} [MORE] lines took over 40 s: the label lines are not read in linear time")
    assert run.returncode == 0, run.stderr[-2000:]
    expected = "\n".join(parts)
    assert run.stdout.split() == [str(MORE_LINES), hashlib.sha256(expected.encode()).hexdigest()]


def test_more_continues_the_keyword_before_it():
    p = read_ies(ies_text(V_FULL, [0.0], CD, label=("[TEST] a", "[MORE] b", "[LAMP] c", "[MORE] d",
                                                    "[TEST] e", "[MORE] f")))
    assert p.keywords["TEST"] == "a\nb\ne\nf" and p.keywords["LAMP"] == "c\nd"
