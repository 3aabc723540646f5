"""Photometric files: IES LM-63 and EULUMDAT readers, the IES writer, format detection and the
Photometry model they share. Every file is written by the tests from an analytic distribution."""

import numpy as np
import pytest

import greenflux as gf
from greenflux.core.light.eulumdat import read_eulumdat
from greenflux.core.light.ies import read_ies, write_ies
from greenflux.core.light.photometry import Photometry, PhotometryFileError, direction
from greenflux.core.light.photometry_files import photometry_format, read_photometry


# ---- file writers for the tests ------------------------------------------------------------------

def fmt(values):
    return [f"{x:.9g}" for x in np.ravel(values)]


def ies_text(v, h, cd, *, header="IESNA:LM-63-2002", label=("[TEST] T-1", "[MANUFAC] Acme"), tilt="NONE",
             tilt_numbers=(), lamps=1, lumens=1000.0, multiplier=1.0, ptype=1, units=2, opening=(0.1, 0.2, 0.0),
             ballast=1.0, field2=1.0, watts=12.5, per_line=7, sep=" "):
    """An LM-63 file; the numbers after TILT wrap every ``per_line`` numbers, across records."""
    numbers = fmt(tilt_numbers) + fmt([lamps, lumens, multiplier, len(v), len(h), ptype, units, *opening])
    numbers += fmt([ballast, field2, watts]) + fmt(v) + fmt(h) + fmt(cd)
    body = [sep.join(numbers[i:i + per_line]) for i in range(0, len(numbers), per_line)]
    head = ([header] if header else []) + list(label) + [f"TILT={tilt}"]
    return "\n".join(head + body) + "\n"


def ldt_text(isym, c, g, planes_cdklm, *, ityp=1, lamp_sets=((1, "LED", 2000.0, "4000K", "80", 20.0),),
             lorl=80.0, conversion=1.0, sizes_mm=(600, 300, 80, 500, 250, 10, 10, 10, 10)):
    """A EULUMDAT file: ``c`` all Mc C angles, ``planes_cdklm`` the stored planes' intensities."""
    dc = c[1] - c[0] if len(c) > 1 else 0
    lines = ["GreenFlux test lab", str(ityp), str(isym), str(len(c)), f"{dc:g}", str(len(g)), f"{g[1] - g[0]:g}",
             "R-42", "Test luminaire", "TL-1", "test.ldt", "2026-01-01 tester"]
    lines += [f"{x:g}" for x in sizes_mm] + ["100", f"{lorl:g}", f"{conversion:g}", "0", str(len(lamp_sets))]
    for field in range(6):
        lines += [str(s[field]) for s in lamp_sets]
    lines += ["0.5"] * 10 + fmt(c) + fmt(g) + fmt(planes_cdklm)
    return "\r\n".join(lines) + "\r\n"


def table(f, c, g):
    cc, gg = np.meshgrid(np.radians(c), np.radians(g), indexing="ij")
    return f(cc, gg)


V_FULL = np.arange(0.0, 180.1, 5.0)
C_FULL = np.arange(0.0, 360.1, 10.0)
DOWN = lambda g: np.clip(np.cos(g), 0.0, None) + 0.1 * np.sin(g) ** 2  # noqa: E731
SYMMETRIC = {  # horizontal angles of the file, and a distribution with that symmetry
    "rotational": ([0.0], lambda c, g: 100.0 * DOWN(g) + 0 * c),
    "quadrant": (np.arange(0.0, 90.1, 10.0), lambda c, g: 100.0 * (1 + 0.5 * np.cos(2 * c)) * DOWN(g)),
    "bilateral": (np.arange(0.0, 180.1, 10.0),
                  lambda c, g: 100.0 * (1 + 0.4 * np.cos(c) + 0.2 * np.cos(2 * c)) * DOWN(g)),
    "c90-c270": (np.arange(90.0, 270.1, 10.0),
                 lambda c, g: 100.0 * (1 + 0.4 * np.sin(c) + 0.2 * np.cos(2 * c)) * DOWN(g)),
}


# ---- the model -----------------------------------------------------------------------------------

