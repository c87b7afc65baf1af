"""Dominant wavelength / purity references for both observers on the convex-hull horseshoe,
and resampling references (Sprague vs linear) for coarse reflectance data.

Run from the repository root (colour-science 0.4.7, numpy 2.x):

    python3 crates/color/reference/make_horseshoe_reference.py

writes `crates/color/reference/horseshoe.csv` (embedded by the tests with include_str!).

Records (floats in repr form):

- `hull,observer,wx,wy,x,y,kind,wl,bx,by,lx,ly,purity,cs_agrees,cs_wl,cs_purity`:
  the exit of the ray white -> (x, y) through the horseshoe made of the observer's 1 nm
  locus from 360 nm up to the sample of maximum x, closed by the straight purple line back to
  360 nm (the convex hull's edge: the CIE 1964 locus folds back after 701 nm). Computed here
  by an independent numpy implementation on colour-science's CMFs. kind is D (dominant) or
  C (complementary, the wavelength then being where the opposite ray meets the locus);
  (bx, by) the boundary point, (lx, ly) the locus point, purity = |xy - w| / |b - w|.
  cs_agrees is 1 when colour-science's own `dominant_wavelength` finds the same boundary
  point (within 1e-9) and kind; it closes the locus at 830 nm, so it disagrees on CIE 1964
  purples near the red end and whenever its two crossings (830-nm purple line and the
  folded tail) are mixed. cs_wl (snapped, negative for complementary) and cs_purity are
  colour-science's values, for the record.
- `sprague,wl,value_linear,value_sprague`: a 10 nm reflectance resampled to 1 nm by
  colour-science's LinearInterpolator and SpragueInterpolator (360-830 nm, the data span
  400-700 nm extrapolated constant as colour-science does).
- `refl_xyz,method,scale,X,Y,Z`: colour.sd_to_XYZ of that reflectance under D65 (CIE 1931)
  after aligning it to 360-830 nm / 1 nm with the given interpolator; `scale` 100 is
  colour-science's default normalisation (Y of the perfect white reflector = 100), 1 is
  the same divided by 100.
"""

import pathlib
import warnings

import numpy as np

warnings.filterwarnings("ignore")
import colour  # noqa: E402

HERE = pathlib.Path(__file__).resolve().parent
CMFS = {
    "cie1931": colour.MSDS_CMFS["CIE 1931 2 Degree Standard Observer"],
    "cie1964": colour.MSDS_CMFS["CIE 1964 10 Degree Standard Observer"],
}
WHITES = {
    "cie1931": {"d65": np.array([0.3127, 0.3290]), "e": np.array([1 / 3, 1 / 3])},
    "cie1964": {
        "d65": np.array(colour.CCS_ILLUMINANTS["CIE 1964 10 Degree Standard Observer"]["D65"]),
        "e": np.array([1 / 3, 1 / 3]),
    },
}
lines = []


def emit(*fields):
    lines.append(",".join(repr(float(f)) if isinstance(f, (float, np.floating)) else str(f) for f in fields))


def cross(a, b):
    return a[0] * b[1] - a[1] * b[0]


class Horseshoe:
    def __init__(self, cmfs):
        xy = colour.XYZ_to_xy(cmfs.values)
        end = int(np.argmax(xy[:, 0]))
        self.xy = xy[: end + 1]
        self.wl = cmfs.wavelengths[: end + 1]

    def exit(self, w, d):
        n = len(self.xy)
        hits = []
        for i in range(n):
            a, b = self.xy[i], self.xy[(i + 1) % n]
            e = b - a
            den = cross(d, e)
            if den == 0:
                continue
            aw = a - w
            t = cross(aw, e) / den
            u = cross(aw, d) / den
            if t > 0 and 0 <= u <= 1:
                wl = self.wl[i] + u * (self.wl[i + 1] - self.wl[i]) if i + 1 < n else None
                hits.append((t, wl, a + u * e))
        tmin = min(h[0] for h in hits)
        near = [h for h in hits if h[0] <= tmin * (1 + 1e-6)]
        loc = [h for h in near if h[1] is not None]
        return min(loc, key=lambda h: h[1]) if loc else near[0]

    def contains(self, p):
        poly = np.vstack([self.xy, self.xy[:1]])
        inside = False
        for i in range(len(poly) - 1):
            (x1, y1), (x2, y2) = poly[i], poly[i + 1]
            if (y1 > p[1]) != (y2 > p[1]):
                if x1 + (p[1] - y1) * (x2 - x1) / (y2 - y1) > p[0]:
                    inside = not inside
        return inside

    def dominant(self, p, w):
        d = p - w
        t, wl, b = self.exit(w, d)
        if wl is not None:
            return "D", wl, b, b
        _, wl, lp = self.exit(w, -d)
        assert wl is not None
        return "C", wl, b, lp


