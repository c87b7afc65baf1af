//! Camera matrices: view (`look_at`), projections (orthographic, OpenGL perspective,
//! reversed-Z), the course's simple projective example, depth resolution, and the viewport.
//!
//! # Spaces, handedness and the z flip
//! World and eye space are **right-handed** (RHS); the camera sits at the eye-space origin and
//! looks down `−z` with `+y` up. The projections below contain a flip of the z axis (the `−1`
//! in the last row makes `w_clip = −z_eye`, and the OpenGL depth row maps `−n ↦ −1`,
//! `−f ↦ +1`), so clip space and normalised device coordinates (NDC) are **left-handed**
//! (LHS): x right, y up, z *into* the screen — the course's "RHS avant la projection, LHS
//! après". The tests check it: the determinant of every OpenGL projection is negative (a
//! projective map's Jacobian has the sign of its matrix's determinant).
//!
//! Reversed-Z flips depth once more (near ↦ 1, far ↦ 0), so its NDC are right-handed again
//! and the depth test becomes `GREATER`.
//!
//! # Which matrix is which (all written out explicitly; the tests compare with glam)
//! | function | NDC z of near / far | glam 0.34 equivalent |
//! | --- | --- | --- |
//! | [`look_at`] | — | `glam::camera::rh::view::look_at_mat4` (GLM `lookAtRH`) |
//! | [`orthographic_gl`] | −1 / +1 | `camera::rh::proj::opengl::orthographic` (`glOrtho`) |
//! | [`perspective_gl`] | −1 / +1 | `camera::rh::proj::opengl::perspective` (`gluPerspective`, GLM `perspectiveRH_NO`) |
//! | [`perspective_reversed_z`] | 1 / 0 | `camera::rh::proj::directx::perspective` with near and far swapped; with `far = None`, `directx::perspective_infinite_reverse` |
//!
//! (glam 0.34 moved `Mat4::perspective_rh_gl` and friends into the `glam::camera` modules.)
//! Each has an f64 twin with the `_f64` suffix. Angles are in degrees where the parameter name
//! says `_deg`.
//!
//! # Depth
//! [`course_projection`] is the course's `T = [[1,0,0,0],[0,1,0,0],[0,0,a,b],[0,0,−1,0]]`,
//! with [`course_z_ndc`] `z_ndc = −a − b/z_eye`: the depth buffer stores a function of `1/z`.
//! [`depth_resolution`] gives the smallest distinguishable change of view depth `Δz(z)` for a
//! depth mapping (standard or reversed) and a storage (N-bit unorm or f32); see its docs for
//! the formulas (NUMERICS.md "Interpolation and depth").
//!
//! # Viewport: pixel centres
//! - [`viewport_course`] is the course's matrix
//!   `[[W/2,0,0,(W−1)/2],[0,H/2,0,(H−1)/2],[0,0,½,½],[0,0,0,1]]`: pixel `k` has its **centre at
//!   the integer `k`**; NDC `x = −1` maps to `−½` (the left edge of pixel 0) and `x = +1` to
//!   `W − ½` (the right edge of pixel `W−1`).
//! - [`viewport_gl`] is the OpenGL/Direct3D convention `x_w = (x_n + 1)·W/2`: NDC `−1 ↦ 0` and
//!   `+1 ↦ W` are pixel **edges** at integers, and pixel `k` has its **centre at `k + ½`**. This
//!   is the crate's framebuffer convention. The two differ by exactly half a pixel in x and y.

use glam::{DMat4, DVec3, DVec4, Mat4, Vec3, Vec4};

use crate::float::{sin_cos_deg, sin_cos_deg_f32, ulp};