def test_direction_convention():
    assert np.allclose(direction(0, 0), [0, 0, -1]) and np.allclose(direction(123, 180), [0, 0, 1])
    assert np.allclose(direction(0, 90), [1, 0, 0]) and np.allclose(direction(90, 90), [0, 1, 0])
    d = Photometry.direction(np.array([10.0, 200.0]), np.array([30.0, 120.0]))
    assert d.shape == (2, 3) and np.allclose(np.linalg.norm(d, axis=1), 1.0)


@pytest.mark.parametrize("step", [2.5, 5.0])
def test_zonal_flux_matches_analytic_flux(step):
    g = np.arange(0.0, 180.0 + step / 2, step)
    iso = Photometry.from_table([0.0], g, np.full((1, g.size), 50.0))
    assert iso.luminous_flux_lm == pytest.approx(4 * np.pi * 50.0, rel=1e-12)
    half = np.arange(0.0, 90.0 + step / 2, step)
    lambert = Photometry.from_table([0.0], half, 80.0 * np.cos(np.radians(half))[None, :])
    assert lambert.luminous_flux_lm == pytest.approx(np.pi * 80.0, rel=5e-3)
    c = np.arange(0.0, 360.0 + step / 2, 2 * step)
    asym = Photometry.from_table(c, g, table(lambda c, g: 10.0 * (1 + 0.5 * np.cos(c)) * (1 + np.cos(g)), c, g))
    assert asym.luminous_flux_lm == pytest.approx(4 * np.pi * 10.0, rel=5e-3)  # cos C and cos γ average out


def test_candela_is_bilinear_and_periodic_in_c():
    c, g = np.array([0.0, 90.0, 180.0, 270.0, 360.0]), np.array([0.0, 90.0, 180.0])
    cd = np.array([[0, 10, 0], [0, 20, 0], [0, 30, 0], [0, 40, 0], [0, 10, 0]], dtype=float)
    p = Photometry(c, g, cd)
    assert p.candela(45.0, 90.0) == pytest.approx(15.0) and p.candela(45.0, 45.0) == pytest.approx(7.5)
    assert np.allclose(p.candela([-30.0, 330.0, 690.0], 90.0), p.candela(330.0, 90.0))
    assert p.candela(315.0, 90.0) == pytest.approx(25.0)
    with pytest.raises(gf.InputError, match="within 0..180"):
        p.candela(0.0, 181.0)


@pytest.mark.parametrize("args, match", [
    (([0, 360], [0, 180], np.ones((2, 3))), "shape"),
    (([0, 200, 100, 360], [0, 180], np.ones((4, 2))), "ascending"),
    (([0, 360], [0, 180], [[1, -1], [1, -1]]), "finite and >= 0"),
    (([0, 360], [0, 180], [[1, np.nan], [1, np.nan]]), "finite and >= 0"),
    (([0, 100], [0, 180], np.ones((2, 2))), "0-90, 0-180"),
])
def test_from_table_validates(args, match):
    with pytest.raises(gf.InputError, match=match):
        Photometry.from_table(*args, name="preset")


# ---- IES LM-63 -----------------------------------------------------------------------------------

@pytest.mark.parametrize("symmetry", list(SYMMETRIC))
def test_ies_symmetry_expands_like_the_full_file(tmp_path, symmetry):
    h, f = SYMMETRIC[symmetry]
    part = read_ies(ies_text(V_FULL, h, table(f, h, V_FULL)))
    full = read_ies(ies_text(V_FULL, C_FULL, table(f, C_FULL, V_FULL)))
    assert np.array_equal(full.c_angles_deg, C_FULL) and part.c_angles_deg[-1] == 360.0
    on_full = part.candela(*np.meshgrid(C_FULL, V_FULL, indexing="ij"))
    assert np.allclose(on_full, full.candela_table, rtol=1e-8, atol=1e-9)
    assert part.luminous_flux_lm == pytest.approx(full.luminous_flux_lm, rel=1e-9)
    assert np.array_equal(part.measured.horizontal_angles_deg, h)


def test_ies_360_file_with_last_plane_below_360_closes_the_circle():
    h = np.arange(0.0, 350.1, 10.0)
    p = read_ies(ies_text(V_FULL, h, table(SYMMETRIC["c90-c270"][1], h, V_FULL)))
    assert p.c_angles_deg[-1] == 360.0 and np.array_equal(p.candela_table[-1], p.candela_table[0])