rng = np.random.default_rng(1964)
for obs, cmfs in CMFS.items():
    hs = Horseshoe(cmfs)
    for wname, w in WHITES[obs].items():
        cases = []
        # Random chromaticities inside the hull.
        while len(cases) < 20:
            p = np.array([rng.uniform(0, 0.75), rng.uniform(0, 0.85)])
            if hs.contains(p) and np.linalg.norm(p - w) > 0.02:
                cases.append(p)
        # Purples: points between the white and the purple line.
        for f in [0.1, 0.3, 0.5, 0.7, 0.9, 0.97]:
            q = hs.xy[0] + f * (hs.xy[-1] - hs.xy[0])
            for s in [0.5, 0.95]:
                cases.append(w + s * (q - w))
        # The red end: half-way to the locus at 696-701 nm, and mixtures of 701 nm with a
        # little 400 nm light (the review's case: 0.01).
        for lam in [696, 698, 700, 701]:
            cases.append(w + 0.5 * (colour.XYZ_to_xy(cmfs[lam]) - w))
        for k in [0.003, 0.01, 0.03]:
            cases.append(colour.XYZ_to_xy(cmfs[701] + k * cmfs[400]))
        for p in cases:
            kind, wl, b, lp = hs.dominant(p, w)
            purity = np.linalg.norm(p - w) / np.linalg.norm(b - w)
            cs_wl, cs_b, cs_c = colour.dominant_wavelength(p, w, cmfs)
            cs_p = colour.excitation_purity(p, w, cmfs)
            cs_kind = "C" if cs_wl < 0 else "D"
            agrees = int(cs_kind == kind and np.linalg.norm(cs_b - b) < 1e-9)
            emit("hull", obs, *w, *p, kind, wl, *b, *lp, purity, agrees, float(cs_wl), float(cs_p))

# Coarse (10 nm) reflectance: a smooth two-bump curve sampled 400-700 nm.
wl10 = np.arange(400, 701, 10)
refl = 0.2 + 0.5 * np.exp(-0.5 * ((wl10 - 620) / 40) ** 2) + 0.2 * np.exp(-0.5 * ((wl10 - 460) / 25) ** 2)
sd = colour.SpectralDistribution(dict(zip(wl10, refl)), name="coarse")
shape = colour.SpectralShape(360, 830, 1)
aligned = {}
for method, interp in [("linear", colour.LinearInterpolator), ("sprague", colour.SpragueInterpolator)]:
    a = sd.copy()
    a.interpolator = interp
    a = a.align(shape, extrapolator_kwargs={"method": "Constant", "left": None, "right": None})
    aligned[method] = a
for i, lam in enumerate(range(360, 831)):
    emit("sprague", lam, aligned["linear"].values[i], aligned["sprague"].values[i])
for lam, v in zip(wl10, refl):
    emit("coarse", lam, v)
d65 = colour.SDS_ILLUMINANTS["D65"].copy().align(shape)
cmfs = CMFS["cie1931"]
for method, a in aligned.items():
    xyz = colour.sd_to_XYZ(a, cmfs, d65, method="Integration", shape=shape)
    emit("refl_xyz", method, 100, *xyz)
    emit("refl_xyz", method, 1, *(xyz / 100))
# colour-science's own default path for the raw 10 nm data (it interpolates the data to the
# CMF shape with its default interpolator: Sprague for uniform data).
xyz = colour.sd_to_XYZ(sd, cmfs, d65)
emit("refl_xyz", "default", 100, *xyz)

header = [
    "# infographe-color horseshoe and resampling references, made by "
    "crates/color/reference/make_horseshoe_reference.py",
    f"# colour-science {colour.__version__}, numpy {np.__version__}",
]
(HERE / "horseshoe.csv").write_text("\n".join(header + lines) + "\n")