/// Errors of camera construction: parameters that do not describe a camera or a frustum.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum CameraError {
    /// The eye coincides with the target, or `up` is (nearly) parallel to the view direction,
    /// so the view orientation is undetermined.
    #[error("degenerate view: eye equals target or up is parallel to the view direction")]
    DegenerateView,
    /// The frustum is empty or inverted; the message says which parameter.
    #[error("invalid frustum: {0}")]
    InvalidFrustum(&'static str),
    /// A parameter is NaN or infinite.
    #[error("non-finite camera parameter")]
    NonFinite,
    /// The parameters are valid but an entry of the matrix does not fit the float type (a
    /// field of view so small that `cot(fov/2)` overflows, an eye so far out that `−s·eye`
    /// does); the message says which entry.
    #[error("the matrix is not representable: {0} overflows")]
    Overflow(&'static str),
    /// A unorm depth format with a bit count outside `1..=32`.
    #[error("unorm depth storage needs 1 to 32 bits, got {bits}")]
    InvalidDepthBits {
        /// The bit count given.
        bits: u32,
    },
}

/// Generates the f32 and f64 twins of the camera matrices from one written-out body each.
macro_rules! camera_matrices {
    ($t:ty, $v3:ty, $v4:ty, $m4:ty, $sin_cos_deg:path,
     $look_at:ident, $ortho:ident, $persp:ident, $reversed:ident, $suffix:literal) => {
        #[doc = concat!("The right-handed view matrix", $suffix, " (GLM `lookAtRH`): the camera at `eye` looks at")]
        /// `target` with `up` (any length, not parallel to the view direction) as the up hint.
        ///
        /// With `f = normalize(target − eye)`, `s = normalize(f × up)`, `u = s × f`, the rows
        /// are `(s, −s·eye)`, `(u, −u·eye)`, `(−f, f·eye)`, `(0, 0, 0, 1)`: eye space has `+x =
        /// s` (right), `+y = u` (up) and looks down `−z`.
        ///
        /// # Errors
        /// [`CameraError::DegenerateView`] when `eye == target` or `up ∥ f` (the cross product
        /// is within its rounding bound of zero), [`CameraError::NonFinite`] for NaN/∞,
        /// [`CameraError::Overflow`] when the translation `−R·eye` does not fit the float type.
        /// Any view distance and any length of `up` are accepted (they are divided by their
        /// largest component before normalising).
        pub fn $look_at(eye: $v3, target: $v3, up: $v3) -> Result<$m4, CameraError> {
            if !(eye.is_finite() && target.is_finite() && up.is_finite()) {
                return Err(CameraError::NonFinite);
            }
            // target − eye overflows only for coordinates near MAX; halving both is exact and
            // keeps the direction.
            let mut dir = target - eye;
            if !dir.is_finite() {
                dir = target * 0.5 - eye * 0.5;
            }
            // Divide by the largest component before normalising, so that a view distance
            // beyond √MAX (1.8e19 in f32) does not overflow the squared length.
            let (dm, um) = (dir.abs().max_element(), up.abs().max_element());
            if dm == 0.0 || um == 0.0 {
                return Err(CameraError::DegenerateView);
            }
            let f = (dir / dm).normalize();
            let s = f.cross((up / um).normalize());
            // ‖f × up‖ = sin of the angle between unit vectors; below ~8 roundings it is noise.
            if s.length() <= 8.0 * <$t>::EPSILON {
                return Err(CameraError::DegenerateView);
            }
            let s = s.normalize();
            let u = s.cross(f);
            let t = <$v3>::new(-s.dot(eye), -u.dot(eye), f.dot(eye));
            if !t.is_finite() {
                return Err(CameraError::Overflow("the translation −R·eye"));
            }
            Ok(<$m4>::from_cols(
                <$v4>::new(s.x, u.x, -f.x, 0.0),
                <$v4>::new(s.y, u.y, -f.y, 0.0),
                <$v4>::new(s.z, u.z, -f.z, 0.0),
                t.extend(1.0),
            ))
        }

        #[doc = concat!("The OpenGL orthographic projection", $suffix, " (`glOrtho`): the box")]
        /// `[l, r] × [b, t] × [−far, −near]` of eye space to the NDC cube `[−1, 1]³`, near ↦ −1:
        /// `[[2/(r−l), 0, 0, −(r+l)/(r−l)], [0, 2/(t−b), 0, −(t+b)/(t−b)],
        /// [0, 0, −2/(f−n), −(f+n)/(f−n)], [0, 0, 0, 1]]`.
        ///
        /// # Errors
        /// [`CameraError::InvalidFrustum`] for `l == r`, `b == t` or `near == far`,
        /// [`CameraError::NonFinite`] for NaN/∞, [`CameraError::Overflow`] when an extent is
        /// so small that its scale overflows.
        pub fn $ortho(
            left: $t,
            right: $t,
            bottom: $t,
            top: $t,
            near: $t,
            far: $t,
        ) -> Result<$m4, CameraError> {
            if ![left, right, bottom, top, near, far].iter().all(|x| x.is_finite()) {
                return Err(CameraError::NonFinite);
            }
            if left == right || bottom == top {
                return Err(CameraError::InvalidFrustum("left == right or bottom == top"));
            }
            if near == far {
                return Err(CameraError::InvalidFrustum("near == far"));
            }
            // With half-extents (r − l)/2 = r/2 − l/2, which cannot overflow for finite
            // input (halving is exact for normal numbers): 2/(r − l) = 1/(r/2 − l/2) and
            // (r + l)/(r − l) = (r/2 + l/2)/(r/2 − l/2).
            let half = |lo: $t, hi: $t| (hi * 0.5 - lo * 0.5, hi * 0.5 + lo * 0.5);
            let ((hw, cw), (hh, ch), (hd, cd)) =
                (half(left, right), half(bottom, top), half(near, far));
            let m = <$m4>::from_cols(
                <$v4>::new(1.0 / hw, 0.0, 0.0, 0.0),
                <$v4>::new(0.0, 1.0 / hh, 0.0, 0.0),
                <$v4>::new(0.0, 0.0, -1.0 / hd, 0.0),
                <$v4>::new(-cw / hw, -ch / hh, -cd / hd, 1.0),
            );
            if !m.is_finite() {
                return Err(CameraError::Overflow("a scale 2/(r − l), 2/(t − b) or 2/(f − n)"));
            }
            Ok(m)
        }

        #[doc = concat!("The OpenGL perspective projection", $suffix, " (`gluPerspective`): NDC z ∈ [−1, 1],")]
        /// near ↦ −1, far ↦ +1. With `c = cot(fov_y/2)`:
        /// `[[c/aspect, 0, 0, 0], [0, c, 0, 0], [0, 0, (f+n)/(n−f), 2fn/(n−f)], [0, 0, −1, 0]]`,
        /// i.e. the course's `T` with `a = (f+n)/(n−f)`, `b = 2fn/(n−f)` after the x/y scale.
        ///
        /// # Errors
        /// [`CameraError::InvalidFrustum`] unless `0 < fov_y_deg < 180`, `aspect > 0` and
        /// `0 < near < far`; [`CameraError::NonFinite`] for NaN/∞; [`CameraError::Overflow`]
        /// when `cot(fov/2)/aspect` overflows (a field of view or aspect ratio near zero).
        pub fn $persp(fov_y_deg: $t, aspect: $t, near: $t, far: $t) -> Result<$m4, CameraError> {
            if ![fov_y_deg, aspect, near, far].iter().all(|x| x.is_finite()) {
                return Err(CameraError::NonFinite);
            }
            check_perspective(f64::from(fov_y_deg), f64::from(aspect), f64::from(near))?;
            if far <= near {
                return Err(CameraError::InvalidFrustum("far must exceed near"));
            }
            // cot(fov/2) from the exact-degree sine and cosine (exact at fov = 90°).
            let (s, c) = $sin_cos_deg(0.5 * fov_y_deg);
            let cot = c / s;
            // n − f cannot overflow (0 < n < f), but f + n and 2fn can while the entries are
            // of order 1 and n: then they are rearranged so that no intermediate exceeds the
            // entries, (f + n)/(n − f) = f/(n − f) + n/(n − f) and 2fn/(n − f) = 2n·(f/(n − f)).
            // The direct forms are kept otherwise (fewer roundings, and bit-identical to
            // [`gl_depth_coefficients`]).
            let range = near - far;
            let (zz, tz) = ((far + near) / range, 2.0 * far * near / range);
            let zz = if zz.is_finite() { zz } else { far / range + near / range };
            let tz = if tz.is_finite() { tz } else { 2.0 * near * (far / range) };
            let m = <$m4>::from_cols(
                <$v4>::new(cot / aspect, 0.0, 0.0, 0.0),
                <$v4>::new(0.0, cot, 0.0, 0.0),
                <$v4>::new(0.0, 0.0, zz, -1.0),
                <$v4>::new(0.0, 0.0, tz, 0.0),
            );
            if !m.is_finite() {
                return Err(CameraError::Overflow("cot(fov/2)/aspect or 2fn/(n − f)"));
            }
            Ok(m)
        }

        #[doc = concat!("The reversed-Z perspective projection", $suffix, ": NDC z ∈ [0, 1] with near ↦ 1 and")]
        /// far ↦ 0 (or `far = None`: the infinite far plane, `z_ndc = near/(−z_eye)` ↦ 0 at
        /// infinity). Finite: `z_clip = n/(f−n)·z_eye + fn/(f−n)`; infinite: `z_clip = n`;
        /// both with `w_clip = −z_eye`. In f32 this stores depth where floats are dense
        /// (near 0) for the far objects that need it (Reed, "Depth Precision Visualized").
        ///
        /// # Errors
        /// As the OpenGL perspective, and `far` must exceed `near` when given.
        pub fn $reversed(
            fov_y_deg: $t,
            aspect: $t,
            near: $t,
            far: Option<$t>,
        ) -> Result<$m4, CameraError> {
            if ![fov_y_deg, aspect, near, far.unwrap_or(1.0)].iter().all(|x| x.is_finite()) {
                return Err(CameraError::NonFinite);
            }
            check_perspective(f64::from(fov_y_deg), f64::from(aspect), f64::from(near))?;
            let (s, c) = $sin_cos_deg(0.5 * fov_y_deg);
            let cot = c / s;
            let (zz, tz) = match far {
                None => (0.0, near),
                Some(far) if far > near => {
                    // fn/(f − n), rearranged as n·(f/(f − n)) when the product fn overflows.
                    let range = far - near;
                    let tz = far * near / range;
                    (
                        near / range,
                        if tz.is_finite() {
                            tz
                        } else {
                            near * (far / range)
                        },
                    )
                }
                Some(_) => return Err(CameraError::InvalidFrustum("far must exceed near")),
            };
            let m = <$m4>::from_cols(
                <$v4>::new(cot / aspect, 0.0, 0.0, 0.0),
                <$v4>::new(0.0, cot, 0.0, 0.0),
                <$v4>::new(0.0, 0.0, zz, -1.0),
                <$v4>::new(0.0, 0.0, tz, 0.0),
            );
            if !m.is_finite() {
                return Err(CameraError::Overflow("cot(fov/2)/aspect or fn/(f − n)"));
            }
            Ok(m)
        }
    };
}

/// The checks shared by the perspective projections.
fn check_perspective(fov_y_deg: f64, aspect: f64, near: f64) -> Result<(), CameraError> {
    if !(fov_y_deg > 0.0 && fov_y_deg < 180.0) {
        return Err(CameraError::InvalidFrustum("fov_y_deg must be in (0, 180)"));
    }
    if aspect <= 0.0 {
        return Err(CameraError::InvalidFrustum("aspect must be positive"));
    }
    if near <= 0.0 {
        return Err(CameraError::InvalidFrustum("near must be positive"));
    }
    Ok(())
}

camera_matrices!(
    f32,
    Vec3,
    Vec4,
    Mat4,
    sin_cos_deg_f32,
    look_at,
    orthographic_gl,
    perspective_gl,
    perspective_reversed_z,
    " (f32)"
);
camera_matrices!(
    f64,
    DVec3,
    DVec4,
    DMat4,
    sin_cos_deg,
    look_at_f64,
    orthographic_gl_f64,
    perspective_gl_f64,
    perspective_reversed_z_f64,
    " (f64)"
);

/// The course's simple projective example ("LA PRÉCISION DU TEST DE PROFONDEUR"):
/// `T = [[1,0,0,0],[0,1,0,0],[0,0,a,b],[0,0,−1,0]]`, so `(x, y, z, 1) ↦ (x, y, a·z + b, −z)`.
pub fn course_projection(a: f64, b: f64) -> DMat4 {
    DMat4::from_cols(
        DVec4::X,
        DVec4::Y,
        DVec4::new(0.0, 0.0, a, -1.0),
        DVec4::new(0.0, 0.0, b, 0.0),
    )
}

/// The depth the course derives from [`course_projection`]:
/// `z_ndc = (a·z_eye + b)/(−z_eye) = −a − b/z_eye`, an affine function of `1/z_eye` ("le
/// tampon de profondeur stocke 1/z à la place de z").
pub fn course_z_ndc(a: f64, b: f64, z_eye: f64) -> f64 {
    -a - b / z_eye
}

/// The OpenGL values of the course's `a` and `b` for near `n` and far `f` (positive
/// distances): `a = (f+n)/(n−f)`, `b = 2fn/(n−f)`, so that `z_eye = −n ↦ −1` and `−f ↦ +1`.
pub fn gl_depth_coefficients(near: f64, far: f64) -> (f64, f64) {
    // As in the perspective matrix: rearranged only when f + n or 2fn overflows.
    let range = near - far;
    let (a, b) = ((far + near) / range, 2.0 * far * near / range);
    (
        if a.is_finite() {
            a
        } else {
            far / range + near / range
        },
        if b.is_finite() {
            b
        } else {
            2.0 * near * (far / range)
        },
    )
}

/// How window depth `d ∈ [0, 1]` depends on the view distance `z > 0` (`z = −z_eye`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthMapping {
    /// OpenGL/D3D standard: `d = f(z − n)/(z(f − n))` (near ↦ 0, far ↦ 1); with an infinite far
    /// plane `d = 1 − n/z`. (OpenGL's `(z_ndc + 1)/2` of [`perspective_gl`] is this `d`.)
    Standard,
    /// Reversed-Z: `d = n(f − z)/(z(f − n))` (near ↦ 1, far ↦ 0); with an infinite far plane
    /// `d = n/z`. This is the `z_ndc` of [`perspective_reversed_z`].
    Reversed,
}