@pytest.mark.parametrize("v, lit", [(np.arange(0.0, 90.1, 2.5), "down"), (np.arange(90.0, 180.1, 2.5), "up"),
                                    (np.arange(0.0, 180.1, 2.5), "both")])
def test_ies_vertical_ranges_are_padded_with_zeros(v, lit):
    cd = 200.0 * np.abs(np.cos(np.radians(v)))[None, :]
    p = read_ies(ies_text(v, [0.0], cd))
    assert p.gamma_angles_deg[0] == 0.0 and p.gamma_angles_deg[-1] == 180.0
    assert set(v) <= set(p.gamma_angles_deg)  # the measured angles are kept
    outside = (p.gamma_angles_deg > v[-1]) | (p.gamma_angles_deg < v[0])
    assert np.all(p.candela_table[:, outside] == 0.0)
    expected = np.pi * 200.0 * (2 if lit == "both" else 1)
    assert p.luminous_flux_lm == pytest.approx(expected, rel=5e-3)


@pytest.mark.parametrize("header, year, applies_field2", [
    ("", 1986, True), ("IESNA91", 1991, True), ("IESNA:LM-63-1995", 1995, False),
    ("IESNA:LM-63-2002", 2002, False), ("IES:LM-63-2019", 2019, False)])
def test_ies_versions(header, year, applies_field2):
    label = ("Acme floodlight, free text in 1986",) if year == 1986 else ("[TEST] T-9", "[LUMINAIRE] Flood")
    cd = table(SYMMETRIC["rotational"][1], [0.0], V_FULL)
    p = read_ies(ies_text(V_FULL, [0.0], cd, header=header, label=label, field2=0.5, sep=", "))
    assert p.format == f"IES LM-63-{year}" and p.file_fields["version_year"] == year
    assert np.allclose(p.candela_table[0], cd[0] * (0.5 if applies_field2 else 1.0), rtol=1e-8)
    if year == 1986:
        assert p.keywords["LABEL"].startswith("Acme")
    else:
        assert p.keywords["TEST"] == "T-9" and p.name == "Flood"
    if year == 2019:
        assert p.file_fields["file_generation_type"] == 0.5


def test_ies_multipliers_units_and_stated_flux():
    cd = table(SYMMETRIC["rotational"][1], [0.0], V_FULL)
    p = read_ies(ies_text(V_FULL, [0.0], cd, lamps=2, lumens=1500.0, multiplier=2.0, ballast=0.9, units=1,
                          opening=(-1.0, -1.0, 0.0), watts=40.0))
    assert np.allclose(p.candela_table[0], cd[0] * 1.8, rtol=1e-8)
    assert p.stated_lamp_flux_lm == pytest.approx(2 * 1500.0 * 2.0) and p.stated_luminaire_flux_lm is None
    assert p.luminous_opening_m == pytest.approx((0.3048, 0.3048, 0.0)) and p.luminous_opening_shape == "circle"
    assert p.input_power_w == 40.0 and p.lamp_sets[0].number_of_lamps == 2
    absolute = read_ies(ies_text(V_FULL, [0.0], cd, lumens=-1))
    assert absolute.stated_lamp_flux_lm is None and absolute.file_fields["absolute_photometry"]


@pytest.mark.parametrize("opening, header, shape", [
    ((0, 0, 0), "IESNA:LM-63-2002", "point"), ((0.5, 0.3, 0.1), "IESNA:LM-63-2002", "rectangle with luminous sides"),
    ((-0.2, -0.2, -0.2), "IES:LM-63-2019", "sphere"), ((-0.2, -0.3, 0.0), "IESNA:LM-63-2002", "ellipse"),
    ((-0.2, -0.2, 0.4), "IESNA:LM-63-2002", "vertical cylinder"), ((-0.2, 0.0, 0.0), "IESNA:LM-63-1995", "circle"),
    ((-0.2, 0.0, -0.2), "IESNA:LM-63-1995", "sphere")])
def test_ies_luminous_opening_shapes(opening, header, shape):
    p = read_ies(ies_text(V_FULL, [0.0], np.ones((1, V_FULL.size)), header=header, opening=opening))
    assert p.luminous_opening_shape == shape and p.luminous_opening_m == pytest.approx(np.abs(opening))


TILT = (1, 4, 0, 30, 60, 90, 1.0, 0.9, 0.8, 0.5)


