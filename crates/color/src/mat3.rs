//! Tiny row-major 3×3 matrices in f64: enough linear algebra for colour spaces, kept local
//! so the crate stands alone (`m[row][col]`, column vectors, `v' = M·v`).

use crate::ColorError;

/// A row-major 3×3 matrix: `m[row][col]`, applied to column vectors.
pub type Mat3 = [[f64; 3]; 3];

/// The identity matrix.
pub const IDENTITY: Mat3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// `M·v`.
pub fn mul_vec(m: &Mat3, v: [f64; 3]) -> [f64; 3] {
    [
        m[0][0] * v[0] + m[0][1] * v[1] + m[0][2] * v[2],
        m[1][0] * v[0] + m[1][1] * v[1] + m[1][2] * v[2],
        m[2][0] * v[0] + m[2][1] * v[1] + m[2][2] * v[2],
    ]
}

/// `A·B`.
pub fn mul(a: &Mat3, b: &Mat3) -> Mat3 {
    let mut r = [[0.0; 3]; 3];
    for (i, row) in r.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = a[i][0] * b[0][j] + a[i][1] * b[1][j] + a[i][2] * b[2][j];
        }
    }
    r
}

/// The determinant.
pub fn determinant(m: &Mat3) -> f64 {
    m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
        - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
        + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
}

/// The inverse by the adjugate; `Err(Singular)` when the determinant is zero or not finite
/// (colour matrices are well conditioned, so no pivoting is needed beyond that check).
pub fn inverse(m: &Mat3) -> Result<Mat3, ColorError> {
    let det = determinant(m);
    if det == 0.0 || !det.is_finite() {
        return Err(ColorError::Singular(det));
    }
    let c =
        |r0: usize, c0: usize, r1: usize, c1: usize| m[r0][c0] * m[r1][c1] - m[r0][c1] * m[r1][c0];
    let adj = [
        [c(1, 1, 2, 2), -c(0, 1, 2, 2), c(0, 1, 1, 2)],
        [-c(1, 0, 2, 2), c(0, 0, 2, 2), -c(0, 0, 1, 2)],
        [c(1, 0, 2, 1), -c(0, 0, 2, 1), c(0, 0, 1, 1)],
    ];
    let mut r = [[0.0; 3]; 3];
    for i in 0..3 {
        for j in 0..3 {
            r[i][j] = adj[i][j] / det;
        }
    }
    Ok(r)
}

/// Solves `M·x = b`.
pub fn solve(m: &Mat3, b: [f64; 3]) -> Result<[f64; 3], ColorError> {
    Ok(mul_vec(&inverse(m)?, b))
}

/// The diagonal matrix with `d` on the diagonal.
pub fn diagonal(d: [f64; 3]) -> Mat3 {
    [[d[0], 0.0, 0.0], [0.0, d[1], 0.0], [0.0, 0.0, d[2]]]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_times_matrix_is_identity() {
        let m = [
            [0.8951, 0.2664, -0.1614],
            [-0.7502, 1.7135, 0.0367],
            [0.0389, -0.0685, 1.0296],
        ];
        let p = mul(&m, &inverse(&m).unwrap());
        for (i, row) in p.iter().enumerate() {
            for (j, &x) in row.iter().enumerate() {
                // Condition number of the Bradford matrix is ~3, so a few ulps of 1.
                assert!((x - IDENTITY[i][j]).abs() < 1e-15, "{p:?}");
            }
        }
    }

    #[test]
    fn inverse_singular_is_error() {
        let m = [[1.0, 2.0, 3.0], [2.0, 4.0, 6.0], [0.0, 1.0, 0.0]];
        assert!(matches!(inverse(&m), Err(ColorError::Singular(_))));
    }
}
