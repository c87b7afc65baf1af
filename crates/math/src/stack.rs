//! Composing transforms ("LES TRANSFORMATIONS COMPOSÉES", "LA ROTATION AUTOUR D'UN POINT").
//!
//! The same matrix product reads two ways:
//! - **right to left in the fixed (world) frame**: each new operation multiplies on the
//!   *left*, `M_MV = T·M_MV`, and moves the object in world coordinates
//!   ([`MatrixStack::pre_multiply`], [`compose_fixed_frame`]);
//! - **left to right in the local frame**: each new operation multiplies on the *right*,
//!   `M = M·T` (OpenGL's `glTranslate`/`glRotate`), and is expressed in the coordinate system
//!   left by the previous ones ([`MatrixStack::post_multiply`], [`compose_local_frame`]).
//!
//! The course's example, both ways, gives one matrix: "Rotate(z,−90) then Translate(2,3,0)"
//! in the fixed frame is `Tr(2,3,0)·Rot(z,−90)`, and "Rotate(z,−90) then Translate(−3,2,0)
//! in the local frame" is `Rot(z,−90)·Tr(−3,2,0)`; they are equal (a test).
//!
//! [`MatrixStack`] is the model-view stack (`push`/`pop`/`top`); popping the last matrix is a
//! [`StackError::Underflow`], not a panic. [`rotation_about_point_2d`] is `T(p)·R(θ)·T(−p)`
//! written out, with the sign the course's slide gets wrong corrected (see its docs).

use glam::{DMat3, DMat4, DVec2, DVec3};

use crate::float::sin_cos_deg;

/// Errors of the matrix stack.
#[derive(Debug, Clone, Copy, PartialEq, Eq, thiserror::Error)]
pub enum StackError {
    /// `pop` with only the base matrix left (OpenGL's `GL_STACK_UNDERFLOW`).
    #[error("matrix stack underflow: pop without a matching push")]
    Underflow,
}

/// A model-view matrix stack. It always holds at least one matrix, the current `M_MV`
/// (initially the identity); `push` saves a copy of it, `pop` restores the saved one.
#[derive(Debug, Clone, PartialEq)]
pub struct MatrixStack {
    /// Saved matrices below the current one; the current matrix is the last element.
    stack: Vec<DMat4>,
}

impl Default for MatrixStack {
    fn default() -> Self {
        Self::new()
    }
}

impl MatrixStack {
    /// A stack holding only the identity.
    pub fn new() -> Self {
        Self {
            stack: vec![DMat4::IDENTITY],
        }
    }

    /// The current matrix `M_MV`.
    pub fn top(&self) -> DMat4 {
        // The stack is never empty: `pop` refuses to remove the base matrix.
        self.stack.last().copied().unwrap_or(DMat4::IDENTITY)
    }

    /// How many matrices are held (1 after `new`, +1 per unmatched `push`).
    pub fn depth(&self) -> usize {
        self.stack.len()
    }

    /// Save the current matrix (`glPushMatrix`): the new top is a copy of it.
    pub fn push(&mut self) {
        let top = self.top();
        self.stack.push(top);
    }

    /// Restore the matrix saved by the matching [`push`](Self::push), returning the discarded
    /// current matrix.
    ///
    /// # Errors
    /// [`StackError::Underflow`] when there is no saved matrix; the stack is left unchanged.
    pub fn pop(&mut self) -> Result<DMat4, StackError> {
        if self.stack.len() <= 1 {
            return Err(StackError::Underflow);
        }
        self.stack.pop().ok_or(StackError::Underflow)
    }

    /// Replace the current matrix.
    pub fn load(&mut self, m: DMat4) {
        if let Some(top) = self.stack.last_mut() {
            *top = m;
        }
    }

    /// Replace the current matrix by the identity.
    pub fn load_identity(&mut self) {
        self.load(DMat4::IDENTITY);
    }