def test_ies_tilt_include_and_tilt_file(tmp_path):
    cd = np.full((1, V_FULL.size), 100.0)
    text = ies_text(V_FULL, [0.0], cd, tilt="INCLUDE", tilt_numbers=TILT)
    assert read_ies(text).candela_table[0, 0] == pytest.approx(100.0)
    tilted = read_ies(text, tilt_deg=45.0)
    assert tilted.candela_table[0, 0] == pytest.approx(85.0)
    assert tilted.file_fields["tilt"]["factor"] == pytest.approx(0.85)
    with pytest.raises(gf.InputError, match="outside the file's tilt table"):
        read_ies(text, tilt_deg=120.0)
    (tmp_path / "lamp.tlt").write_text("1 4\n0 30 60 90\n1.0 0.9 0.8 0.5\n")
    path = tmp_path / "lamp.ies"
    path.write_text(ies_text(V_FULL, [0.0], cd, tilt="lamp.tlt"))
    assert read_ies(path, tilt_deg=30.0).candela_table[0, 0] == pytest.approx(90.0)
    path.write_text(ies_text(V_FULL, [0.0], cd, tilt="gone.tlt"))
    with pytest.raises(PhotometryFileError, match=r"lamp.ies' line 4: expected the tilt file 'gone.tlt'"):
        read_ies(path)
    with pytest.raises(PhotometryFileError, match="read the IES file from its path"):
        read_ies(ies_text(V_FULL, [0.0], cd, tilt="lamp.tlt"))


def test_edge_of_a_half_range_file_stays_sharp():
    """A constant intensity over 0-90 only: the zero row 0.1° past 90 keeps the flux at 2π I0."""
    v = np.arange(0.0, 90.1, 5.0)
    p = read_ies(ies_text(v, [0.0], np.full((1, v.size), 40.0)))
    assert p.luminous_flux_lm == pytest.approx(2 * np.pi * 40.0, rel=1e-3)
    assert p.candela(0.0, 90.05) == pytest.approx(20.0) and p.candela(0.0, 90.1) == 0.0
    hv = np.arange(-90.0, 90.1, 10.0)
    b = read_ies(ies_text(hv, hv, np.full((hv.size, hv.size), 40.0), ptype=2), type_b_step_deg=1.0)
    assert b.luminous_flux_lm == pytest.approx(2 * np.pi * 40.0, rel=1e-3)


def type_b_file(h, v, f):
    return ies_text(v, h, table(f, h, v), ptype=2)


def test_ies_type_b_resamples_onto_c_gamma():
    hv = np.arange(-90.0, 90.1, 5.0)
    lambert = lambda h, v: 100.0 * np.cos(h) * np.cos(v)  # noqa: E731 -- cos γ = cos H cos V
    p = read_ies(type_b_file(hv, hv, lambert), type_b_step_deg=1.0)
    assert p.file_fields["photometric_type"] == "B" and p.measured.system == "B"
    assert np.array_equal(p.measured.horizontal_angles_deg, hv)
    c, g = np.meshgrid(p.c_angles_deg, p.gamma_angles_deg, indexing="ij")
    assert np.allclose(p.candela_table, 100.0 * np.clip(np.cos(np.radians(g)), 0, None), atol=0.6)
    assert p.luminous_flux_lm == pytest.approx(np.pi * 100.0, rel=5e-3)
    half = read_ies(type_b_file(np.arange(0.0, 90.1, 5.0), hv, lambert), type_b_step_deg=1.0)
    assert np.allclose(half.candela_table, p.candela_table, atol=1e-9)
    # H grows clockwise seen from above (towards -y); V grows towards +x (photometric horizontal)
    leaning = read_ies(type_b_file(hv, hv, lambda h, v: 100.0 * (1 + 0.5 * np.sin(h)) * (1 + 0.5 * np.sin(v))))
    assert leaning.candela(270.0, 30.0) == pytest.approx(125.0, rel=1e-3)
    assert leaning.candela(0.0, 30.0) == pytest.approx(125.0, rel=1e-3)
    assert leaning.candela(90.0, 30.0) == pytest.approx(75.0, rel=1e-3)


