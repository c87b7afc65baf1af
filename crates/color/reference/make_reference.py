"""Reference values for the infographe-color tests, computed with colour-science.

Run from the repository root (needs `pip install colour-science scipy`, tested with
colour-science 0.4.7, numpy 2.4, scipy):

    python3 crates/color/reference/make_reference.py

It writes two files:

- `crates/color/reference/reference.csv`: the test fixture (embedded with `include_str!`);
  one record per line, `tag,fields...`, floats printed with `repr` (shortest round-trip).
- `crates/color/data/machado2009_cvd.csv`: the Machado, Oliveira & Fernandes (2009)
  pre-computed CVD matrices, exported from colour-science's transcription of the paper's
  tables (`colour.blindness.CVD_MATRICES_MACHADO2010`). The crate embeds it at build time.

Every choice that changes the numbers is explicit here (integration method, interpolation,
matrices) so that the Rust side can be asked to reproduce exactly the same computation.
"""

import pathlib
import warnings

import numpy as np

warnings.filterwarnings("ignore")

import colour  # noqa: E402
from colour import SpectralShape  # noqa: E402
from colour.blindness import CVD_MATRICES_MACHADO2010  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
SHAPE = SpectralShape(360, 830, 1)
CMFS = {
    "cie1931": colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"],
    "cie1964": colour.MSDS_CMFS["CIE 1964 10 Degree Standard Observer"],
}
ILLUMINANTS = {"d65": colour.SDS_ILLUMINANTS["D65"], "a": colour.SDS_ILLUMINANTS["A"]}
# The sRGB white used by colour-science (and IEC 61966-2-1): D65 rounded to 4 decimals.
D65_XY = np.array([0.3127, 0.3290])
A_XY = colour.CCS_ILLUMINANTS["CIE 1931 2 Degree Standard Observer"]["A"]

lines = []


def emit(tag, *fields):
    """One fixture record; floats in shortest round-trip form."""
    out = [tag]
    for f in fields:
        if isinstance(f, (float, np.floating)):
            out.append(repr(float(f)))
        else:
            out.append(str(f))
    lines.append(",".join(out))


# Illuminants resampled to the 1 nm grid the way colour-science aligns them (its CIE
# illuminants carry a linear interpolator and constant extrapolation), every 3 nm.
for name, sd in ILLUMINANTS.items():
    aligned = sd.copy().align(SHAPE)
    for wl in range(360, 831, 3):
        emit("illuminant_1nm", name, wl, aligned[wl])

# White points: XYZ of a perfect reflector under each illuminant (Y = 100), integration on
# the 1 nm grid (colour's "Integration" method with the illuminant aligned as above).
ones = colour.sd_ones(SHAPE)
for obs, cmfs in CMFS.items():
    for name, sd in ILLUMINANTS.items():
        xyz = colour.sd_to_XYZ(ones, cmfs, sd.copy().align(SHAPE), method="Integration")
        emit("white_xyz", obs, name, *xyz)

# Blackbodies: relative XYZ (Y normalised by the equal-energy k = 100 / sum(y_bar)) from
# colour's own sd_to_XYZ, and the absolute integral sum(B(l) * x_bar(l)) * 1 nm of the
# spectral radiance in W sr^-1 m^-2 nm^-1.
for t in list(range(1000, 25001, 1000)) + [1500, 2856, 6504]:
    bb = colour.sd_blackbody(t, SHAPE)
    cmfs = CMFS["cie1931"]
    rel = colour.sd_to_XYZ(bb, cmfs, method="Integration")
    absolute = bb.values @ cmfs.values
    emit("blackbody", t, *rel, *absolute, bb[555])

# Spectral locus every 5 nm for both observers.
for obs, cmfs in CMFS.items():
    for wl in range(360, 831, 5):
        xy = colour.XYZ_to_xy(cmfs[wl])
        emit("locus", obs, wl, *xy)


# Dominant wavelength and excitation purity. colour-science snaps the wavelength to the
# nearest 1 nm sample of the locus; the exact value is recovered here by locating the
# intersection point `xy_wl` it returns on the 1 nm polyline and interpolating linearly.
cmfs = CMFS["cie1931"]
xy_s = colour.XYZ_to_xy(cmfs.values)
wls = cmfs.wavelengths


def exact_wavelength(xy_wl):
    best = None
    for i in range(len(xy_s) - 1):
        p, q = xy_s[i], xy_s[i + 1]
        d = q - p
        u = np.clip(np.dot(xy_wl - p, d) / np.dot(d, d), 0.0, 1.0)
        dist = np.linalg.norm(p + u * d - xy_wl)
        if best is None or dist < best[0] - 1e-15:
            best = (dist, wls[i] + u * (wls[i + 1] - wls[i]))
    return best[1], best[0]


def inside_locus(xy):
    # Even-odd rule against the closed horseshoe (locus + line of purples).
    poly = np.vstack([xy_s, xy_s[:1]])
    x, y = xy
    inside = False
    for i in range(len(poly) - 1):
        (x1, y1), (x2, y2) = poly[i], poly[i + 1]
        if (y1 > y) != (y2 > y):
            xc = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
            if xc > x:
                inside = not inside
    return inside


