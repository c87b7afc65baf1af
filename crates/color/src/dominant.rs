//! Dominant and complementary wavelength and excitation purity (CIE 015:2004 §9.1): the
//! ray from the white point through a chromaticity leaves the horseshoe either through the
//! spectral locus (dominant wavelength) or through the line of purples (then the colour
//! is given by its complementary wavelength, flagged as such).
//!
//! The locus is the 1 nm polyline of the observer's chromaticities up to the wavelength of
//! maximum x, closed by the straight purple line back to 360 nm ([`Observer::horseshoe`]:
//! the purple line is the convex hull's edge; the CIE 1964 locus folds back after 701 nm, so
//! closing at 830 nm, as colour-science does, puts real mixtures outside). Wavelengths are
//! interpolated linearly along the segment hit,
//! so results are not snapped to whole nanometres (colour-science snaps to the nearest
//! sample). Beyond ~699 nm the CIE 1931 locus folds back and forth by ~1e-7 in xy (the
//! CMFs are nearly proportional there), so no chromaticity determines a wavelength in that
//! tail: among crossings that close, the shortest wavelength is returned.

use crate::{Chromaticity, ColorError, Observer};

/// Whether a result is a dominant wavelength or a complementary one (purple side).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum WavelengthKind {
    /// The ray white → colour meets the spectral locus at the wavelength.
    Dominant,
    /// The ray meets the line of purples; the wavelength is the complementary one (the
    /// locus point on the opposite side of the white).
    Complementary,
}

/// The result of [`dominant_wavelength`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DominantWavelength {
    /// Wavelength in nm (complementary when `kind` says so).
    pub wavelength_nm: f64,
    /// Dominant or complementary.
    pub kind: WavelengthKind,
    /// Where the ray white → colour leaves the horseshoe (on the locus, or on the line of
    /// purples).
    pub boundary: Chromaticity,
    /// The point of the spectral locus at `wavelength_nm`.
    pub locus_point: Chromaticity,
    /// Excitation purity `|colour − white| / |boundary − white|`: 0 at the white, 1 on the
    /// boundary, > 1 for chromaticities outside the horseshoe (not physically realisable;
    /// returned rather than refused so that gamut studies can see how far out they are).
    pub excitation_purity: f64,
}

/// Where a ray from the white point leaves the closed horseshoe.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Exit {
    Locus {
        wavelength_nm: f64,
        point: Chromaticity,
    },
    Purple {
        point: Chromaticity,
    },
}

fn cross(ax: f64, ay: f64, bx: f64, by: f64) -> f64 {
    ax * by - ay * bx
}

/// The exit of the ray `white + t·d`, t > 0, through the closed locus polygon.
fn exit(observer: Observer, white: Chromaticity, dx: f64, dy: f64) -> Option<Exit> {
    let locus = observer.horseshoe();
    let n = locus.len();
    // (t, wavelength or NaN for the purple line, point)
    let mut hits: Vec<(f64, f64, Chromaticity)> = Vec::new();
    for i in 0..n {
        let (wa, a) = locus[i];
        let (wb, b) = locus[(i + 1) % n];
        let (ex, ey) = (b.x - a.x, b.y - a.y);
        let denom = cross(dx, dy, ex, ey);
        if denom == 0.0 {
            continue;
        }
        let (ax, ay) = (a.x - white.x, a.y - white.y);
        let t = cross(ax, ay, ex, ey) / denom;
        let u = cross(ax, ay, dx, dy) / denom;
        if t > 0.0 && (0.0..=1.0).contains(&u) {
            let point = Chromaticity::new(a.x + u * ex, a.y + u * ey);
            let wl = if i + 1 < n {
                wa + u * (wb - wa)
            } else {
                f64::NAN
            };
            hits.push((t, wl, point));
        }
    }
    let t_min = hits.iter().map(|h| h.0).fold(f64::INFINITY, f64::min);
    if !t_min.is_finite() {
        return None;
    }
    // Crossings within 1e-6 relative of the first one are the same place on the locus (the
    // red-end fold, or a vertex shared by two segments): keep the shortest wavelength, and
    // prefer the locus to the purple line at their shared end points.
    let near = hits.iter().filter(|h| h.0 <= t_min * (1.0 + 1e-6));
    let best = near
        .clone()
        .filter(|h| !h.1.is_nan())
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .or_else(|| near.clone().next())?;
    Some(if best.1.is_nan() {
        Exit::Purple { point: best.2 }
    } else {
        Exit::Locus {
            wavelength_nm: best.1,
            point: best.2,
        }
    })
}