def test_ies_type_a_is_refused_clearly():
    with pytest.raises(PhotometryFileError, match="line 5: photometric type A"):
        read_ies(ies_text(V_FULL, [0.0], np.ones((1, V_FULL.size)), ptype=3, per_line=10))


def test_write_ies_round_trip(tmp_path):
    h = np.arange(0.0, 360.1, 15.0)
    g = np.arange(0.0, 180.1, 2.5)
    f = lambda c, g: 1234.56789 * (1 + 0.3 * np.cos(c) + 0.2 * np.sin(3 * c)) * DOWN(g)  # noqa: E731
    p = Photometry.from_table(h, g, table(f, h, g), name="round trip", stated_lamp_flux_lm=5000.0,
                              keywords={"TEST": "RT-1", "LAMP": "LED\nsecond line"}, input_power_w=35.0,
                              luminous_opening_m=(0.3, 0.3, 0.0), luminous_opening_shape="circle")
    path = tmp_path / "out.ies"
    write_ies(path, p, keywords={"MANUFAC": "GreenFlux"})
    back = read_ies(path)
    assert back.format == "IES LM-63-2002" and back.name == "round trip"
    assert np.array_equal(back.c_angles_deg, p.c_angles_deg) and np.array_equal(back.gamma_angles_deg, g)
    assert np.allclose(back.candela_table, p.candela_table, rtol=1e-9, atol=0)
    assert back.luminous_flux_lm == pytest.approx(p.luminous_flux_lm, rel=1e-9)
    assert back.keywords["LAMP"] == "LED\nsecond line" and back.keywords["MANUFAC"] == "GreenFlux"
    assert back.stated_lamp_flux_lm == pytest.approx(5000.0) and back.input_power_w == 35.0
    assert back.luminous_opening_shape == "circle" and back.luminous_opening_m == pytest.approx((0.3, 0.3, 0.0))
    with pytest.raises(gf.InputError, match="keyword"):
        write_ies(path, p, keywords={"bad key": "x"})


# ---- EULUMDAT ------------------------------------------------------------------------------------

C_LDT = np.arange(0.0, 360.0, 15.0)  # Mc = 24
G_LDT = np.arange(0.0, 180.1, 5.0)
LDT_F = {  # distribution (cd/klm) with each Isym's symmetry
    0: lambda c, g: 200.0 * (1 + 0.4 * np.cos(c) + 0.3 * np.sin(c)) * DOWN(g),
    1: lambda c, g: 200.0 * DOWN(g) + 0 * c,
    2: SYMMETRIC["bilateral"][1], 3: SYMMETRIC["c90-c270"][1], 4: SYMMETRIC["quadrant"][1]}
STORED = {0: list(range(24)), 1: [0], 2: list(range(13)), 3: list(range(18, 24)) + list(range(7)),
          4: list(range(7))}


@pytest.mark.parametrize("isym", [0, 1, 2, 3, 4])
def test_ldt_symmetries_expand_like_the_full_file(isym):
    f, stored = LDT_F[isym], C_LDT[STORED[isym]]
    p = read_eulumdat(ldt_text(isym, C_LDT, G_LDT, table(f, stored, G_LDT)))
    full = read_eulumdat(ldt_text(0, C_LDT, G_LDT, table(f, C_LDT, G_LDT)))
    assert p.file_fields["symmetry_indicator"] == isym and p.format == "EULUMDAT"
    assert np.array_equal(p.measured.horizontal_angles_deg, stored)
    c, g = np.meshgrid(np.append(C_LDT, 360.0), G_LDT, indexing="ij")
    assert np.allclose(p.candela(c, g), full.candela_table, rtol=1e-8, atol=1e-9)
    assert np.allclose(full.candela_table[:-1], table(f, C_LDT, G_LDT) * 2.0, rtol=1e-8)  # × 2000 lm / 1000


