//! Active-set prediction for the QP subproblem (a fast path in front of Clarabel).
//!
//! Near convergence, and in every warm-started solve, the active set of the QP
//! subproblem rarely changes between SQP iterations. With a guessed working set `W`
//! (inequality rows held as equalities) the QP reduces to one dense KKT system
//!
//! ```text
//! [ H    J_eqᵀ  J_Wᵀ ] [ d ]   [ −∇f   ]
//! [ J_eq  0      0   ] [ y ] = [ −c_eq ]
//! [ J_W   0      0   ] [ z_W]  [ −c_W  ]
//! ```
//!
//! Because `H` is positive definite the QP has a unique solution, so if `(d, y, z)` from
//! this system also satisfies the remaining KKT conditions of the QP (the rows outside
//! `W` are satisfied, `z_W ≥ 0`), it *is* the QP solution, and it is returned without
//! calling Clarabel. Otherwise the working set is corrected (add the most violated row,
//! else drop the most negative multiplier) a few times; if that does not verify, the
//! caller falls back to Clarabel. Every returned solution is verified, so this changes
//! speed, not results (beyond Clarabel's own 1e-10 tolerance).

use super::small_lu::lu_solve;
use nalgebra::{DMatrix, DVector};

/// Reusable buffers of the active-set fast path.
#[derive(Debug, Default)]
pub(crate) struct ActiveSetWorkspace {
    /// Current working set (inequality row indices).
    work: Vec<usize>,
    in_work: Vec<bool>,
    /// The KKT matrix (column-major), its LU factors, the right-hand side, the
    /// solution `(d, y, z_W)`, the residual `K·sol` and the LU's row swaps.
    kkt: Vec<f64>,
    lu: Vec<f64>,
    rhs: Vec<f64>,
    sol: Vec<f64>,
    res: Vec<f64>,
    swaps: Vec<usize>,
    /// Multipliers of all inequality rows.
    z: Vec<f64>,
}

/// Solution of a verified QP.
pub(crate) struct AsSolution<'a> {
    pub d: &'a [f64],
    pub y: &'a [f64],
    /// Multipliers of all inequality rows (0 outside the working set).
    pub z: &'a [f64],
}

/// Relative primal tolerance of the verification (rows outside `W`).
const PRIMAL_TOL: f64 = 1e-11;
/// Relative dual tolerance (multipliers in `W`).
const DUAL_TOL: f64 = 1e-12;

