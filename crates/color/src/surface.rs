//! Light × surface colour: the reflected colour is the component-wise product of the
//! light's colour and the surface's (the course: `I = (I_r k_r, I_g k_g, I_b k_b)`), in RGB
//! or, exactly, wavelength by wavelength.

use crate::rgb::Rgb;
use crate::{ColorError, Observer, Spectrum, Xyz};

/// The RGB colour reflected by a surface of (linear) colour `surface` under a light of
/// (linear) colour `light`.
pub fn reflected_rgb(light: Rgb, surface: Rgb) -> Rgb {
    light.modulate(surface)
}

/// The spectrum reflected by a surface of reflectance `reflectance` under `light`;
/// [`ColorError::NonFinite`] if the product overflows.
pub fn reflected_spectrum(
    light: &Spectrum,
    reflectance: &Spectrum,
) -> Result<Spectrum, ColorError> {
    light * reflectance
}

/// The XYZ of the light reflected off `reflectance` under `light`, normalised so that the
/// light itself (on a perfect white) has Y = 1.
pub fn reflected_xyz(
    observer: Observer,
    light: &Spectrum,
    reflectance: &Spectrum,
) -> Result<Xyz, ColorError> {
    observer.reflectance_to_xyz(reflectance, light)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Illuminant;
    use crate::rgb::xyz_to_linear_srgb;

    #[test]
    fn blue_light_on_white_and_red_surfaces() {
        // The course's two questions, in RGB: blue on white stays blue; blue on red is
        // black (the red surface reflects none of the blue light).
        let blue = Rgb::new(0.0, 0.0, 1.0);
        assert_eq!(reflected_rgb(blue, Rgb::new(1.0, 1.0, 1.0)), blue);
        assert_eq!(
            reflected_rgb(blue, Rgb::new(1.0, 0.0, 0.0)),
            Rgb::new(0.0, 0.0, 0.0)
        );
        assert_eq!(
            reflected_rgb(Rgb::new(0.8, 0.5, 0.2), Rgb::new(0.5, 0.5, 0.5)),
            Rgb::new(0.4, 0.25, 0.1)
        );
    }

    #[test]
    fn blue_light_on_red_surface_spectrally() {
        // Spectrally: a blue LED-like light (Gaussian, 450 nm, σ = 15 nm) on a red paint
        // (reflectance 0.05 below 580 nm rising to 0.9 above 620 nm). Real paints are
        // not ideal, so the answer is "nearly black", with a number: Y / Y(light) equals the
        // paint's reflectance weighted by the light's luminance, ≈ 0.05 (< 0.06 asserted,
        // the 0.05 floor plus the tail of the Gaussian reaching 580 nm).
        let blue = Spectrum::from_fn(|wl| (-0.5 * ((wl - 450.0) / 15.0).powi(2)).exp()).unwrap();
        let red =
            Spectrum::from_fn(|wl| 0.05 + 0.85 / (1.0 + (-(wl - 600.0) / 8.0).exp())).unwrap();
        let white = Spectrum::constant(0.9).unwrap();
        let o = Observer::Cie1931;
        let on_red = reflected_xyz(o, &blue, &red).unwrap();
        let on_white = reflected_xyz(o, &blue, &white).unwrap();
        assert!(on_red.y < 0.06 && on_red.y > 0.04, "{on_red:?}");
        // On the white (flat) surface the reflected light has the light's chromaticity.
        let c_light = o.tristimulus(&blue).chromaticity().unwrap();
        let c_white = on_white.chromaticity().unwrap();
        assert!(c_light.distance(c_white) < 1e-14);
        // And its RGB is blue-dominated.
        let rgb = xyz_to_linear_srgb(on_white);
        assert!(
            rgb.b > 5.0 * rgb.r.abs() && rgb.b > 5.0 * rgb.g.abs(),
            "{rgb:?}"
        );
    }

    #[test]
    fn rgb_product_approximates_spectral_product_only_for_smooth_spectra() {
        // RGB rendering multiplies the light's RGB by the surface's RGB (its albedo under
        // D65); physics multiplies spectra. Compare, under a smooth light (A) with a smooth
        // surface, and under the narrow-band blue light with a spiky (interference-like)
        // surface. Measured max |Δ| over R, G, B: smooth 0.017, narrow-band 2.1 (the blue light's
        // RGB is far outside [0, 1] and the spiky surface's D65 albedo says nothing about
        // its reflectance at 450 nm).
        let o = Observer::Cie1931;
        let d65 = Illuminant::D65.spectrum();
        let rgb_under = |light: &Spectrum, r: &Spectrum| {
            xyz_to_linear_srgb(o.reflectance_to_xyz(r, light).unwrap())
        };
        let error = |light: &Spectrum, surf: &Spectrum| {
            let spectral = rgb_under(light, surf);
            let light_rgb = xyz_to_linear_srgb(o.white_point(light).unwrap());
            let product = reflected_rgb(light_rgb, rgb_under(d65, surf));
            (0..3)
                .map(|k| (product.to_array()[k] - spectral.to_array()[k]).abs())
                .fold(0.0, f64::max)
        };
        let smooth = Spectrum::from_fn(|wl| 0.4 + 0.3 * ((wl - 360.0) / 470.0)).unwrap();
        let blue = Spectrum::from_fn(|wl| (-0.5 * ((wl - 450.0) / 15.0).powi(2)).exp()).unwrap();
        let spiky =
            Spectrum::from_fn(|wl| 0.5 + 0.45 * (2.0 * std::f64::consts::PI * wl / 40.0).sin())
                .unwrap();
        let (e_smooth, e_narrow) = (
            error(Illuminant::A.spectrum(), &smooth),
            error(&blue, &spiky),
        );
        // Measured: smooth reflectance under A 0.0175 (the RGB product is a fair shortcut),
        // narrow-band light on a spiky reflectance 2.12 (it is not: 121× worse). Both are
        // deterministic; asserted with a factor 2 of margin each way: smooth < 0.035, narrow
        // > 1.0, ratio > 50.
        assert!(
            e_smooth < 0.035 && e_narrow > 1.0 && e_narrow > 50.0 * e_smooth,
            "{e_smooth} {e_narrow}"
        );
    }
}