def test_ldt_flux_is_the_stated_lamp_flux_times_lorl():
    g = np.arange(0.0, 90.1, 2.5)
    lorl = np.pi * 250.0 / 1000.0 * 100.0  # 250 cd/klm × cos γ emits π·250 lm per klm of lamp flux
    text = ldt_text(1, [0.0], g, 250.0 * np.cos(np.radians(g)), lorl=round(lorl, 2),
                    sizes_mm=(600, 0, 80, 450, 0, 0, 0, 0, 0))
    p = read_eulumdat(text)
    assert p.stated_lamp_flux_lm == 2000.0
    assert p.stated_luminaire_flux_lm == pytest.approx(2000.0 * round(lorl, 2) / 100.0)
    assert p.luminous_flux_lm == pytest.approx(p.stated_luminaire_flux_lm, rel=5e-3)
    assert p.luminaire_size_m == pytest.approx((0.6, 0.6, 0.08)) and p.luminous_opening_shape == "circle"
    assert p.luminous_opening_m == pytest.approx((0.45, 0.45, 0.0))


def test_ldt_lamp_sets_and_absolute_photometry():
    sets = ((2, "T5 28W", 5200.0, "840", "1B", 62.0), (1, "T5 54W", 4450.0, "830", "1B", 60.0))
    cd = table(LDT_F[1], [0.0], G_LDT)
    p = read_eulumdat(ldt_text(1, C_LDT, G_LDT, cd, lamp_sets=sets, conversion=1.5))
    assert [s.lamp_type for s in p.lamp_sets] == ["T5 28W", "T5 54W"] and p.lamp_sets[1].total_flux_lm == 4450.0
    assert p.lamp_sets[0].number_of_lamps == 2 and p.input_power_w == 62.0 and p.keywords["LAMP"] == "T5 28W"
    assert np.allclose(p.candela_table[0], cd[0] * 5.2 * 1.5, rtol=1e-8)  # first set's flux, conversion factor
    absolute = read_eulumdat(ldt_text(1, C_LDT, G_LDT, cd, lamp_sets=((-1, "LED", 3100.0, "3000K", "90", 25.0),),
                                      lorl=100.0))
    assert absolute.stated_lamp_flux_lm is None and absolute.stated_luminaire_flux_lm == pytest.approx(3100.0)
    assert absolute.file_fields["absolute_photometry"] and np.allclose(absolute.candela_table[0], cd[0] * 3.1)


# ---- format detection ----------------------------------------------------------------------------

def test_format_comes_from_the_content_not_the_extension(tmp_path):
    ies = tmp_path / "really_ies.ldt"
    ies.write_text(ies_text(V_FULL, [0.0], np.ones((1, V_FULL.size)), header=""))  # 1986: no version line
    ldt = tmp_path / "really_ldt.ies"
    ldt.write_text(ldt_text(1, C_LDT, G_LDT, table(LDT_F[1], [0.0], G_LDT)))
    assert photometry_format(ies.read_text()) == "IES" and read_photometry(ies).format == "IES LM-63-1986"
    assert photometry_format(ldt.read_text()) == "EULUMDAT" and read_photometry(ldt).format == "EULUMDAT"
    assert read_photometry(ldt).source_path == str(ldt)
    other = tmp_path / "notes.ies"
    other.write_text("just some notes\nabout a lamp\n")
    with pytest.raises(PhotometryFileError, match="notes.ies.*not a photometric file.*found first line 'just some"):
        read_photometry(other)
    with pytest.raises(gf.InputError, match="nope.ldt.*does not exist"):
        read_photometry(tmp_path / "nope.ldt")


# ---- error messages: file, line, expected and found ---------------------------------------------

def ies_lines(**kw):
    return ies_text(np.arange(0.0, 90.1, 2.5), np.arange(0.0, 90.1, 22.5), np.ones((5, 37)), per_line=10,
                    **kw).splitlines()


