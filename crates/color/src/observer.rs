//! The CIE standard observers and illuminants, and spectrum → XYZ integration.

use std::sync::OnceLock;

use crate::spectrum::{GRID_LEN, GRID_START_NM, GRID_STEP_NM, Spectrum, grid_wavelength};
use crate::{Chromaticity, ColorError, Xyz, tables};

/// The normalisation of relative tristimulus values: the reference white's Y.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash)]
pub enum YScale {
    /// Y of the reference white is 1 (the crate's default; what the RGB, Lab and Oklab
    /// conversions here expect).
    #[default]
    One,
    /// Y of the reference white is 100 (CIE 015's percent convention; colour-science's
    /// `sd_to_XYZ` default).
    Hundred,
}

impl YScale {
    /// The reference white's Y: 1 or 100.
    pub fn factor(self) -> f64 {
        match self {
            YScale::One => 1.0,
            YScale::Hundred => 100.0,
        }
    }
}

/// A CIE standard colorimetric observer: colour-matching functions x̄, ȳ, z̄ on the grid.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Observer {
    /// CIE 1931 2° standard observer.
    Cie1931,
    /// CIE 1964 10° supplementary standard observer.
    Cie1964,
}

impl Observer {
    /// The colour-matching functions, one `[x̄, ȳ, z̄]` row per grid wavelength.
    pub fn table(self) -> &'static [[f64; 3]; GRID_LEN] {
        // The embedded tables are exactly the 360–830 nm, 1 nm grid (checked in tests).
        match self {
            Observer::Cie1931 => &tables::CIE1931_2DEG,
            Observer::Cie1964 => &tables::CIE1964_10DEG,
        }
    }

    /// `[x̄, ȳ, z̄]` at `wavelength_nm`, linear between the 1 nm samples; `None` outside
    /// 360–830 nm or for NaN.
    pub fn color_matching(self, wavelength_nm: f64) -> Option<[f64; 3]> {
        let t = self.table();
        if !(GRID_START_NM..=crate::GRID_END_NM).contains(&wavelength_nm) {
            return None;
        }
        let x = (wavelength_nm - GRID_START_NM) / GRID_STEP_NM;
        let i = (x.floor() as usize).min(GRID_LEN - 2);
        let f = x - i as f64;
        Some(std::array::from_fn(|k| {
            t[i][k] + f * (t[i + 1][k] - t[i][k])
        }))
    }

    /// Unnormalised tristimulus values `Σ S(λ)·x̄(λ)·Δλ` (Δλ = 1 nm), in the spectrum's
    /// unit × nm. For a radiance in W·sr⁻¹·m⁻²·nm⁻¹, multiply Y by 683 lm/W for luminance.
    pub fn tristimulus(self, s: &Spectrum) -> Xyz {
        let t = self.table();
        let mut acc = [0.0; 3];
        for (v, row) in s.values().iter().zip(t.iter()) {
            for k in 0..3 {
                acc[k] += v * row[k];
            }
        }
        Xyz::from_array(acc.map(|a| a * GRID_STEP_NM))
    }

    /// [`Observer::tristimulus`] on a coarser grid: every `step_nm`-th sample from 360 nm,
    /// weighted by `step_nm` (the CIE 015 "5 nm" / "10 nm" practice). `step_nm` must divide
    /// 470 (1, 2, 5, 10, 47, ...).
    pub fn tristimulus_every(self, s: &Spectrum, step_nm: usize) -> Result<Xyz, ColorError> {
        if step_nm == 0 || (GRID_LEN - 1) % step_nm != 0 {
            return Err(ColorError::InvalidStep(step_nm));
        }
        let t = self.table();
        let v = s.values();
        let mut acc = [0.0; 3];
        for i in (0..GRID_LEN).step_by(step_nm) {
            for k in 0..3 {
                acc[k] += v[i] * t[i][k];
            }
        }
        Ok(Xyz::from_array(
            acc.map(|a| a * step_nm as f64 * GRID_STEP_NM),
        ))
    }

    /// XYZ of a self-luminous stimulus, scaled so that `reference` (an illuminant, in the
    /// same units) has Y = 1. Errors: [`ColorError::ZeroLuminance`] when the reference's Y is
    /// 0, [`ColorError::Overflow`] when a tristimulus sum overflows f64 (samples near
    /// f64::MAX) — never ZeroLuminance for a reference that is merely huge.
    pub fn emission_to_xyz(self, s: &Spectrum, reference: &Spectrum) -> Result<Xyz, ColorError> {
        self.emission_to_xyz_scaled(s, reference, YScale::One)
    }

    /// [`Observer::emission_to_xyz`] with the reference's Y equal to 1 or 100.
    pub fn emission_to_xyz_scaled(
        self,
        s: &Spectrum,
        reference: &Spectrum,
        scale: YScale,
    ) -> Result<Xyz, ColorError> {
        let y_ref = self.tristimulus(reference).y;
        if !y_ref.is_finite() {
            return Err(ColorError::Overflow("reference tristimulus"));
        }
        if y_ref == 0.0 {
            return Err(ColorError::ZeroLuminance);
        }
        let xyz = self.tristimulus(s);
        if !xyz.to_array().iter().all(|v| v.is_finite()) {
            return Err(ColorError::Overflow("tristimulus"));
        }
        // Divide rather than multiply by 1/Y: a subnormal Y's reciprocal overflows.
        let k = scale.factor();
        let out = Xyz::from_array(xyz.to_array().map(|v| v / y_ref * k));
        if !out.to_array().iter().all(|v| v.is_finite()) {
            return Err(ColorError::Overflow("normalised tristimulus"));
        }
        Ok(out)
    }

    /// XYZ of a surface with spectral reflectance `r` under `illuminant`, scaled so that the
    /// perfect white reflector has Y = 1 (CIE 015: `k = 1 / Σ S ȳ Δλ`). The reflectance is
    /// not range-checked here (fluorescent or out-of-range data are the caller's business;
    /// use [`Spectrum::check_reflectance`]).
    pub fn reflectance_to_xyz(
        self,
        r: &Spectrum,
        illuminant: &Spectrum,
    ) -> Result<Xyz, ColorError> {
        self.reflectance_to_xyz_scaled(r, illuminant, YScale::One)
    }

    /// [`Observer::reflectance_to_xyz`] with the perfect white reflector at Y = 1 or 100
    /// (CIE 015's `k = 100 / Σ S ȳ Δλ`, colour-science's `sd_to_XYZ` default).
    pub fn reflectance_to_xyz_scaled(
        self,
        r: &Spectrum,
        illuminant: &Spectrum,
        scale: YScale,
    ) -> Result<Xyz, ColorError> {
        self.emission_to_xyz_scaled(&(r * illuminant)?, illuminant, scale)
    }

    /// The white point of `illuminant` for this observer (Y = 1).
    pub fn white_point(self, illuminant: &Spectrum) -> Result<Xyz, ColorError> {
        self.emission_to_xyz(illuminant, illuminant)
    }

    /// The spectral locus: the chromaticity of every grid wavelength, 360 nm first.
    pub fn spectral_locus(self) -> &'static [(f64, Chromaticity)] {
        static L1931: OnceLock<Vec<(f64, Chromaticity)>> = OnceLock::new();
        static L1964: OnceLock<Vec<(f64, Chromaticity)>> = OnceLock::new();
        let cell = match self {
            Observer::Cie1931 => &L1931,
            Observer::Cie1964 => &L1964,
        };
        cell.get_or_init(|| {
            self.table()
                .iter()
                .enumerate()
                .map(|(i, r)| {
                    let s = r[0] + r[1] + r[2];
                    // Every embedded row has x̄ + ȳ + z̄ > 0 (checked in tests).
                    (grid_wavelength(i), Chromaticity::new(r[0] / s, r[1] / s))
                })
                .collect()
        })
    }

    /// The boundary of the horseshoe: the spectral locus from 360 nm up to the wavelength
    /// of maximum x, where the polygon is closed by the line of purples back to 360 nm.
    ///
    /// The line of purples must join the *extreme* ends of the locus (the edge of its convex
    /// hull), not simply the last tabulated sample: the CIE 1964 10° locus folds back from
    /// 701 nm (x = 0.7204) to 830 nm (x = 0.7115), so closing at 830 nm cut off a sliver of
    /// real mixtures (`mono(701) + 0.01·mono(400)` came out outside, purity > 1). For the
    /// CIE 1931 2° observer the maximum is at 829 nm and the tail only jitters by ~1e-7, so
    /// the truncation changes nothing visible. 360 nm is the blue hull vertex for both.
    pub fn horseshoe(self) -> &'static [(f64, Chromaticity)] {
        static H1931: OnceLock<Vec<(f64, Chromaticity)>> = OnceLock::new();
        static H1964: OnceLock<Vec<(f64, Chromaticity)>> = OnceLock::new();
        let cell = match self {
            Observer::Cie1931 => &H1931,
            Observer::Cie1964 => &H1964,
        };
        cell.get_or_init(|| {
            let l = self.spectral_locus();
            // The first sample of maximum x (ties keep the shorter wavelength).
            let end = (0..l.len()).fold(0, |best, i| if l[i].1.x > l[best].1.x { i } else { best });
            l[..=end].to_vec()
        })
    }

    /// The chromaticity of monochromatic light at `wavelength_nm` (CMFs interpolated
    /// linearly between 1 nm samples).
    pub fn locus_chromaticity(self, wavelength_nm: f64) -> Result<Chromaticity, ColorError> {
        let c = self
            .color_matching(wavelength_nm)
            .ok_or(ColorError::WavelengthOutOfRange(wavelength_nm))?;
        Xyz::from_array(c).chromaticity()
    }

    /// Whether `xy` lies inside (or on) the horseshoe: the spectral locus closed by the
    /// line of purples ([`Observer::horseshoe`]). Points outside are not the chromaticity of
    /// any physical light.
    pub fn contains_chromaticity(self, xy: Chromaticity) -> bool {
        let l = self.horseshoe();
        // Even–odd rule; the closed polygon is the locus plus the purple edge back to 360 nm.
        let mut inside = false;
        let n = l.len();
        for i in 0..n {
            let (a, b) = (l[i].1, l[(i + 1) % n].1);
            if (a.y > xy.y) != (b.y > xy.y) {
                let xc = a.x + (xy.y - a.y) * (b.x - a.x) / (b.y - a.y);
                if xc > xy.x {
                    inside = !inside;
                }
            }
        }
        inside
    }
}