impl ActiveSetWorkspace {
    /// Tries to solve the QP `min ½dᵀHd + gᵀd s.t. c_eq + J_eq d = 0, c_in + J_in d ≤ 0`
    /// starting from the working set `{i : guess(i)}`. Returns `None` when no verified
    /// solution was found within `max_changes` working-set changes.
    #[allow(clippy::too_many_arguments)]
    pub fn solve(
        &mut self,
        h: &DMatrix<f64>,
        g: &DVector<f64>,
        ceq: &DVector<f64>,
        jeq: &DMatrix<f64>,
        cin: &DVector<f64>,
        jin: &DMatrix<f64>,
        guess: impl Fn(usize) -> bool,
        max_changes: usize,
    ) -> Option<AsSolution<'_>> {
        let n = g.len();
        let (me, mi) = (ceq.len(), cin.len());
        self.work.clear();
        self.in_work.clear();
        self.in_work.resize(mi, false);
        for i in 0..mi {
            if guess(i) {
                self.work.push(i);
                self.in_work[i] = true;
            }
        }
        if me + self.work.len() > n {
            // Too many rows to be linearly independent: start from the empty set.
            self.work.clear();
            self.in_work.fill(false);
        }
        let zmax_scale = 1.0 + g.amax();
        for _ in 0..=max_changes {
            let na = me + self.work.len();
            if na > n {
                return None;
            }
            let dim = n + na;
            // Flat column-major buffers: resized within their capacity, so once grown to
            // the largest working set they never allocate again.
            let at = |r: usize, c: usize| r + c * dim;
            self.kkt.clear();
            self.kkt.resize(dim * dim, 0.0);
            self.rhs.clear();
            self.rhs.resize(dim, 0.0);
            for c in 0..n {
                for r in 0..n {
                    self.kkt[at(r, c)] = h[(r, c)];
                }
                self.rhs[c] = -g[c];
            }
            for r in 0..me {
                for c in 0..n {
                    let v = jeq[(r, c)];
                    self.kkt[at(n + r, c)] = v;
                    self.kkt[at(c, n + r)] = v;
                }
                self.rhs[n + r] = -ceq[r];
            }
            for (k, &i) in self.work.iter().enumerate() {
                for c in 0..n {
                    let v = jin[(i, c)];
                    self.kkt[at(n + me + k, c)] = v;
                    self.kkt[at(c, n + me + k)] = v;
                }
                self.rhs[n + me + k] = -cin[i];
            }
            self.lu.clear();
            self.lu.extend_from_slice(&self.kkt);
            self.sol.clear();
            self.sol.extend_from_slice(&self.rhs);
            self.swaps.resize(dim, 0);
            if !lu_solve(&mut self.lu, dim, &mut self.sol, &mut self.swaps) {
                return None;
            }
            let sol = &self.sol;
            if !sol.iter().all(|v| v.is_finite()) {
                return None;
            }
            // The system must be solved accurately (guards against near-singular K):
            // ‖K·sol − rhs‖∞ ≤ 1e-10 (1 + ‖rhs‖∞), K·sol accumulated column by column.
            self.res.clear();
            self.res.resize(dim, 0.0);
            for (col, &sc) in self.kkt.chunks_exact(dim).zip(sol.iter()) {
                for (rv, &k) in self.res.iter_mut().zip(col) {
                    *rv += k * sc;
                }
            }
            let res_max = self
                .res
                .iter()
                .zip(&self.rhs)
                .fold(0.0f64, |m, (v, r)| m.max((v - r).abs()));
            let rhs_max = self.rhs.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            if res_max > 1e-10 * (1.0 + rhs_max) {
                return None;
            }
            // Most violated row outside W.
            let mut worst_p: Option<(usize, f64)> = None;
            for i in (0..mi).filter(|&i| !self.in_work[i]) {
                // J_i·d in `tr_dot`'s order.
                let mut jd = 0.0;
                for c in 0..n {
                    jd += jin[(i, c)] * sol[c];
                }
                let lin = cin[i] + jd;
                let tol = PRIMAL_TOL * (1.0 + cin[i].abs());
                if lin > tol && worst_p.is_none_or(|(_, v)| lin > v) {
                    worst_p = Some((i, lin));
                }
            }
            // Most negative multiplier in W.
            let mut worst_d: Option<(usize, f64)> = None;
            for (k, _) in self.work.iter().enumerate() {
                let zk = sol[n + me + k];
                if zk < -DUAL_TOL * zmax_scale && worst_d.is_none_or(|(_, v)| zk < v) {
                    worst_d = Some((k, zk));
                }
            }
            match (worst_p, worst_d) {
                (None, None) => {
                    self.z.clear();
                    self.z.resize(mi, 0.0);
                    for (k, &i) in self.work.iter().enumerate() {
                        self.z[i] = sol[n + me + k].max(0.0);
                    }
                    return Some(AsSolution {
                        d: &self.sol[..n],
                        y: &self.sol[n..n + me],
                        z: &self.z,
                    });
                }
                (Some((i, _)), _) => {
                    self.work.push(i);
                    self.in_work[i] = true;
                }
                (None, Some((k, _))) => {
                    let i = self.work.remove(k);
                    self.in_work[i] = false;
                }
            }
        }
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_known_qp_and_corrects_the_guess() {
        // min ½(3x² + 2y²) − x − y  s.t. x + y = 1, x ≤ 0.3: x = 0.3, y = 0.7.
        let h = DMatrix::from_row_slice(2, 2, &[3.0, 0.0, 0.0, 2.0]);
        let g = DVector::from_vec(vec![-1.0, -1.0]);
        let ceq = DVector::from_vec(vec![-1.0]);
        let jeq = DMatrix::from_row_slice(1, 2, &[1.0, 1.0]);
        let cin = DVector::from_vec(vec![-0.3, -5.0]);
        let jin = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let mut ws = ActiveSetWorkspace::default();
        for guess in [[false, false], [true, false], [false, true], [true, true]] {
            let s = ws
                .solve(&h, &g, &ceq, &jeq, &cin, &jin, |i| guess[i], 4)
                .expect("verified");
            assert!((s.d[0] - 0.3).abs() < 1e-12 && (s.d[1] - 0.7).abs() < 1e-12);
            // Stationarity: H d + g + J_eqᵀ y + J_inᵀ z = 0.
            let (y, z0) = (s.y[0], s.z[0]);
            assert!((3.0 * 0.3 - 1.0 + y + z0).abs() < 1e-12);
            assert!((2.0 * 0.7 - 1.0 + y).abs() < 1e-12);
            assert!(z0 > 0.0 && s.z[1] == 0.0);
        }
        // Inconsistent linearisation (x + y = 1 and x + y ≤ 0 as x ≤ 0, y ≤ 0): no answer.
        let jin = DMatrix::from_row_slice(2, 2, &[1.0, 0.0, 0.0, 1.0]);
        let cin = DVector::from_vec(vec![0.0, 0.0]);
        assert!(
            ws.solve(&h, &g, &ceq, &jeq, &cin, &jin, |_| false, 4)
                .is_none()
        );
    }
}