IES_ERRORS = [  # (edit of the lines of a valid file, message); the file: 3 label lines + TILT, 10 a line
    (lambda ls: ls[:4] + ["1 1000 1 37 5 1 2 0 0 0", "1 1 10"] + [" ".join(["5"] * 36)],
     r"line 7: expected 37 vertical angles, found 36 numbers before end of file"),
    (lambda ls: ls[:-1] + [ls[-1].replace("1", "abc", 1)],
     r"line 28: expected a number \(candela values .*176 of 185\), found 'abc'"),
    (lambda ls: ls[:-1] + [ls[-1].replace("1", "-5", 1)],
     r"line 28: expected candela values >= 0, found -5 \(horizontal angle 90, vertical angle 67.5\)"),
    (lambda ls: ls[:5] + [ls[5].replace(" 5 ", " 1 ", 1)] + ls[6:], r"line 6: expected ascending vertical angles, "
                                                                   "found 1 after 2.5"),
    (lambda ls: ls[:4] + [ls[4].replace("1 1000", "0 1000", 1)] + ls[5:],
     r"line 5: expected number of lamps >= 1, found 0"),
    (lambda ls: ls[:4] + [ls[4].replace("1 2 0.1", "1 3 0.1", 1)] + ls[5:], r"line 5: expected units type 1 \(feet\)"),
    (lambda ls: ls[:3] + ls[4:], r"line 27: expected a 'TILT=' line after the label lines, found end of file"),
    (lambda ls: ["IESNA:LM-63-2077"] + ls[1:], r"line 1: expected a version line"),
    (lambda ls: ls + ["7"], r"line 29: expected end of file after the 185 candela values, found '7'"),
    (lambda ls: ls[:-1] + [ls[-1].replace("1", "NaN", 1)], r"line 28: expected a number .*found 'NaN'"),
    (lambda ls: ls[:-1] + [ls[-1].replace("1", "1e999", 1)], r"line 28: expected a finite number .*found '1e999'"),
]


@pytest.mark.parametrize("edit, match", IES_ERRORS)
def test_malformed_ies_names_file_line_expected_and_found(tmp_path, edit, match):
    path = tmp_path / "lamp.ies"
    path.write_text("\n".join(edit(ies_lines())) + "\n")
    with pytest.raises(PhotometryFileError, match=r"lamp\.ies' " + match) as info:
        read_photometry(path)
    assert info.value.line is not None


def test_ies_horizontal_range_error():
    h = np.array([0.0, 22.5, 45.0])  # 0-45 is no LM-63 symmetry
    with pytest.raises(PhotometryFileError, match=r"IES text line 10: expected horizontal angles 0 \(one angle\), "
                                                  r"0-90, 0-180, 0-360 or 90-270, found 3 angle\(s\) from 0 to 45"):
        read_ies(ies_text(V_FULL, h, np.ones((3, V_FULL.size)), per_line=10))


def ldt_lines(isym=2, **kw):
    stored = C_LDT[STORED[isym]]
    return ldt_text(isym, C_LDT, G_LDT, table(LDT_F[isym], stored, G_LDT), **kw).splitlines()


LDT_ERRORS = [
    (lambda ls: ls[:2] + ["5"] + ls[3:], r"line 3: expected symmetry indicator Isym 0, 1, 2, 3 or 4, found 5"),
    (lambda ls: ls[:-40], r"line \d+: expected 481 intensities in cd/klm \(13 C planes × 37 γ angles\), one a line, "
                          r"found 441 lines before end of file"),
    (lambda ls: ls[:26] + ["0"] + ls[27:], r"line 27: expected number of lamps \(set 1\) other than 0, found 0"),
    (lambda ls: ls[:54] + ["172.5"] + ls[55:], r"line 55: expected C angle 180 \(C plane 13 of 24\) for symmetry "
                                               r"indicator 2, found 172.5"),
    (lambda ls: ls[:22] + ["0"] + ls[23:], r"line 23: expected light output ratio LORL \(%\) within 0 \(excluded\)"),
    (lambda ls: ls[:119] + ["12,5"] + ls[120:], r"line 120: expected a number \(intensities .*found '12,5'"),
    (lambda ls: ls + ["1"], r"line \d+: expected end of file after the intensities, found '1'"),
    (lambda ls: ls[:149] + ["-3"] + ls[150:], r"line 150: expected intensities >= 0 cd/klm, found -3"),
]


@pytest.mark.parametrize("edit, match", LDT_ERRORS)
def test_malformed_ldt_names_file_line_expected_and_found(tmp_path, edit, match):
    path = tmp_path / "lamp.ldt"
    path.write_text("\n".join(edit(ldt_lines())) + "\n")
    with pytest.raises(PhotometryFileError, match=r"lamp\.ldt' " + match):
        read_photometry(path)


def test_ldt_isym_3_needs_mc_divisible_by_4(tmp_path):
    c = np.arange(0.0, 360.0, 12.0)  # Mc = 30
    with pytest.raises(PhotometryFileError, match="line 4: expected a number of C planes Mc divisible by 4"):
        read_eulumdat(ldt_text(3, c, G_LDT, np.ones((16, G_LDT.size))))
