//! Dense convex QP subproblems solved by Clarabel.
//!
//! The QP is `min ½ dᵀP d + qᵀd  s.t.  A d + s = b`, `s ∈ {0}^{m_zero} × R₊^{m_nonneg}`
//! (Clarabel's standard form: zero cone rows are equalities `A d = b`, nonnegative cone
//! rows are inequalities `A d ≤ b`). Clarabel's dual `z` then satisfies
//! `P d + q + Aᵀz = 0` with `z ≥ 0` on the inequality rows, which is exactly the sign
//! convention of [`super::NlpProblem`]'s Lagrangian.
//!
//! `P` is stored as the dense upper triangle of its leading `nh × nh` block (later columns
//! are empty) and `A` as a dense matrix, both in CSC form. With `reuse` the Clarabel solver
//! is created once and later QPs of the same shape only update its numeric data
//! (`update_P/A/q/b`), which keeps its allocations and symbolic factorisation.

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};

/// Outcome of one QP solve.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum QpStatus {
    /// Solved (to full or reduced accuracy).
    Solved,
    /// Clarabel certified (or nearly certified) primal infeasibility.
    Infeasible,
    /// Anything else (numerical error, iteration limit, non-finite output).
    Failed,
}

pub(crate) struct QpWorkspace {
    pub n: usize,
    pub nh: usize,
    pub m_zero: usize,
    pub m_nonneg: usize,
    pub p_val: Vec<f64>,
    pub a_val: Vec<f64>,
    pub q: Vec<f64>,
    pub b: Vec<f64>,
    pub x: Vec<f64>,
    pub z: Vec<f64>,
    p_colptr: Vec<usize>,
    p_rowval: Vec<usize>,
    a_colptr: Vec<usize>,
    a_rowval: Vec<usize>,
    cones: Vec<SupportedConeT<f64>>,
    settings: DefaultSettings<f64>,
    solver: Option<DefaultSolver<f64>>,
    reuse: bool,
}

impl QpWorkspace {
    pub fn new(
        n: usize,
        nh: usize,
        m_zero: usize,
        m_nonneg: usize,
        max_iter: u32,
        tol: f64,
        reuse: bool,
    ) -> Option<Self> {
        let m = m_zero + m_nonneg;
        let mut p_colptr = Vec::with_capacity(n + 1);
        let mut p_rowval = Vec::new();
        p_colptr.push(0);
        for j in 0..n {
            if j < nh {
                p_rowval.extend(0..=j);
            }
            p_colptr.push(p_rowval.len());
        }
        let mut a_colptr = Vec::with_capacity(n + 1);
        let mut a_rowval = Vec::with_capacity(n * m);
        a_colptr.push(0);
        for _ in 0..n {
            a_rowval.extend(0..m);
            a_colptr.push(a_rowval.len());
        }
        let mut cones = Vec::new();
        if m_zero > 0 {
            cones.push(SupportedConeT::ZeroConeT(m_zero));
        }
        if m_nonneg > 0 {
            cones.push(SupportedConeT::NonnegativeConeT(m_nonneg));
        }
        let settings = DefaultSettingsBuilder::default()
            .verbose(false)
            .presolve_enable(false)
            .max_iter(max_iter)
            .tol_gap_abs(tol)
            .tol_gap_rel(tol)
            .tol_feas(tol)
            .build()
            .ok()?;
        Some(Self {
            n,
            nh,
            m_zero,
            m_nonneg,
            p_val: vec![0.0; p_rowval.len()],
            a_val: vec![0.0; a_rowval.len()],
            q: vec![0.0; n],
            b: vec![0.0; m],
            x: vec![0.0; n],
            z: vec![0.0; m],
            p_colptr,
            p_rowval,
            a_colptr,
            a_rowval,
            cones,
            settings,
            solver: None,
            reuse,
        })
    }

    pub fn m(&self) -> usize {
        self.m_zero + self.m_nonneg
    }

    /// Sets `P[i][j]` for `i ≤ j < nh` (upper triangle).
    #[inline]
    pub fn set_p(&mut self, i: usize, j: usize, v: f64) {
        self.p_val[j * (j + 1) / 2 + i] = v;
    }