    /// `M_MV = T·M_MV`: apply `t` after everything so far, in the fixed (world) frame.
    pub fn pre_multiply(&mut self, t: DMat4) {
        let m = t * self.top();
        self.load(m);
    }

    /// `M_MV = M_MV·T`: apply `t` in the local frame left by the previous operations (the
    /// OpenGL fixed-function convention).
    pub fn post_multiply(&mut self, t: DMat4) {
        let m = self.top() * t;
        self.load(m);
    }
}

/// The matrix of `ops` applied one after another **in the fixed frame**, in the order given:
/// `ops[n−1]·…·ops[1]·ops[0]` (the product is read right to left).
pub fn compose_fixed_frame(ops: &[DMat4]) -> DMat4 {
    ops.iter().fold(DMat4::IDENTITY, |m, t| *t * m)
}

/// The matrix of `ops` applied one after another **in the local frame**, in the order given:
/// `ops[0]·ops[1]·…·ops[n−1]` (the product is read left to right).
pub fn compose_local_frame(ops: &[DMat4]) -> DMat4 {
    ops.iter().fold(DMat4::IDENTITY, |m, t| m * *t)
}

/// The 2D homogeneous rotation by `theta_deg` degrees about the point `p`, written out from
/// the derivation `T(p)·R(θ)·T(−p)` ("déplacer p à l'origine, tourner, déplacer p en arrière"):
///
/// ```text
/// [ cos θ   −sin θ   p_x(1 − cos θ) + p_y sin θ ]
/// [ sin θ    cos θ   p_y(1 − cos θ) − p_x sin θ ]
/// [   0        0                 1             ]
/// ```
///
/// The course's slide prints `+ p_x sin θ` in the second row; that matrix does not fix `p`
/// (its image is `p + (0, 2 p_x sin θ)`), and a test shows it differs from the composition
/// whenever `p_x ≠ 0` and `sin θ ≠ 0`.
pub fn rotation_about_point_2d(p: DVec2, theta_deg: f64) -> DMat3 {
    let (s, c) = sin_cos_deg(theta_deg);
    DMat3::from_cols(
        DVec3::new(c, s, 0.0),
        DVec3::new(-s, c, 0.0),
        DVec3::new(p.x * (1.0 - c) + p.y * s, p.y * (1.0 - c) - p.x * s, 1.0),
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec4;

    /// `Rot(z, deg)` with exact degree trigonometry (so −90° gives exact 0/±1 entries).
    fn rot_z(deg: f64) -> DMat4 {
        let (s, c) = sin_cos_deg(deg);
        DMat4::from_cols(
            DVec4::new(c, s, 0.0, 0.0),
            DVec4::new(-s, c, 0.0, 0.0),
            DVec4::Z,
            DVec4::W,
        )
    }

    fn tr(x: f64, y: f64, z: f64) -> DMat4 {
        DMat4::from_translation(DVec3::new(x, y, z))
    }

    #[test]
    fn compose_course_example_both_readings() {
        let fixed = compose_fixed_frame(&[rot_z(-90.0), tr(2.0, 3.0, 0.0)]);
        assert_eq!(fixed, tr(2.0, 3.0, 0.0) * rot_z(-90.0));
        let local = compose_local_frame(&[rot_z(-90.0), tr(-3.0, 2.0, 0.0)]);
        assert_eq!(local, rot_z(-90.0) * tr(-3.0, 2.0, 0.0));
        // The two descriptions are the same matrix (entries are 0, ±1, 2, 3: exact).
        assert_eq!(fixed, local);
        // P_W = Trans(2,3,0)·Rot(z,−90)·P_h on the object's point (1, 0, 0): rotated to
        // (0, −1, 0), then moved to (2, 2, 0).
        assert_eq!(fixed.transform_point3(DVec3::X), DVec3::new(2.0, 2.0, 0.0));
    }

    #[test]
    fn matrix_stack_pre_and_post_multiply() {
        // Fixed frame, as the course writes it: M_MV = Rot·M_MV, then M_MV = Trans·M_MV.
        let mut s = MatrixStack::new();
        s.pre_multiply(rot_z(-90.0));
        s.pre_multiply(tr(2.0, 3.0, 0.0));
        assert_eq!(s.top(), tr(2.0, 3.0, 0.0) * rot_z(-90.0));
        // Local frame (OpenGL): glRotate then glTranslate(−3, 2, 0).
        let mut g = MatrixStack::default();
        g.post_multiply(rot_z(-90.0));
        g.post_multiply(tr(-3.0, 2.0, 0.0));
        assert_eq!(g.top(), s.top());
    }

    #[test]
    fn matrix_stack_push_pop_and_underflow() {
        let mut s = MatrixStack::new();
        assert_eq!(s.pop(), Err(StackError::Underflow));
        assert_eq!(s.depth(), 1);
        s.post_multiply(tr(1.0, 0.0, 0.0));
        s.push();
        assert_eq!(s.depth(), 2);
        s.post_multiply(rot_z(30.0));
        let child = s.top();
        assert_eq!(s.pop(), Ok(child));
        assert_eq!(s.top(), tr(1.0, 0.0, 0.0));
        assert_eq!(s.pop(), Err(StackError::Underflow));
        s.load_identity();
        assert_eq!(s.top(), DMat4::IDENTITY);
    }

    /// The slide's version, with `+ p_x sin θ` in the second row.
    fn slide_rotation_about_point_2d(p: DVec2, theta_deg: f64) -> DMat3 {
        let (s, c) = sin_cos_deg(theta_deg);
        DMat3::from_cols(
            DVec3::new(c, s, 0.0),
            DVec3::new(-s, c, 0.0),
            DVec3::new(p.x * (1.0 - c) + p.y * s, p.y * (1.0 - c) + p.x * s, 1.0),
        )
    }

    #[test]
    fn rotation_about_point_2d_equals_composition_and_slide_does_not() {
        let t = |v: DVec2| DMat3::from_translation(v);
        for (p, theta) in [
            (DVec2::new(2.0, 1.0), 30.0),
            (DVec2::new(-3.5, 4.0), 90.0),
            (DVec2::new(1.0, -1.0), -135.0),
            (DVec2::new(0.7, 0.0), 12.5),
        ] {
            let (s, c) = sin_cos_deg(theta);
            let r = DMat3::from_cols(DVec3::new(c, s, 0.0), DVec3::new(-s, c, 0.0), DVec3::Z);
            let composed = t(p) * r * t(-p);
            let ours = rotation_about_point_2d(p, theta);
            // Entries ≤ ~10 with ~4 roundings each in either order: 1e-14 ≈ 5 ulps of 10.
            let diff = (ours - composed)
                .abs()
                .to_cols_array()
                .into_iter()
                .fold(0.0, f64::max);
            assert!(diff < 1e-14, "{p} {theta}: {diff}");
            // p is the fixed point of ours, not of the slide's; the slide's error is
            // exactly 2 p_x sin θ in the y translation.
            assert!((ours.transform_point2(p) - p).length() < 1e-14);
            let slide = slide_rotation_about_point_2d(p, theta);
            let err = slide.z_axis.y - composed.z_axis.y;
            assert!((err - 2.0 * p.x * s).abs() < 1e-14);
            assert!(
                err.abs() > 0.1,
                "p_x ≠ 0 and sin θ ≠ 0: the slide must differ"
            );
            assert!((slide.transform_point2(p) - p).length() > 0.1);
        }
        // With p_x = 0 (or sin θ = 0) the slip is invisible: both agree.
        let p = DVec2::new(0.0, 2.0);
        assert_eq!(
            rotation_about_point_2d(p, 40.0),
            slide_rotation_about_point_2d(p, 40.0)
        );
        assert_eq!(
            rotation_about_point_2d(DVec2::new(5.0, 1.0), 180.0),
            slide_rotation_about_point_2d(DVec2::new(5.0, 1.0), 180.0)
        );
    }
}
