//! The robust fit's Newton step ([`super`]): the 6×6 Jacobian H from its moment sums,
//! factored once per full pass (by hand: a fixed 6×6 Cholesky is a few dozen lines and
//! several times faster than the generic one), and the step H⁻¹g.

use super::Coefficients;
use super::passes::Jacobian;

/// A 6×6 Cholesky factor L (H = L Lᵀ), with the reciprocals of its diagonal.
pub(super) struct Cholesky6 {
    l: [[f64; 6]; 6],
    inverse_diagonal: [f64; 6],
}

impl Cholesky6 {
    /// The factor of the symmetric `h`, or `None` unless it is (numerically) positive
    /// definite.
    pub(super) fn new(h: &[[f64; 6]; 6]) -> Option<Self> {
        let mut l = [[0.0; 6]; 6];
        let mut inverse_diagonal = [0.0; 6];
        for i in 0..6 {
            for j in 0..=i {
                let dot: f64 = (0..j).map(|m| l[i][m] * l[j][m]).sum();
                let v = h[i][j] - dot;
                if i == j {
                    // Not positive (or NaN) or not finite: no factor.
                    if v.is_nan() || v <= 0.0 || v.is_infinite() {
                        return None;
                    }
                    l[i][i] = v.sqrt();
                    inverse_diagonal[i] = 1.0 / l[i][i];
                } else {
                    l[i][j] = v * inverse_diagonal[j];
                }
            }
        }
        Some(Cholesky6 {
            l,
            inverse_diagonal,
        })
    }

    /// H⁻¹ b.
    pub(super) fn solve(&self, b: [f64; 6]) -> [f64; 6] {
        let (l, d) = (&self.l, &self.inverse_diagonal);
        let mut y = [0.0; 6];
        for i in 0..6 {
            let dot: f64 = (0..i).map(|m| l[i][m] * y[m]).sum();
            y[i] = (b[i] - dot) * d[i];
        }
        let mut x = [0.0; 6];
        for i in (0..6).rev() {
            let dot: f64 = (i + 1..6).map(|m| l[m][i] * x[m]).sum();
            x[i] = (y[i] - dot) * d[i];
        }
        x
    }
}

fn flat(c: &Coefficients) -> [f64; 6] {
    [c[0][0], c[0][1], c[0][2], c[1][0], c[1][1], c[1][2]]
}

/// H of a full pass, factored, or `None` when it is not positive definite.
pub(super) fn factor(jac: &Jacobian) -> Option<Cholesky6> {
    let [hxx, hyy, hxy] = &jac.moments;
    let h: [[f64; 6]; 6] = std::array::from_fn(|u| {
        std::array::from_fn(|v| {
            let (a, b) = (u % 3, v % 3);
            match (u < 3, v < 3) {
                (true, true) => hxx[a + b],
                (false, false) => hyy[a + b],
                _ => hxy[a + b],
            }
        })
    });
    Cholesky6::new(&h)
}

/// The Newton step δ = H⁻¹ g (`None` if it is not finite).
pub(super) fn newton_step(h: &Cholesky6, g: &Coefficients) -> Option<Coefficients> {
    let delta = h.solve(flat(g));
    delta.iter().all(|v| v.is_finite()).then(|| {
        [
            [delta[0], delta[1], delta[2]],
            [delta[3], delta[4], delta[5]],
        ]
    })
}