/// How window depth is stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum DepthStorage {
    /// An N-bit unsigned normalised integer: `2^N − 1` equal steps over `[0, 1]`.
    Unorm {
        /// The number of bits (16, 24, 32; anything in `1..=32` is accepted by
        /// [`depth_resolution_checked`]).
        bits: u32,
    },
    /// An IEEE f32: the step is the ulp of the stored value.
    F32,
}

/// The window depth `d(z)` of view distance `z > 0` for a mapping; `far = None` is the
/// infinite far plane.
pub fn window_depth(mapping: DepthMapping, z: f64, near: f64, far: Option<f64>) -> f64 {
    match (mapping, far) {
        (DepthMapping::Standard, Some(f)) => f * (z - near) / (z * (f - near)),
        (DepthMapping::Standard, None) => 1.0 - near / z,
        (DepthMapping::Reversed, Some(f)) => near * (f - z) / (z * (f - near)),
        (DepthMapping::Reversed, None) => near / z,
    }
}

/// The inverse of [`window_depth`]: the view distance whose window depth is `d`.
pub fn view_distance(mapping: DepthMapping, d: f64, near: f64, far: Option<f64>) -> f64 {
    match (mapping, far) {
        (DepthMapping::Standard, Some(f)) => f * near / (f - d * (f - near)),
        (DepthMapping::Standard, None) => near / (1.0 - d),
        (DepthMapping::Reversed, Some(f)) => f * near / (near + d * (f - near)),
        (DepthMapping::Reversed, None) => near / d,
    }
}