rng = np.random.default_rng(3355)
spectral, purple = [], []
while len(spectral) < 35 or len(purple) < 15:
    xy = np.array([rng.uniform(0.0, 0.75), rng.uniform(0.0, 0.85)])
    if not inside_locus(xy) or np.linalg.norm(xy - D65_XY) < 0.02:
        continue
    wl, xy_wl, xy_cwl = colour.dominant_wavelength(xy, D65_XY, cmfs)
    wl = float(wl)
    # Beyond ~699 nm the CIE 1931 locus jitters by ~1e-7 in xy (the tabulated CMFs are
    # proportional there): no chromaticity determines a wavelength in that tail, so the
    # reference set stays below 695 nm.
    if wl > 0 and wl < 695 and len(spectral) < 35:
        spectral.append((xy, wl, xy_wl, xy_cwl))
    elif wl < 0 and len(purple) < 15:
        purple.append((xy, wl, xy_wl, xy_cwl))
for xy, wl, xy_wl, xy_cwl in spectral + purple:
    purity = colour.excitation_purity(xy, D65_XY, cmfs)
    # For purples the wavelength is the complementary one, found at xy_cwl on the locus.
    exact, dist = exact_wavelength(xy_cwl if wl < 0 else xy_wl)
    assert dist < 1e-12, dist
    emit("dominant", *xy, wl, exact, *xy_wl, *xy_cwl, purity)

# Complementary wavelengths of spectral colours (colour returns -wl when the complementary
# direction hits the line of purples).
for wl0 in range(400, 700, 10):
    xy = xy_s[int(wl0 - 360)]
    wl, xy_wl, xy_cwl = colour.complementary_wavelength(xy, D65_XY, cmfs)
    exact = exact_wavelength(xy_wl)[0] if wl > 0 else float("nan")
    emit("complementary", wl0, float(wl), exact, *xy_wl)

# sRGB <-> XYZ <-> Lab / Oklab for 100 random encoded sRGB colours, with the matrices
# derived from the primaries and white point (colour's default sRGB uses the rounded
# published matrices; derived ones are what this crate computes).
srgb = colour.RGB_COLOURSPACES["sRGB"].copy()
srgb.use_derived_transformation_matrices(True)
emit("matrix", "srgb_to_xyz", *np.ravel(srgb.matrix_RGB_to_XYZ))
emit("matrix", "xyz_to_srgb", *np.ravel(srgb.matrix_XYZ_to_RGB))
emit("matrix", "bradford_d65_to_a",
     *np.ravel(colour.adaptation.matrix_chromatic_adaptation_VonKries(
         colour.xy_to_XYZ(D65_XY), colour.xy_to_XYZ(A_XY), transform="Bradford")))
white = colour.xy_to_XYZ(D65_XY)
for _ in range(100):
    rgb = rng.uniform(0.0, 1.0, 3)
    linear = colour.cctf_decoding(rgb, function="sRGB")
    xyz = colour.RGB_to_XYZ(rgb, srgb, illuminant=D65_XY, apply_cctf_decoding=True)
    lab = colour.XYZ_to_Lab(xyz, D65_XY)
    oklab = colour.XYZ_to_Oklab(xyz)
    adapted = colour.chromatic_adaptation(xyz, white, colour.xy_to_XYZ(A_XY),
                                          method="Von Kries", transform="Bradford")
    emit("srgb", *rgb, *linear, *xyz, *lab, *oklab, *adapted)

# Wright & Guild RGB CMFs -> CIE 1931 XYZ CMFs (CIE 1931 chromaticity transformation).
for wl in range(380, 781, 5):
    emit("wright_guild_xyz", wl,
         *colour.colorimetry.RGB_2_degree_cmfs_to_XYZ_2_degree_cmfs(wl))

# Machado (2009) matrices at severities between the tabulated ones.
for deficiency in ["Protanomaly", "Deuteranomaly", "Tritanomaly"]:
    for severity in [0.0, 0.35, 0.5, 0.73, 1.0]:
        m = colour.matrix_cvd_Machado2009(deficiency, severity)
        emit("machado", deficiency.lower(), severity, *np.ravel(m))

header = [
    "# infographe-color reference values, made by crates/color/reference/make_reference.py",
    f"# colour-science {colour.__version__}, numpy {np.__version__}; see the script for "
    "what each tag holds.",
]
(HERE / "reference.csv").write_text("\n".join(header + lines) + "\n")

machado = [
    "# Machado, Oliveira & Fernandes (2009), 'A Physiologically-based Model for Simulation "
    "of Color Vision Deficiency', IEEE TVCG 15(6):1291-1298, pre-computed matrices "
    "(linear RGB), severity 0.0-1.0 step 0.1.",
    "# Exported by crates/color/reference/make_reference.py from colour-science "
    f"{colour.__version__} (colour.blindness.CVD_MATRICES_MACHADO2010, a transcription of "
    "the paper's tables). Parsed into Rust tables by build.rs.",
    "deficiency,severity,m00,m01,m02,m10,m11,m12,m20,m21,m22",
]
for deficiency, table in CVD_MATRICES_MACHADO2010.items():
    for severity in sorted(table):
        m = np.ravel(table[severity])
        machado.append(",".join([deficiency.lower(), repr(float(severity))]
                                + [repr(float(v) + 0.0) for v in m]))
(HERE.parent / "data" / "machado2009_cvd.csv").write_text("\n".join(machado) + "\n")