/// The CIE illuminants embedded in the crate.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Illuminant {
    /// CIE standard illuminant D65 (average daylight, ~6504 K), relative SPD.
    D65,
    /// CIE standard illuminant A (tungsten, Planckian at 2856 K), relative SPD.
    A,
    /// The equal-energy illuminant E (1 everywhere).
    E,
}

impl Illuminant {
    /// The relative spectral power distribution on the grid. D65 and A are tabulated at
    /// 5 nm from 300 to 780 nm; they are resampled linearly with constant extension beyond
    /// 780 nm, as colour-science aligns them (CIE 015:2004 recommends linear interpolation
    /// for D65).
    pub fn spectrum(self) -> &'static Spectrum {
        static D65: OnceLock<Spectrum> = OnceLock::new();
        static A: OnceLock<Spectrum> = OnceLock::new();
        static E: OnceLock<Spectrum> = OnceLock::new();
        fn column(wl: &[f64], rows: &[[f64; 1]]) -> Spectrum {
            let v: Vec<f64> = rows.iter().map(|r| r[0]).collect();
            // The embedded tables were validated by build.rs (finite, increasing).
            Spectrum::from_samples(wl, &v).unwrap_or_else(|_| Spectrum::zero())
        }
        match self {
            Illuminant::D65 => {
                D65.get_or_init(|| column(&tables::ILLUMINANT_D65_WL, &tables::ILLUMINANT_D65))
            }
            Illuminant::A => {
                A.get_or_init(|| column(&tables::ILLUMINANT_A_WL, &tables::ILLUMINANT_A))
            }
            Illuminant::E => {
                E.get_or_init(|| Spectrum::constant(1.0).unwrap_or_else(|_| Spectrum::zero()))
            }
        }
    }

    /// The white point (Y = 1) of this illuminant for `observer`, from the spectrum.
    pub fn white_point(self, observer: Observer) -> Xyz {
        // The three embedded spectra have positive luminance for both observers.
        observer
            .white_point(self.spectrum())
            .unwrap_or(Xyz::new(1.0, 1.0, 1.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::fixture;

    #[test]
    fn reflectance_xyz_matches_colour_science_on_both_scales() {
        // reference/horseshoe.csv: colour.sd_to_XYZ (method "Integration", CIE 1931, D65) of
        // a 10 nm reflectance resampled to 1 nm linearly and by Sprague, at colour-science's
        // default scale (Y of the perfect white = 100) and divided by 100. Same sums over
        // the same 471 samples: ~1e-15 relative; the 1e-6 is asserted.
        let coarse = fixture::records("coarse");
        let wl: Vec<f64> = coarse.iter().map(|r| fixture::num(r[0])).collect();
        let v: Vec<f64> = coarse.iter().map(|r| fixture::num(r[1])).collect();
        let d65 = Illuminant::D65.spectrum();
        let mut seen = 0;
        for r in fixture::records("refl_xyz") {
            let method = match r[0] {
                "linear" => crate::Interpolation::Linear,
                "sprague" => crate::Interpolation::Sprague,
                // colour-science's implicit default path (sd_to_XYZ on the raw 10 nm data)
                // is recorded for information: it lands 5e-5 relative from the explicit
                // Sprague alignment, which is what this crate reproduces.
                _ => continue,
            };
            let scale = if r[1] == "100" {
                YScale::Hundred
            } else {
                YScale::One
            };
            let s = Spectrum::from_samples_interpolated(
                &wl,
                &v,
                method,
                crate::spectrum::Extrapolation::Constant,
            )
            .unwrap();
            let got = Observer::Cie1931
                .reflectance_to_xyz_scaled(&s, d65, scale)
                .unwrap();
            let want = fixture::xyz(&r[2..5]);
            for (g, w) in got.to_array().iter().zip(want.to_array()) {
                assert!((g / w - 1.0).abs() < 1e-6, "{r:?}: {got:?}");
            }
            seen += 1;
        }
        assert_eq!(seen, 4);
        // The scales differ by exactly 100 (one extra multiplication: ≤ 1 ulp).
        let white = Spectrum::constant(1.0).unwrap();
        let one = Observer::Cie1964.reflectance_to_xyz(&white, d65).unwrap();
        let hundred = Observer::Cie1964
            .reflectance_to_xyz_scaled(&white, d65, YScale::Hundred)
            .unwrap();
        assert_eq!(one.y, 1.0);
        assert_eq!(hundred.y, 100.0);
    }

    #[test]
    fn emission_to_xyz_reports_overflow_not_zero_luminance() {
        // A reference whose Σ S·ȳ overflows (samples near f64::MAX) used to be reported as
        // ZeroLuminance (the old NaN reference cannot be built any more: arithmetic refuses
        // it).
        let huge = Spectrum::constant(f64::MAX).unwrap();
        let one = Spectrum::constant(1.0).unwrap();
        for o in [Observer::Cie1931, Observer::Cie1964] {
            assert_eq!(
                o.emission_to_xyz(&one, &huge),
                Err(ColorError::Overflow("reference tristimulus"))
            );
            assert_eq!(
                o.emission_to_xyz(&huge, &one),
                Err(ColorError::Overflow("tristimulus"))
            );
            assert_eq!(
                o.emission_to_xyz(&one, &Spectrum::zero()),
                Err(ColorError::ZeroLuminance)
            );
        }
    }

    #[test]
    fn tables_are_on_the_grid() {
        for (i, &w) in tables::CIE1931_2DEG_WL.iter().enumerate() {
            assert_eq!(w, grid_wavelength(i));
        }
        for (i, &w) in tables::CIE1964_10DEG_WL.iter().enumerate() {
            assert_eq!(w, grid_wavelength(i));
        }
        for o in [Observer::Cie1931, Observer::Cie1964] {
            assert!(o.table().iter().all(|r| r[0] + r[1] + r[2] > 0.0));
        }
    }

    #[test]
    fn illuminant_resampling_matches_colour_science() {
        // Same linear interpolation of the same decimal table: only rounding differs, a few
        // ulps of values up to ~250.
        for r in fixture::records("illuminant_1nm") {
            let s = match r[0] {
                "d65" => Illuminant::D65.spectrum(),
                _ => Illuminant::A.spectrum(),
            };
            let wl = fixture::num(r[1]);
            let expected = fixture::num(r[2]);
            let got = s.at(wl).unwrap();
            assert!(
                (got - expected).abs() <= 1e-12 * expected.abs(),
                "{r:?}: {got}"
            );
        }
    }

    #[test]
    fn white_points_match_colour_science() {
        // Same sums in a different order: relative error ≤ N·ε = 471·1.1e-16 ≈ 5e-14 (measured
        // 2.0e-15); the 1e-6 budget is met with a margin, so assert 1e-12.
        for r in fixture::records("white_xyz") {
            let obs = if r[0] == "cie1931" {
                Observer::Cie1931
            } else {
                Observer::Cie1964
            };
            let ill = if r[1] == "d65" {
                Illuminant::D65
            } else {
                Illuminant::A
            };
            let expected = fixture::xyz(&r[2..5]).scale(0.01);
            let got = ill.white_point(obs);
            assert!(
                got.max_relative_difference(expected, 1e-12) < 1e-12,
                "{r:?}: {got:?}"
            );
        }
    }

    #[test]
    fn blackbody_xyz_matches_colour_science() {
        // Relative XYZ (colour: k = 100/Σȳ) and absolute Σ B x̄ Δλ. Planck's formula with the
        // same constants, exp_m1 vs numpy expm1 (both < 1 ulp), 471-term sums: measured
        // agreement 2.4e-15; 1e-12 leaves room for libm differences.
        let ybar_sum: f64 = Observer::Cie1931.table().iter().map(|r| r[1]).sum();
        for r in fixture::records("blackbody") {
            let t = fixture::num(r[0]);
            let s = Spectrum::blackbody(t).unwrap();
            let xyz = Observer::Cie1931.tristimulus(&s);
            let rel = fixture::xyz(&r[1..4]);
            let abs = fixture::xyz(&r[4..7]);
            let got_rel = xyz.scale(100.0 / ybar_sum);
            assert!(
                got_rel.max_relative_difference(rel, 1e-300) < 1e-12,
                "{t}: {got_rel:?} vs {rel:?}"
            );
            assert!(
                xyz.max_relative_difference(abs, 1e-300) < 1e-12,
                "{t}: {xyz:?} vs {abs:?}"
            );
            let b555 = fixture::num(r[7]);
            assert!((s.at(555.0).unwrap() / b555 - 1.0).abs() < 1e-14);
        }
    }

    #[test]
    fn spectral_locus_matches_colour_science() {
        // xy = x̄/(x̄+ȳ+z̄) of the same table: two roundings, so 1e-14 relative.
        for r in fixture::records("locus") {
            let obs = if r[0] == "cie1931" {
                Observer::Cie1931
            } else {
                Observer::Cie1964
            };
            let wl = fixture::num(r[1]);
            let c = obs.locus_chromaticity(wl).unwrap();
            let (x, y) = (fixture::num(r[2]), fixture::num(r[3]));
            assert!(
                (c.x - x).abs() <= 1e-14 * x && (c.y - y).abs() <= 1e-14 * y.max(1e-3),
                "{r:?}: {c:?}"
            );
            let i = (wl - 360.0) as usize;
            assert_eq!(obs.spectral_locus()[i].1, c);
        }
    }

    #[test]
    fn monochromatic_xyz_is_the_cmf() {
        // Integrating a unit line at λ returns the CMFs interpolated at λ: exact up to the
        // two products and one sum per component.
        for wl in [380.0, 455.5, 555.0, 700.25] {
            let xyz = Observer::Cie1931.tristimulus(&Spectrum::monochromatic(wl, 1.0).unwrap());
            let c = Observer::Cie1931.color_matching(wl).unwrap();
            assert!(
                xyz.max_relative_difference(Xyz::from_array(c), 1e-300) < 1e-15,
                "{wl}"
            );
        }
    }

    #[test]
    fn contains_chromaticity_inside_and_outside() {
        let o = Observer::Cie1931;
        assert!(o.contains_chromaticity(Chromaticity::D65));
        assert!(o.contains_chromaticity(Chromaticity::new(0.6, 0.3)));
        assert!(!o.contains_chromaticity(Chromaticity::new(0.1, 0.1)));
        assert!(!o.contains_chromaticity(Chromaticity::new(0.0, 0.9)));
        assert!(!o.contains_chromaticity(Chromaticity::new(0.5, 0.1)));
    }

    #[test]
    fn tristimulus_coarse_grid_bad_step_is_error() {
        let s = Illuminant::D65.spectrum();
        assert_eq!(
            Observer::Cie1931.tristimulus_every(s, 0),
            Err(ColorError::InvalidStep(0))
        );
        assert_eq!(
            Observer::Cie1931.tristimulus_every(s, 3),
            Err(ColorError::InvalidStep(3))
        );
        assert_eq!(
            Observer::Cie1931.tristimulus_every(s, 1).unwrap(),
            Observer::Cie1931.tristimulus(s)
        );
    }

    #[test]
    fn tristimulus_coarse_grid_error_shrinks() {
        // The bench's question in one line: 5 nm and 10 nm sums of D65 against the 1 nm one.
        // Measured (max relative over X, Y, Z): 2 nm 1.8e-5, 5 nm 1.5e-4, 10 nm 4.4e-4 for D65;
        // illuminant A 1.2e-6 / 1.8e-4 / 1.2e-3. The 1 nm CMFs carry structure that 5 nm
        // sampling aliases even though D65 itself is linear between its 5 nm nodes.
        let s = Illuminant::D65.spectrum();
        let fine = Observer::Cie1931.tristimulus(s);
        let e5 = Observer::Cie1931
            .tristimulus_every(s, 5)
            .unwrap()
            .max_relative_difference(fine, 0.0);
        let e10 = Observer::Cie1931
            .tristimulus_every(s, 10)
            .unwrap()
            .max_relative_difference(fine, 0.0);
        // The sums are deterministic (fixed tables), so the bounds are the measurements with a
        // factor 2 of margin (1.5e-4 → 3e-4, 4.4e-4 → 9e-4), tight enough to catch a wrong
        // step weight (a 5 nm sum weighted by 4 nm is 20% off).
        assert!(e5 < 3e-4 && e10 < 9e-4, "{e5} {e10}");
        assert!(e5 < e10, "{e5} {e10}");
    }
}