/// The depth resolution `Δz(z)`: the change of view distance that moves the stored depth by
/// one step, to first order `Δz = step(d)/|dd/dz|` with `|dd/dz| = f·n/((f − n)·z²)` (finite far)
/// or `n/z²` (infinite far), for both mappings.
///
/// - Unorm, N bits: `step = 1/(2^N − 1)`, so `Δz = z²(f − n)/(f·n·(2^N − 1)) ≈ z²/(n·2^N)` for
///   `f ≫ n` — the source of the "f/n < 1000 for 24 bits" rule of thumb.
/// - f32 standard: `step = ulp(d)`, and since `d → 1` for far objects, `ulp(d) = 2⁻²⁴`: the same
///   as 24-bit unorm, nothing gained.
/// - f32 reversed: `d ≈ n/z` and `ulp(d) ∈ [d·2⁻²⁴, d·2⁻²³]`, so `Δz ∈ [z·2⁻²⁴, z·2⁻²³]`:
///   a constant *relative* resolution, independent of `n`.
///
/// Example (NUMERICS.md): `n = 0.1`, `z = 100`: 24-bit unorm 6.0e-3, f32 reversed 1.2e-5.
///
/// A unorm storage with a bit count outside `1..=32` has no resolution: the result is NaN
/// (use [`depth_resolution_checked`] for a typed error).
pub fn depth_resolution(
    mapping: DepthMapping,
    storage: DepthStorage,
    z: f64,
    near: f64,
    far: Option<f64>,
) -> f64 {
    depth_resolution_checked(mapping, storage, z, near, far).unwrap_or(f64::NAN)
}

/// [`depth_resolution`], with an invalid storage reported as an error.
///
/// # Errors
/// [`CameraError::InvalidDepthBits`] for `DepthStorage::Unorm { bits }` with `bits` outside
/// `1..=32` (0 bits has no steps; past 32 no depth buffer exists, and the bit count would no
/// longer fit the exponent arithmetic).
pub fn depth_resolution_checked(
    mapping: DepthMapping,
    storage: DepthStorage,
    z: f64,
    near: f64,
    far: Option<f64>,
) -> Result<f64, CameraError> {
    let slope = match far {
        Some(f) => f * near / ((f - near) * z * z),
        None => near / (z * z),
    };
    let step = match storage {
        DepthStorage::Unorm { bits } if (1..=32).contains(&bits) => {
            1.0 / (2f64.powi(bits as i32) - 1.0)
        }
        DepthStorage::Unorm { bits } => return Err(CameraError::InvalidDepthBits { bits }),
        DepthStorage::F32 => f64::from(ulp(window_depth(mapping, z, near, far) as f32)),
    };
    Ok(step / slope)
}

/// Whether a viewport maps NDC depth `[−1, 1]` (OpenGL default) or `[0, 1]` (reversed-Z,
/// `glClipControl(…, GL_ZERO_TO_ONE)`, Direct3D) to window depth `[0, 1]`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ClipDepth {
    /// NDC z ∈ [−1, 1]: `z_w = (z_n + 1)/2`.
    NegOneToOne,
    /// NDC z ∈ [0, 1]: `z_w = z_n`.
    ZeroToOne,
}

/// The course's viewport matrix ("LA MATRICE DE LA FENÊTRE"):
/// `[[W/2, 0, 0, (W−1)/2], [0, H/2, 0, (H−1)/2], [0, 0, ½, ½], [0, 0, 0, 1]]`.
///
/// Pixel centres are at **integers**: NDC `x = −1 ↦ −½` (left edge of pixel 0), `x = +1 ↦ W − ½`
/// (right edge of pixel `W − 1`), and the centre of pixel `k` is NDC `(2k + 1)/W − 1`. Depth
/// `[−1, 1] ↦ [0, 1]`.
///
/// # Errors
/// [`CameraError::NonFinite`] for NaN/∞, [`CameraError::InvalidFrustum`] unless
/// `width, height > 0`.
pub fn viewport_course(width: f64, height: f64) -> Result<DMat4, CameraError> {
    check_viewport(0.0, 0.0, width, height)?;
    Ok(DMat4::from_cols(
        DVec4::new(width / 2.0, 0.0, 0.0, 0.0),
        DVec4::new(0.0, height / 2.0, 0.0, 0.0),
        DVec4::new(0.0, 0.0, 0.5, 0.0),
        DVec4::new((width - 1.0) / 2.0, (height - 1.0) / 2.0, 0.5, 1.0),
    ))
}

/// The checks shared by the viewports: finite numbers and a non-empty rectangle.
fn check_viewport(x0: f64, y0: f64, width: f64, height: f64) -> Result<(), CameraError> {
    if ![x0, y0, width, height].iter().all(|x| x.is_finite()) {
        return Err(CameraError::NonFinite);
    }
    if !(width > 0.0 && height > 0.0) {
        return Err(CameraError::InvalidFrustum(
            "viewport width and height must be positive",
        ));
    }
    Ok(())
}