fn check(
    observer: Observer,
    xy: Chromaticity,
    white: Chromaticity,
) -> Result<(f64, f64), ColorError> {
    if !(xy.x.is_finite() && xy.y.is_finite()) {
        return Err(ColorError::NonFinite { index: 0 });
    }
    if !(white.x.is_finite() && white.y.is_finite() && observer.contains_chromaticity(white)) {
        return Err(ColorError::WhiteOutsideLocus);
    }
    let (dx, dy) = (xy.x - white.x, xy.y - white.y);
    // Below ~1e-12 the direction is noise in the last bits of the inputs.
    if dx.hypot(dy) < 1e-12 {
        return Err(ColorError::Achromatic);
    }
    Ok((dx, dy))
}

/// The dominant wavelength of `xy` seen against `white`, or its complementary wavelength
/// (flagged) when it lies on the purple side. Errors: `Achromatic` if `xy` is the white,
/// `WhiteOutsideLocus`, `NonFinite`.
pub fn dominant_wavelength(
    observer: Observer,
    xy: Chromaticity,
    white: Chromaticity,
) -> Result<DominantWavelength, ColorError> {
    let (dx, dy) = check(observer, xy, white)?;
    // A white strictly inside the closed polygon always has an exit in every direction.
    let boundary_exit = exit(observer, white, dx, dy).ok_or(ColorError::WhiteOutsideLocus)?;
    let (kind, boundary, wavelength_nm, locus_point) = match boundary_exit {
        Exit::Locus {
            wavelength_nm,
            point,
        } => (WavelengthKind::Dominant, point, wavelength_nm, point),
        Exit::Purple { point } => match exit(observer, white, -dx, -dy) {
            Some(Exit::Locus {
                wavelength_nm,
                point: lp,
            }) => (WavelengthKind::Complementary, point, wavelength_nm, lp),
            // The purple line is one straight edge, so the opposite direction meets the locus.
            _ => return Err(ColorError::WhiteOutsideLocus),
        },
    };
    let purity = xy.distance(white) / boundary.distance(white);
    Ok(DominantWavelength {
        wavelength_nm,
        kind,
        boundary,
        locus_point,
        excitation_purity: purity,
    })
}

/// The complementary wavelength of `xy` against `white`: where the ray from `xy` through
/// the white meets the spectral locus, with the point met; `Ok(None)` when it meets the
/// line of purples instead (greens have no spectral complement).
pub fn complementary_wavelength(
    observer: Observer,
    xy: Chromaticity,
    white: Chromaticity,
) -> Result<Option<(f64, Chromaticity)>, ColorError> {
    let (dx, dy) = check(observer, xy, white)?;
    Ok(match exit(observer, white, -dx, -dy) {
        Some(Exit::Locus {
            wavelength_nm,
            point,
        }) => Some((wavelength_nm, point)),
        _ => None,
    })
}

