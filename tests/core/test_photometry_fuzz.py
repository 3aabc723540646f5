"""Property test: mutated IES and EULUMDAT files (tokens deleted, inserted or replaced, truncation,
garbage bytes, huge numbers, NaN text) raise InputError and nothing else, or read into a valid
Photometry."""

import re
import tempfile
from pathlib import Path

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import greenflux as gf
from greenflux.core.light.eulumdat import read_eulumdat
from greenflux.core.light.ies import read_ies
from greenflux.core.light.photometry_files import photometry_format, read_photometry

from test_photometry_files import C_LDT, G_LDT, LDT_F, STORED, TILT, V_FULL, ies_text, ldt_text, table

V = np.arange(0.0, 90.1, 15.0)
IES_BASES = [
    ies_text(V, [0.0, 45.0, 90.0], np.full((3, V.size), 10.0), tilt="INCLUDE", tilt_numbers=TILT),
    ies_text(V, [90.0, 180.0, 270.0], np.full((3, V.size), 10.0), header="", label=("free text",)),
    ies_text(np.arange(-90.0, 90.1, 30.0), np.arange(0.0, 90.1, 30.0), np.ones((4, 7)), ptype=2, sep=","),
    ies_text(V_FULL[::4], [0.0], np.ones((1, 10)), header="IES:LM-63-2019", opening=(-0.1, -0.1, -0.1)),
]
LDT_BASES = [
    ldt_text(3, C_LDT, G_LDT[::6], table(LDT_F[3], C_LDT[STORED[3]], G_LDT[::6])),
    ldt_text(0, C_LDT[::6], G_LDT[::9], np.ones((4, 5)),
             lamp_sets=((-1, "LED", 900.0, "3000K", "90", 9.0), (2, "X", 800.0, "", "", 1.0))),
    ldt_text(4, C_LDT, G_LDT[:19:3], np.ones((7, 7))),
]
TOKENS = st.sampled_from(["0", "-1", "1", "2", "3", "4", "90", "180", "270", "360", "1e308", "-1e308", "1e999",
                          "NaN", "nan", "inf", "-inf", "1.5", "abc", "TILT=INCLUDE", "TILT=NONE", "TILT=x.tlt",
                          "[MORE]", "IESNA:LM-63-2002", "\n", ",", "", "999999999", "4294967297", "-0", "\x00"])
GARBAGE = st.binary(min_size=1, max_size=8).map(lambda b: b.decode("latin-1"))


@st.composite
def mutated(draw, bases):
    parts = re.findall(r"\s+|[^\s,]+|,", draw(st.sampled_from(bases)))
    for _ in range(draw(st.integers(1, 4))):
        op = draw(st.sampled_from(["delete", "insert", "replace", "replace", "truncate", "garbage", "duplicate"]))
        i = draw(st.integers(0, max(len(parts) - 1, 0)))
        new = draw(st.one_of(TOKENS, GARBAGE, st.floats(allow_nan=True).map(repr)))
        if op == "delete" and parts:
            del parts[i]
        elif op == "insert":
            parts[i:i] = [new, " "]
        elif op == "replace" and parts:
            parts[i] = new if parts[i].strip() else parts[i]
        elif op == "truncate":
            parts = parts[:i]
        elif op == "garbage":
            parts.insert(i, draw(GARBAGE))
        elif op == "duplicate" and parts:
            parts[i:i] = parts[i:i + draw(st.integers(1, 40))]
    # with a line break the readers take it as text; without one (rarely) as a file name
    return "".join(parts) + ("\n" if draw(st.integers(0, 19)) else "")


def _read_or_input_error(reader, text, **kw):
    try:
        p = reader(text, **kw)
    except gf.InputError:
        return
    assert p.c_angles_deg[-1] == 360.0 and p.gamma_angles_deg[-1] == 180.0 and np.isfinite(p.luminous_flux_lm)


FUZZ = settings(max_examples=1500, deadline=None, suppress_health_check=[HealthCheck.too_slow])
pytestmark = pytest.mark.filterwarnings("error")  # an overflow warning is a bug too


@FUZZ
@given(text=mutated(IES_BASES))
def test_mutated_ies_files_raise_only_input_error(text):
    _read_or_input_error(read_ies, text, type_b_step_deg=5.0)


@FUZZ
@given(text=mutated(LDT_BASES))
def test_mutated_ldt_files_raise_only_input_error(text):
    _read_or_input_error(read_eulumdat, text)


_FOLDER = Path(tempfile.mkdtemp(prefix="greenflux-photometry-fuzz-"))


@settings(max_examples=200, deadline=None)
@given(text=st.one_of(mutated(IES_BASES), mutated(LDT_BASES)), raw=st.binary(max_size=64), as_bytes=st.booleans())
def test_mutated_files_of_either_format_read_by_content(text, raw, as_bytes):
    path = _FOLDER / "fuzz.ies"
    path.write_bytes(raw if as_bytes else text.encode("utf-8", "surrogatepass"))
    assert photometry_format(text) in ("IES", "EULUMDAT", None)
    _read_or_input_error(read_photometry, path)