    /// Sets `A[r][c]`.
    #[inline]
    pub fn set_a(&mut self, r: usize, c: usize, v: f64) {
        let m = self.m();
        self.a_val[c * m + r] = v;
    }

    pub fn clear_a(&mut self) {
        self.a_val.iter_mut().for_each(|v| *v = 0.0);
    }

    fn build(&mut self) -> bool {
        let m = self.m();
        let p = CscMatrix::new(
            self.n,
            self.n,
            self.p_colptr.clone(),
            self.p_rowval.clone(),
            self.p_val.clone(),
        );
        let a = CscMatrix::new(
            m,
            self.n,
            self.a_colptr.clone(),
            self.a_rowval.clone(),
            self.a_val.clone(),
        );
        match DefaultSolver::new(&p, &self.q, &a, &self.b, &self.cones, self.settings.clone()) {
            Ok(s) => {
                self.solver = Some(s);
                true
            }
            Err(_) => {
                self.solver = None;
                false
            }
        }
    }

    fn update(&mut self) -> bool {
        let Some(s) = self.solver.as_mut() else {
            return false;
        };
        s.update_P(&self.p_val).is_ok()
            && s.update_A(&self.a_val).is_ok()
            && s.update_q(&self.q).is_ok()
            && s.update_b(&self.b).is_ok()
    }

    /// Solves the QP held in `p_val, a_val, q, b`; on success the primal solution is in
    /// `x` and the dual in `z`.
    pub fn solve(&mut self) -> QpStatus {
        let finite = self
            .p_val
            .iter()
            .chain(&self.a_val)
            .chain(&self.q)
            .chain(&self.b)
            .all(|v| v.is_finite());
        if !finite {
            return QpStatus::Failed;
        }
        let ready = (self.reuse && self.update()) || self.build();
        if !ready {
            return QpStatus::Failed;
        }
        let Some(s) = self.solver.as_mut() else {
            return QpStatus::Failed;
        };
        s.solve();
        let status = match s.solution.status {
            SolverStatus::Solved | SolverStatus::AlmostSolved => QpStatus::Solved,
            SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
                QpStatus::Infeasible
            }
            _ => QpStatus::Failed,
        };
        if status == QpStatus::Solved {
            let ok = s
                .solution
                .x
                .iter()
                .chain(&s.solution.z)
                .all(|v| v.is_finite());
            if !ok {
                self.solver = None;
                return QpStatus::Failed;
            }
            self.x.copy_from_slice(&s.solution.x);
            self.z.copy_from_slice(&s.solution.z);
        } else {
            // Start the next QP from a fresh solver.
            self.solver = None;
        }
        status
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn small_qp_and_reuse() {
        // min ½(3x² + 2y²) − x − y  s.t. x + y = 1, x ≤ 0.3
        let mut ws = QpWorkspace::new(2, 2, 1, 1, 100, 1e-10, true).unwrap();
        for round in 0..3 {
            ws.set_p(0, 0, 3.0);
            ws.set_p(0, 1, 0.0);
            ws.set_p(1, 1, 2.0);
            ws.q.copy_from_slice(&[-1.0, -1.0]);
            ws.set_a(0, 0, 1.0);
            ws.set_a(0, 1, 1.0);
            ws.set_a(1, 0, 1.0);
            ws.set_a(1, 1, 0.0);
            ws.b.copy_from_slice(&[1.0, 0.3 + 0.15 * round as f64]);
            assert_eq!(ws.solve(), QpStatus::Solved);
            // Unconstrained-by-bound optimum: x = 0.4 (from 3x − 1 = 2y − 1, x + y = 1).
            let xb = (0.3 + 0.15 * round as f64).min(0.4);
            assert!((ws.x[0] - xb).abs() < 1e-8, "{:?}", ws.x);
            assert!((ws.x[0] + ws.x[1] - 1.0).abs() < 1e-8);
            // The settings keep Clarabel's data updates allowed (no presolve, no dropped
            // zeros), so later rounds refresh values on the same symbolic factorisation.
            let s = ws.solver.as_ref().expect("solver kept");
            assert!(s.is_data_update_allowed());
        }
        // Infeasible: x + y = 1 and x + y ≤ 0.
        ws.set_a(1, 1, 1.0);
        ws.b[1] = 0.0;
        assert_eq!(ws.solve(), QpStatus::Infeasible);
    }
}