/// The OpenGL/Direct3D viewport `x_w = (x_n + 1)·W/2 + x0`, `y_w = (y_n + 1)·H/2 + y0`: pixel
/// **edges** at integers (NDC `−1 ↦ x0`, `+1 ↦ x0 + W`) and the centre of pixel `k` at `k + ½`,
/// the crate's framebuffer convention. Depth per [`ClipDepth`].
///
/// # Errors
/// [`CameraError::NonFinite`] for NaN/∞ (or an offset so large that `x0 + W/2` overflows),
/// [`CameraError::InvalidFrustum`] unless `width, height > 0`.
pub fn viewport_gl(
    x0: f64,
    y0: f64,
    width: f64,
    height: f64,
    depth: ClipDepth,
) -> Result<DMat4, CameraError> {
    check_viewport(x0, y0, width, height)?;
    let (zs, zt) = match depth {
        ClipDepth::NegOneToOne => (0.5, 0.5),
        ClipDepth::ZeroToOne => (1.0, 0.0),
    };
    let m = DMat4::from_cols(
        DVec4::new(width / 2.0, 0.0, 0.0, 0.0),
        DVec4::new(0.0, height / 2.0, 0.0, 0.0),
        DVec4::new(0.0, 0.0, zs, 0.0),
        DVec4::new(x0 + width / 2.0, y0 + height / 2.0, zt, 1.0),
    );
    if m.is_finite() {
        Ok(m)
    } else {
        Err(CameraError::NonFinite)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::float::{next_up, ulp_f64, ulps_between};
    use glam::Mat3;

    /// The largest difference in ulps between two f32 matrices.
    fn max_ulps(a: Mat4, b: Mat4) -> u32 {
        a.to_cols_array()
            .iter()
            .zip(b.to_cols_array())
            .map(|(x, y)| ulps_between(*x, y))
            .max()
            .unwrap_or(0)
    }

    /// Largest absolute entry difference of two f64 matrices.
    fn max_diff(a: DMat4, b: DMat4) -> f64 {
        (a - b)
            .abs()
            .to_cols_array()
            .into_iter()
            .fold(0.0, f64::max)
    }

    #[test]
    fn look_at_matches_glam() {
        let cases = [
            (Vec3::new(1.0, 2.0, 3.0), Vec3::ZERO, Vec3::Y),
            (
                Vec3::new(-4.0, 0.5, 7.0),
                Vec3::new(1.0, 1.0, -2.0),
                Vec3::new(0.1, 1.0, 0.2),
            ),
            (Vec3::new(0.0, 10.0, 0.0), Vec3::new(0.0, 0.0, 0.5), Vec3::Z),
        ];
        for (eye, target, up) in cases {
            let ours = look_at(eye, target, up).unwrap_or(Mat4::NAN);
            let theirs = glam::camera::rh::view::look_at_mat4(eye, target, up.normalize());
            // Same formula, but we normalise `up` before the cross product and glam after:
            // a few roundings apart on entries ≤ ~10, i.e. ≤ 4 ulps of 10 absolute.
            let diff = (ours - theirs)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f32::max);
            assert!(diff <= 4.0 * ulp(10.0), "{diff}");
            let ours64 =
                look_at_f64(eye.as_dvec3(), target.as_dvec3(), up.as_dvec3()).unwrap_or(DMat4::NAN);
            let theirs64 = glam::dcamera::rh::view::look_at_mat4(
                eye.as_dvec3(),
                target.as_dvec3(),
                up.as_dvec3().normalize(),
            );
            // In f64 the same few roundings on entries and coordinates ≤ ~10 (|eye| ≤ 8.1,
            // |target − eye| ≤ 10.3): 4 ulps of 10 (7.1e-15) bounds all of the checks below.
            // Measured: matrices 1 ulp of 10 apart (1.8e-15), the eye's image exactly 0, the
            // target's x, y ≤ 1.1e-16.
            let tol = 4.0 * ulp_f64(10.0);
            assert!(max_diff(ours64, theirs64) <= tol);
            // The eye maps to the origin and the target onto the −z axis.
            let e = ours64.transform_point3(eye.as_dvec3());
            assert!(e.length() <= tol);
            let t = ours64.transform_point3(target.as_dvec3());
            assert!(t.x.abs() <= tol && t.y.abs() <= tol && t.z < 0.0);
        }
    }

    #[test]
    fn look_at_degenerate_is_error() {
        assert_eq!(
            look_at(Vec3::ONE, Vec3::ONE, Vec3::Y),
            Err(CameraError::DegenerateView)
        );
        assert_eq!(
            look_at(Vec3::ZERO, Vec3::Y * 5.0, Vec3::Y),
            Err(CameraError::DegenerateView)
        );
        assert_eq!(
            look_at(Vec3::ZERO, Vec3::X, Vec3::ZERO),
            Err(CameraError::DegenerateView)
        );
        assert_eq!(
            look_at(Vec3::NAN, Vec3::X, Vec3::Y),
            Err(CameraError::NonFinite)
        );
        assert_eq!(
            look_at_f64(DVec3::ZERO, -DVec3::Z, DVec3::Z * 2.0),
            Err(CameraError::DegenerateView)
        );
    }

    #[test]
    fn orthographic_matches_glam_and_maps_box() {
        let (l, r, b, t, n, f) = (-2.0f32, 3.0, -1.0, 1.5, 0.5, 20.0);
        let ours = orthographic_gl(l, r, b, t, n, f).unwrap_or(Mat4::NAN);
        let theirs = glam::camera::rh::proj::opengl::orthographic(l, r, b, t, n, f);
        // Written as −(r+l)/w where glam multiplies by 1/w: one rounding apart per entry.
        assert!(max_ulps(ours, theirs) <= 1);
        let ours64 = orthographic_gl_f64(-2.0, 3.0, -1.0, 1.5, 0.5, 20.0).unwrap_or(DMat4::NAN);
        // Box corners to the NDC cube: (l, b, −n) ↦ (−1, −1, −1) and (r, t, −f) ↦ (1, 1, 1).
        let lo = ours64.transform_point3(DVec3::new(-2.0, -1.0, -0.5));
        let hi = ours64.transform_point3(DVec3::new(3.0, 1.5, -20.0));
        assert!((lo + DVec3::ONE).length() < 1e-15 && (hi - DVec3::ONE).length() < 1e-15);
        assert!(matches!(
            orthographic_gl(1.0, 1.0, 0.0, 1.0, 0.0, 1.0),
            Err(CameraError::InvalidFrustum(_))
        ));
        assert!(matches!(
            orthographic_gl_f64(0.0, 1.0, 0.0, 1.0, 2.0, 2.0),
            Err(CameraError::InvalidFrustum(_))
        ));
    }

    #[test]
    fn perspective_gl_matches_glam_and_maps_planes() {
        for (fov, aspect, n, f) in [
            (60.0f32, 1.5f32, 0.1f32, 100.0f32),
            (90.0, 1.0, 1.0, 10.0),
            (25.0, 0.75, 0.01, 1e4),
        ] {
            let ours = perspective_gl(fov, aspect, n, f).unwrap_or(Mat4::NAN);
            let theirs =
                glam::camera::rh::proj::opengl::perspective(fov.to_radians(), aspect, n, f);
            // glam goes through radians and sin_cos of f32; we through exact degrees: the cot
            // entries differ by a few ulps, the depth entries by a couple of roundings.
            assert!(
                max_ulps(ours, theirs) <= 4,
                "{fov}: {}",
                max_ulps(ours, theirs)
            );
            let m = perspective_gl_f64(
                f64::from(fov),
                f64::from(aspect),
                f64::from(n),
                f64::from(f),
            )
            .unwrap_or(DMat4::NAN);
            let theirs64 = glam::dcamera::rh::proj::opengl::perspective(
                f64::from(fov).to_radians(),
                f64::from(aspect),
                f64::from(n),
                f64::from(f),
            );
            // glam's cot goes through the radian conversion: an argument error of 2u·x becomes
            // a relative error of 2u·x/(sin x·cos x) ≤ 2u·π/2 for half-angles x ≤ 45°, plus its
            // own tan's rounding: a few ε relative to the largest entry. Measured: at most
            // 1.16 ε·max; asserted 8 ε·max.
            assert!(max_diff(m, theirs64) <= 8.0 * f64::EPSILON * max_diff(m, DMat4::ZERO));
            // Near and far planes to NDC z = −1 and +1. z_ndc = (A·z + B)/(−z) with A and B
            // three roundings each; at z = −f the two terms are ≈ f and ≈ 2n (no cancellation),
            // at z = −n they are ≈ n and ≈ −2n (cancellation by a factor 3): at most ~5 ε.
            // Measured: 0 at the near plane, ≤ 1 ε at the far one; asserted 8 ε.
            let zn = m.project_point3(DVec3::new(0.0, 0.0, -f64::from(n))).z;
            let zf = m.project_point3(DVec3::new(0.0, 0.0, -f64::from(f))).z;
            assert!(
                (zn + 1.0).abs() <= 8.0 * f64::EPSILON && (zf - 1.0).abs() <= 8.0 * f64::EPSILON,
                "{zn} {zf}"
            );
        }
        // fov = 90°: cot(45°) = 1 exactly, thanks to exact degree reduction.
        let m = perspective_gl(90.0, 1.0, 1.0, 10.0).unwrap_or(Mat4::NAN);
        assert_eq!((m.x_axis.x, m.y_axis.y), (1.0, 1.0));
        for bad in [
            (0.0, 1.0, 1.0, 2.0),
            (180.0, 1.0, 1.0, 2.0),
            (60.0, 0.0, 1.0, 2.0),
            (60.0, 1.0, 0.0, 2.0),
            (60.0, 1.0, 2.0, 1.0),
        ] {
            assert!(
                matches!(
                    perspective_gl_f64(bad.0, bad.1, bad.2, bad.3),
                    Err(CameraError::InvalidFrustum(_))
                ),
                "{bad:?}"
            );
        }
        assert_eq!(
            perspective_gl(f32::NAN, 1.0, 1.0, 2.0),
            Err(CameraError::NonFinite)
        );
    }

    #[test]
    fn perspective_reversed_z_matches_glam() {
        let (fov, aspect, n, f) = (70.0f32, 16.0 / 9.0, 0.1f32, 500.0f32);
        let inf = perspective_reversed_z(fov, aspect, n, None).unwrap_or(Mat4::NAN);
        let theirs = glam::camera::rh::proj::directx::perspective_infinite_reverse(
            fov.to_radians(),
            aspect,
            n,
        );
        assert!(max_ulps(inf, theirs) <= 4);
        // The finite reversed projection is D3D's [0, 1] projection with near and far swapped.
        let fin = perspective_reversed_z(fov, aspect, n, Some(f)).unwrap_or(Mat4::NAN);
        let swapped = glam::camera::rh::proj::directx::perspective(fov.to_radians(), aspect, f, n);
        assert!(max_ulps(fin, swapped) <= 4, "{}", max_ulps(fin, swapped));
        // near ↦ 1, far ↦ 0, infinity ↦ 0.
        let m =
            perspective_reversed_z_f64(70.0, 16.0 / 9.0, 0.1, Some(500.0)).unwrap_or(DMat4::NAN);
        // Near: (n/(f−n)·z + fn/(f−n))/(−z) ≈ 1 from terms ≤ 0.1 with ~4 roundings: 4 ε. Far:
        // the two terms ≈ 0.1 cancel exactly in exact arithmetic, leaving their rounding
        // (≤ 4 ε·0.1) divided by 500. Measured: 0 and 2.8e-20; asserted those bounds.
        assert!((m.project_point3(DVec3::new(0.0, 0.0, -0.1)).z - 1.0).abs() <= 4.0 * f64::EPSILON);
        assert!(
            m.project_point3(DVec3::new(0.0, 0.0, -500.0)).z.abs()
                <= 4.0 * f64::EPSILON * 0.1 / 500.0
        );
        let mi = perspective_reversed_z_f64(70.0, 16.0 / 9.0, 0.1, None).unwrap_or(DMat4::NAN);
        assert_eq!(mi.project_point3(DVec3::new(0.0, 0.0, -0.1)).z, 1.0);
        assert_eq!((mi * DVec4::new(0.0, 0.0, -1.0, 0.0)).z, 0.0);
        assert!(matches!(
            perspective_reversed_z(60.0, 1.0, 1.0, Some(0.5)),
            Err(CameraError::InvalidFrustum(_))
        ));
    }

    #[test]
    fn projections_flip_handedness() {
        // RHS before the projection, LHS after: the Jacobian of p ↦ (Mp)_xyz/(Mp)_w has the
        // sign of det M (it equals det M / w⁴), negative for the OpenGL projections. Reversed-Z
        // flips depth once more and is right-handed again.
        let gl = perspective_gl_f64(60.0, 1.0, 0.1, 10.0).unwrap_or(DMat4::NAN);
        let ortho = orthographic_gl_f64(-1.0, 1.0, -1.0, 1.0, 0.1, 10.0).unwrap_or(DMat4::NAN);
        let rev = perspective_reversed_z_f64(60.0, 1.0, 0.1, Some(10.0)).unwrap_or(DMat4::NAN);
        assert!(gl.determinant() < 0.0);
        assert!(ortho.determinant() < 0.0);
        assert!(rev.determinant() > 0.0);
        // The same by finite differences at a point inside the frustum: the images of +x, +y
        // and −z_eye (into the screen) steps form a right-handed triple (x, y, depth) in NDC for
        // GL, i.e. +z_ndc points away from the viewer.
        let p = DVec3::new(0.1, -0.2, -3.0);
        let h = 1e-6;
        let q = gl.project_point3(p);
        let dz = gl.project_point3(p - DVec3::Z * h) - q;
        assert!(dz.z > 0.0, "moving away from the eye increases GL depth");
        let rq = rev.project_point3(p);
        assert!((rev.project_point3(p - DVec3::Z * h) - rq).z < 0.0);
    }

    #[test]
    fn course_projection_depth_formula() {
        let (a, b) = gl_depth_coefficients(0.5, 50.0);
        let t = course_projection(a, b);
        for z_eye in [-0.5, -1.0, -3.7, -20.0, -50.0] {
            let via_matrix = t.project_point3(DVec3::new(0.3, -0.2, z_eye)).z;
            let formula = course_z_ndc(a, b, z_eye);
            // Two different orders of the same 3 operations: a few ulps of values ≤ |a| + 1.
            assert!((via_matrix - formula).abs() < 8.0 * f64::EPSILON * (a.abs() + 1.0));
        }
        // −a − b/z from terms ≤ 2.03 in size (a ≈ −1.02, b/z ≈ 2.02 at z = −½), each a few
        // roundings (a, b three each, the quotient and the sum one more): ≤ 8 ε. Measured: 1 ε
        // and ½ ε.
        assert!((course_z_ndc(a, b, -0.5) + 1.0).abs() <= 8.0 * f64::EPSILON);
        assert!((course_z_ndc(a, b, -50.0) - 1.0).abs() <= 8.0 * f64::EPSILON);
        // The z row of the GL perspective is the course's (a, b).
        let gl = perspective_gl_f64(60.0, 1.0, 0.5, 50.0).unwrap_or(DMat4::NAN);
        assert_eq!((gl.z_axis.z, gl.w_axis.z, gl.z_axis.w), (a, b, -1.0));
    }

    #[test]
    fn window_depth_round_trips_and_matches_projections() {
        let (n, f) = (0.1, 100.0);
        let gl = perspective_gl_f64(60.0, 1.0, n, f).unwrap_or(DMat4::NAN);
        let rev = perspective_reversed_z_f64(60.0, 1.0, n, Some(f)).unwrap_or(DMat4::NAN);
        for z in [0.1, 0.5, 3.0, 42.0, 100.0] {
            let p = DVec3::new(0.0, 0.0, -z);
            let d_gl = (gl.project_point3(p).z + 1.0) / 2.0;
            let d_rev = rev.project_point3(p).z;
            // Closed form against the matrix route: depths ≤ 1 computed from terms of size ≤ ~3
            // with a handful of roundings each way: ≤ 8 ε. Measured: ≤ ½ ε.
            let tol = 8.0 * f64::EPSILON;
            assert!((window_depth(DepthMapping::Standard, z, n, Some(f)) - d_gl).abs() <= tol);
            assert!((window_depth(DepthMapping::Reversed, z, n, Some(f)) - d_rev).abs() <= tol);
            for mapping in [DepthMapping::Standard, DepthMapping::Reversed] {
                for far in [Some(f), None] {
                    let d = window_depth(mapping, z, n, far);
                    let back = view_distance(mapping, d, n, far);
                    // Condition of z(d) grows like z/n at the far end: 1e-12 relative covers
                    // z/n ≤ 1000 times a few ulps.
                    assert!((back - z).abs() <= 1e-12 * z, "{mapping:?} {far:?} {z}");
                }
            }
        }
    }

    #[test]
    fn depth_resolution_numerics_md_example() {
        // NUMERICS.md: n = 0.1, z = 100: 24-bit unorm ≈ 6e-3, f32 reversed ≈ 1.2e-5.
        let unorm = depth_resolution(
            DepthMapping::Standard,
            DepthStorage::Unorm { bits: 24 },
            100.0,
            0.1,
            None,
        );
        assert!((unorm - 100.0 * 100.0 / (0.1 * 2f64.powi(24))).abs() < 1e-3 * unorm);
        assert!((5.9e-3..6.0e-3).contains(&unorm), "{unorm}");
        let rev = depth_resolution(DepthMapping::Reversed, DepthStorage::F32, 100.0, 0.1, None);
        assert!((1.1e-5..1.2e-5).contains(&rev), "{rev}");
        // f32 reversed: Δz ∈ [z·2⁻²⁴, z·2⁻²³] at every depth, whatever n.
        for near in [1e-3, 0.1, 1.0] {
            for z in [1.0, 7.5, 100.0, 1e4] {
                let r = depth_resolution(DepthMapping::Reversed, DepthStorage::F32, z, near, None);
                assert!(
                    r >= z * 2f64.powi(-24) * (1.0 - 1e-9)
                        && r <= z * 2f64.powi(-23) * (1.0 + 1e-9),
                    "{near} {z} {r}"
                );
            }
        }
        // f32 standard is no better than 24-bit unorm once d ≥ ½ (ulp(d) = 2⁻²⁴ there).
        let s = depth_resolution(
            DepthMapping::Standard,
            DepthStorage::F32,
            100.0,
            0.1,
            Some(1000.0),
        );
        let u = depth_resolution(
            DepthMapping::Standard,
            DepthStorage::Unorm { bits: 24 },
            100.0,
            0.1,
            Some(1000.0),
        );
        assert!((s / u - 1.0).abs() < 1e-6, "{s} {u}");
    }

    #[test]
    fn depth_resolution_matches_stepping_codes() {
        // Direct evaluation: the distance between the view depths of two consecutive stored
        // codes around z, against the first-order formula. Their ratio differs from 1 by the
        // second-order term ~Δz/z, below 1% here.
        let (n, f) = (0.1, 1000.0);
        for z in [0.5, 5.0, 50.0, 500.0] {
            for bits in [16u32, 24] {
                let steps = 2f64.powi(bits as i32) - 1.0;
                let k = (window_depth(DepthMapping::Standard, z, n, Some(f)) * steps).floor();
                let z0 = view_distance(DepthMapping::Standard, k / steps, n, Some(f));
                let z1 = view_distance(DepthMapping::Standard, (k + 1.0) / steps, n, Some(f));
                let formula = depth_resolution(
                    DepthMapping::Standard,
                    DepthStorage::Unorm { bits },
                    z,
                    n,
                    Some(f),
                );
                let stepped = z1 - z0;
                if formula < 0.01 * z {
                    assert!(
                        (stepped / formula - 1.0).abs() < 0.01,
                        "{bits} {z}: {stepped} vs {formula}"
                    );
                }
            }
            for mapping in [DepthMapping::Standard, DepthMapping::Reversed] {
                let d = window_depth(mapping, z, n, Some(f)) as f32;
                let z0 = view_distance(mapping, f64::from(d), n, Some(f));
                let z1 = view_distance(mapping, f64::from(next_up(d)), n, Some(f));
                let formula = depth_resolution(mapping, DepthStorage::F32, z, n, Some(f));
                let stepped = (z1 - z0).abs();
                assert!(
                    (stepped / formula - 1.0).abs() < 0.01,
                    "{mapping:?} {z}: {stepped} vs {formula}"
                );
            }
        }
    }

    #[test]
    fn viewport_course_pixel_centres_at_integers() {
        let (w, h) = (8.0, 6.0);
        let m = viewport_course(w, h).unwrap_or(DMat4::NAN);
        // Rows as printed on the slide.
        assert_eq!(m.row(0), DVec4::new(4.0, 0.0, 0.0, 3.5));
        assert_eq!(m.row(1), DVec4::new(0.0, 3.0, 0.0, 2.5));
        assert_eq!(m.row(2), DVec4::new(0.0, 0.0, 0.5, 0.5));
        assert_eq!(m.row(3), DVec4::W);
        // NDC corners to the outer pixel edges −½ and W − ½; depth [−1, 1] ↦ [0, 1].
        assert_eq!(
            m.transform_point3(DVec3::new(-1.0, -1.0, -1.0)),
            DVec3::new(-0.5, -0.5, 0.0)
        );
        assert_eq!(
            m.transform_point3(DVec3::new(1.0, 1.0, 1.0)),
            DVec3::new(w - 0.5, h - 0.5, 1.0)
        );
        // The centre of pixel k is NDC (2k + 1)/W − 1 and lands on the integer k.
        for k in 0..8 {
            let xn = (2.0 * f64::from(k) + 1.0) / w - 1.0;
            assert_eq!(m.transform_point3(DVec3::new(xn, 0.0, 0.0)).x, f64::from(k));
        }
    }

    #[test]
    fn viewport_gl_pixel_centres_at_half_integers() {
        let (w, h) = (8.0, 6.0);
        let m = viewport_gl(0.0, 0.0, w, h, ClipDepth::NegOneToOne).unwrap_or(DMat4::NAN);
        assert_eq!(
            m.transform_point3(DVec3::new(-1.0, -1.0, -1.0)),
            DVec3::new(0.0, 0.0, 0.0)
        );
        assert_eq!(
            m.transform_point3(DVec3::new(1.0, 1.0, 1.0)),
            DVec3::new(w, h, 1.0)
        );
        for k in 0..8 {
            let xn = (2.0 * f64::from(k) + 1.0) / w - 1.0;
            assert_eq!(
                m.transform_point3(DVec3::new(xn, 0.0, 0.0)).x,
                f64::from(k) + 0.5
            );
        }
        // The course's matrix is this one shifted by exactly half a pixel in x and y.
        let course = viewport_course(w, h).unwrap_or(DMat4::NAN);
        for p in [DVec3::new(0.3, -0.7, 0.2), DVec3::new(-1.0, 1.0, -1.0)] {
            let d = m.transform_point3(p) - course.transform_point3(p);
            assert_eq!(d, DVec3::new(0.5, 0.5, 0.0));
        }
        // Offsets and reversed-Z depth.
        let r = viewport_gl(10.0, 20.0, w, h, ClipDepth::ZeroToOne).unwrap_or(DMat4::NAN);
        assert_eq!(
            r.transform_point3(DVec3::new(-1.0, -1.0, 0.25)),
            DVec3::new(10.0, 20.0, 0.25)
        );
    }

    #[test]
    fn camera_constructors_refuse_unrepresentable_matrices() {
        // Review D14: these returned Ok with an ∞, a −∞ or a zero scale.
        // fov = 1e-45°: cot(fov/2) overflows f32.
        assert!(matches!(
            perspective_gl(1e-45, 1.0, 0.1, 10.0),
            Err(CameraError::Overflow(_))
        ));
        assert!(matches!(
            perspective_reversed_z(1e-45, 1.0, 0.1, None),
            Err(CameraError::Overflow(_))
        ));
        // An aspect ratio so small that cot/aspect overflows.
        assert!(matches!(
            perspective_gl_f64(60.0, 1e-309, 0.1, 10.0),
            Err(CameraError::Overflow(_))
        ));
        for m in [
            viewport_gl(0.0, 0.0, f64::NAN, 1.0, ClipDepth::NegOneToOne),
            viewport_gl(f64::INFINITY, 0.0, 8.0, 6.0, ClipDepth::ZeroToOne),
            viewport_course(8.0, f64::NAN),
        ] {
            assert_eq!(m, Err(CameraError::NonFinite));
        }
        for m in [
            viewport_gl(0.0, 0.0, 0.0, 6.0, ClipDepth::NegOneToOne),
            viewport_course(8.0, -6.0),
        ] {
            assert!(matches!(m, Err(CameraError::InvalidFrustum(_))), "{m:?}");
        }
    }

    #[test]
    fn camera_constructors_valid_at_extreme_ranges() {
        // far = 1e38 in f32: 2·f·n overflowed to −∞ although the matrix entry is ≈ −2n. The
        // entries now match the f64 matrix rounded to f32 (each is a couple of f32 roundings of
        // a value ≤ 20 in size, within 4 ulps).
        let m = perspective_gl(60.0, 1.0, 10.0, 1e38);
        let m64 = perspective_gl_f64(60.0, 1.0, 10.0, 1e38).map(|m| m.as_mat4());
        assert!(m.is_ok() && m64.is_ok(), "{m:?}");
        if let (Ok(m), Ok(m64)) = (m, m64) {
            assert!(m.is_finite());
            assert!(max_ulps(m, m64) <= 4, "{}", max_ulps(m, m64));
            assert!(
                (m.w_axis.z + 20.0).abs() <= 4.0 * ulp(20.0),
                "{}",
                m.w_axis.z
            );
        }
        let r = perspective_reversed_z(60.0, 1.0, 10.0, Some(3e38));
        assert!(r.is_ok_and(|r| r.is_finite() && (r.w_axis.z - 10.0).abs() <= 4.0 * ulp(10.0)));
        // A box of width 6e38 (r − l overflows f32): the x scale is 2/6e38, not 0.
        let o = orthographic_gl(-3e38, 3e38, -1.0, 1.0, 0.1, 10.0);
        assert!(o.is_ok(), "{o:?}");
        if let Ok(o) = o {
            let x_scale = f64::from(o.x_axis.x);
            // 3.3e-39 is subnormal in f32 (quantum 1.4e-45, relative 4e-7): 1e-6 covers it.
            assert!((x_scale * 3e38 - 1.0).abs() < 1e-6, "{x_scale}");
            assert_eq!(o.w_axis.x, 0.0);
        }
        // look_at with |target − eye| > 1.8e19 (its squared length overflows f32), or with a
        // huge `up`: the view is the identity rotation, not a degenerate view.
        for (eye, target, up) in [
            (Vec3::ZERO, Vec3::new(0.0, 0.0, -1e20), Vec3::Y),
            (Vec3::ZERO, Vec3::new(0.0, 0.0, -3e38), Vec3::Y * 1e30),
            (
                Vec3::new(0.0, 0.0, 3e38),
                Vec3::new(0.0, 0.0, -3e38),
                Vec3::Y,
            ),
        ] {
            let v = look_at(eye, target, up);
            assert!(v.is_ok(), "{eye} {target}: {v:?}");
            if let Ok(v) = v {
                assert_eq!(Mat3::from_mat4(v), Mat3::IDENTITY, "{eye} {target}");
            }
        }
        // An eye so far out that the translation −s·eye overflows is refused, not returned as ∞.
        // Looking along (1, −1, 0) with up = z gives s = −(1, 1, 0)/√2, and −s·eye = 4.2e38.
        let far_eye = Vec3::new(3e38, 3e38, 0.0);
        assert!(matches!(
            look_at(far_eye, far_eye + Vec3::new(1e35, -1e35, 0.0), Vec3::Z),
            Err(CameraError::Overflow(_))
        ));
    }

    #[test]
    fn depth_resolution_validates_unorm_bits() {
        // Review D17: `bits as i32` was unchecked (0 bits gave ∞, 2³¹ bits a negative power).
        for bits in [0u32, 33, 64, u32::MAX] {
            let storage = DepthStorage::Unorm { bits };
            assert_eq!(
                depth_resolution_checked(DepthMapping::Standard, storage, 10.0, 0.1, None),
                Err(CameraError::InvalidDepthBits { bits })
            );
            assert!(depth_resolution(DepthMapping::Standard, storage, 10.0, 0.1, None).is_nan());
        }
        // 1 and 32 bits are valid: one step over [0, 1], and 2³² − 1 steps.
        for bits in [1u32, 32] {
            let r = depth_resolution_checked(
                DepthMapping::Standard,
                DepthStorage::Unorm { bits },
                10.0,
                0.1,
                None,
            );
            let steps = 2f64.powi(bits as i32) - 1.0;
            let expected = 100.0 / (0.1 * steps);
            // Two orders of the same few divisions (≤ 4 roundings each): within 4ε relative.
            assert!(
                r.is_ok_and(|r| (r - expected).abs() <= 4.0 * f64::EPSILON * expected),
                "{bits}: {r:?}"
            );
        }
    }
}