/// The complementary wavelength of monochromatic light at `wavelength_nm`.
pub fn complementary_of_spectral(
    observer: Observer,
    wavelength_nm: f64,
    white: Chromaticity,
) -> Result<Option<f64>, ColorError> {
    let xy = observer.locus_chromaticity(wavelength_nm)?;
    Ok(complementary_wavelength(observer, xy, white)?.map(|c| c.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixture;

    #[test]
    fn dominant_wavelength_matches_colour_science() {
        // The reference wavelength is colour-science's own intersection point located on
        // the same 1 nm polyline: the two computations differ only by rounding in the
        // intersection (u error ~1e-16 / segment length ~1e-4 → ~1e-12 nm). Measured
        // 1.1e-13 nm; asserted 1e-6 nm, far inside the 0.05 nm. colour-science's
        // own (snapped) wavelength is the nearest sample, so within 1 nm of ours.
        let white = Chromaticity::D65;
        let recs = fixture::records("dominant");
        assert_eq!(recs.len(), 50);
        let mut purples = 0;
        for r in recs {
            let xy = Chromaticity::new(fixture::num(r[0]), fixture::num(r[1]));
            let snapped = fixture::num(r[2]);
            let exact = fixture::num(r[3]);
            let boundary = Chromaticity::new(fixture::num(r[4]), fixture::num(r[5]));
            let locus = Chromaticity::new(fixture::num(r[6]), fixture::num(r[7]));
            let purity = fixture::num(r[8]);
            let d = dominant_wavelength(Observer::Cie1931, xy, white).unwrap();
            let expected_kind = if snapped < 0.0 {
                WavelengthKind::Complementary
            } else {
                WavelengthKind::Dominant
            };
            purples += usize::from(snapped < 0.0);
            assert_eq!(d.kind, expected_kind, "{r:?}");
            assert!((d.wavelength_nm - exact).abs() < 1e-6, "{r:?}: {d:?}");
            assert!(
                (d.wavelength_nm - snapped.abs()).abs() <= 1.0 + 1e-9,
                "{r:?}: {d:?}"
            );
            // Points and purity: a ratio of distances, measured 6.7e-16 relative; asserted 1e-12.
            // On the purple side colour-science closes the locus at 830 nm and this crate at
            // 829 nm (the CIE 1931 maximum of x, see Observer::horseshoe): the two purple lines
            // share 360 nm and differ by δ = |xy(829) − xy(830)| = 3.1e-7 at the red end, so
            // the crossing with the ray moves along the ray by at most δ/|sin θ| (θ the angle
            // between ray and purple line), and the purity by that over |b − w|.
            let l = Observer::Cie1931.spectral_locus();
            let shift = if snapped < 0.0 {
                let (e, b) = (l[469].1, l[0].1);
                let (ex, ey) = (e.x - b.x, e.y - b.y);
                let (dx, dy) = (xy.x - white.x, xy.y - white.y);
                let sin = cross(dx, dy, ex, ey).abs() / (dx.hypot(dy) * ex.hypot(ey));
                l[469].1.distance(l[470].1) / sin
            } else {
                0.0
            };
            assert!(
                d.boundary.distance(boundary) < 1e-12 + shift
                    && d.locus_point.distance(locus) < 1e-12,
                "{r:?}: {d:?}"
            );
            assert!(
                (d.excitation_purity / purity - 1.0).abs()
                    < 1e-12 + shift / boundary.distance(white),
                "{r:?}: {d:?}"
            );
        }
        assert_eq!(purples, 15);
    }

    #[test]
    fn horseshoe_exits_match_reference_for_both_observers() {
        // reference/horseshoe.csv: 39 chromaticities per observer and white (D65, E): random
        // ones, purples, the red end (696–701 nm) and 701 nm + k·400 nm mixtures, against an
        // independent numpy implementation of the same hull horseshoe on colour-science's
        // CMFs. Same intersection arithmetic, so the same tolerances as the test above
        // (rounding only: 1e-6 nm, 1e-12 in xy and relative purity). colour-science itself is
        // the reference only where it finds the same boundary (cs_agrees = 1): it closes the
        // locus at 830 nm, which for the 10° observer is inside the hull.
        let recs = fixture::records("hull");
        assert_eq!(recs.len(), 156);
        let (mut agree, mut red_end, mut purples) = (0, 0, 0);
        for r in &recs {
            let observer = match r[0] {
                "cie1931" => Observer::Cie1931,
                _ => Observer::Cie1964,
            };
            let n = |i: usize| fixture::num(r[i]);
            let white = Chromaticity::new(n(1), n(2));
            let xy = Chromaticity::new(n(3), n(4));
            let d = dominant_wavelength(observer, xy, white).unwrap();
            let kind = if r[5] == "C" {
                WavelengthKind::Complementary
            } else {
                WavelengthKind::Dominant
            };
            assert_eq!(d.kind, kind, "{r:?}: {d:?}");
            assert!((d.wavelength_nm - n(6)).abs() < 1e-6, "{r:?}: {d:?}");
            assert!(d.boundary.distance(Chromaticity::new(n(7), n(8))) < 1e-12);
            assert!(d.locus_point.distance(Chromaticity::new(n(9), n(10))) < 1e-12);
            assert!((d.excitation_purity / n(11) - 1.0).abs() < 1e-12, "{r:?}");
            // Every case is inside the horseshoe, so its purity is at most 1 (up to rounding).
            assert!(observer.contains_chromaticity(xy), "{r:?}");
            assert!(d.excitation_purity <= 1.0 + 1e-12, "{r:?}: {d:?}");
            if r[12] == "1" {
                agree += 1;
                assert!((d.excitation_purity / n(14) - 1.0).abs() < 1e-12, "{r:?}");
                assert!((d.wavelength_nm - n(13).abs()).abs() <= 1.0 + 1e-9, "{r:?}");
            }
            red_end += usize::from(kind == WavelengthKind::Dominant && d.wavelength_nm > 695.0);
            purples += usize::from(kind == WavelengthKind::Complementary);
        }
        // The file's coverage: colour-science agrees on 75 (all non-purple cases away from
        // the red tail), 71 purples, 14 dominant wavelengths past 695 nm.
        assert_eq!((agree, purples, red_end), (75, 71, 14));
    }

    #[test]
    fn cie1964_mixture_past_the_fold_is_inside_with_purity_below_one() {
        // mono(701) + 0.01·mono(400) for the 10° observer, xy ≈ (0.677, 0.259): a physical
        // light, outside the polygon closed at 830 nm (purity above 1 before), inside the hull.
        let o = Observer::Cie1964;
        let t = o.table();
        let xyz = crate::Xyz::from_array(std::array::from_fn(|k| t[341][k] + 0.01 * t[40][k]));
        let xy = xyz.chromaticity().unwrap();
        assert!(
            (xy.x - 0.677).abs() < 1e-3 && (xy.y - 0.259).abs() < 1e-3,
            "{xy:?}"
        );
        assert!(o.contains_chromaticity(xy));
        let white = Chromaticity::new(0.313_823_8, 0.331_009_9);
        let d = dominant_wavelength(o, xy, white).unwrap();
        assert!(d.excitation_purity <= 1.0, "{d:?}");
        // The horseshoe ends at 701 nm for this observer and at 829 nm for CIE 1931.
        assert_eq!(o.horseshoe().last().unwrap().0, 701.0);
        assert_eq!(Observer::Cie1931.horseshoe().last().unwrap().0, 829.0);
    }

    #[test]
    fn complementary_of_spectral_matches_colour_science() {
        // Same construction as above (exact intersection), same tolerance reasoning.
        for r in fixture::records("complementary") {
            let wl = fixture::num(r[0]);
            let snapped = fixture::num(r[1]);
            let exact = fixture::num(r[2]);
            let got = complementary_of_spectral(Observer::Cie1931, wl, Chromaticity::D65).unwrap();
            if snapped < 0.0 {
                assert_eq!(got, None, "{r:?}");
            } else {
                let g = got.unwrap();
                assert!((g - exact).abs() < 1e-6, "{r:?}: {g}");
            }
        }
    }

    #[test]
    fn spectral_colour_has_itself_as_dominant_with_purity_one() {
        // Whole nanometres: between samples the chromaticity of linearly interpolated CMFs
        // is not on the straight xy segment (measured 0.006 nm off at 520.5 nm).
        for wl in [450.0, 520.0, 580.0, 650.0] {
            let xy = Observer::Cie1931.locus_chromaticity(wl).unwrap();
            let d = dominant_wavelength(Observer::Cie1931, xy, Chromaticity::D65).unwrap();
            // On the locus itself the ray ends at the point: purity 1 up to rounding, and
            // the wavelength back to ~1e-9 nm (segment parameter from a few roundings).
            assert!((d.wavelength_nm - wl).abs() < 1e-9, "{wl}: {d:?}");
            assert!((d.excitation_purity - 1.0).abs() < 1e-12);
        }
    }

    #[test]
    fn red_tail_returns_shortest_wavelength() {
        // Every wavelength from ~699 nm on has nearly the chromaticity of 700 nm; a colour
        // aimed there gets a wavelength at the start of the fold, not an arbitrary one.
        let xy = Observer::Cie1931.locus_chromaticity(760.0).unwrap();
        let mid = Chromaticity::new(0.5 * (xy.x + 0.3127), 0.5 * (xy.y + 0.3290));
        let d = dominant_wavelength(Observer::Cie1931, mid, Chromaticity::D65).unwrap();
        assert_eq!(d.kind, WavelengthKind::Dominant);
        assert!((690.0..=760.0).contains(&d.wavelength_nm), "{d:?}");
        assert!((d.excitation_purity - 0.5).abs() < 1e-3, "{d:?}");
    }

    #[test]
    fn bad_input_is_error_or_documented() {
        let o = Observer::Cie1931;
        let w = Chromaticity::D65;
        assert_eq!(dominant_wavelength(o, w, w), Err(ColorError::Achromatic));
        assert_eq!(
            dominant_wavelength(o, Chromaticity::new(0.4, 0.4), Chromaticity::new(0.0, 0.9)),
            Err(ColorError::WhiteOutsideLocus)
        );
        assert!(dominant_wavelength(o, Chromaticity::new(f64::NAN, 0.3), w).is_err());
        // Outside the locus: the boundary is still found and purity exceeds 1.
        let d = dominant_wavelength(o, Chromaticity::new(0.05, 0.9), w).unwrap();
        assert!(
            d.excitation_purity > 1.0 && d.kind == WavelengthKind::Dominant,
            "{d:?}"
        );
        assert!(!o.contains_chromaticity(Chromaticity::new(0.05, 0.9)));
        // A green's complement is on the purple line.
        assert_eq!(complementary_of_spectral(o, 520.0, w), Ok(None));
        assert!(complementary_of_spectral(o, 900.0, w).is_err());
    }
}
