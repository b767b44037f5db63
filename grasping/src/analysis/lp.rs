//! Force closure as a linear program (clarabel), independent of the hull.
//!
//! The origin is an interior point of `conv(W)` iff a small cross-polytope
//! around it fits inside, i.e. iff `delta > 0` at the optimum of
//!
//! ```text
//! max delta  s.t.  for every k in 1..12 (the 12 points s_k e_a(k), s_k = +-1):
//!                  sum_i lambda^k_i w_i = delta s_k e_a(k),  sum_i lambda^k_i = 1,  lambda^k >= 0
//! ```
//!
//! This needs no rank test: a flat wrench set cannot contain all 12 points for
//! any positive delta. `delta` is the largest such half-diagonal, a second,
//! LP-based quality measure (>= epsilon_1, <= sqrt(6) epsilon_1).

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettingsBuilder, DefaultSolver, IPSolver, NonnegativeConeT, SolverStatus, SupportedConeT, ZeroConeT,
};

use super::Wrench;

/// Tolerance on delta for "strictly inside".
pub const LP_CLOSURE_TOLERANCE: f64 = 1e-7;

/// Result of the LP force-closure test.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LpClosure {
    /// Force closure (origin strictly inside the wrench hull).
    pub closed: bool,
    /// Optimal delta (largest cross-polytope half-diagonal; negative when the origin is outside).
    pub delta: f64,
    /// False when clarabel did not reach an optimal solution (then `closed` is false).
    pub solved: bool,
}

/// Decide force closure of a wrench set by linear programming.
pub fn force_closure_lp(wrenches: &[Wrench]) -> LpClosure {
    let n = wrenches.len();
    if n == 0 {
        return LpClosure { closed: false, delta: f64::NEG_INFINITY, solved: true };
    }
    const K: usize = 12;
    let nvar = K * n + 1;
    let n_eq = 7 * K;
    let nrow = n_eq + K * n;
    let mut colptr = Vec::with_capacity(nvar + 1);
    let mut rowval = Vec::new();
    let mut nzval = Vec::new();
    colptr.push(0);
    for k in 0..K {
        for (i, w) in wrenches.iter().enumerate() {
            for r in 0..6 {
                if w[r] != 0.0 {
                    rowval.push(7 * k + r);
                    nzval.push(w[r]);
                }
            }
            rowval.push(7 * k + 6);
            nzval.push(1.0);
            // lambda >= 0  as  s = 0 - (-lambda) in the nonnegative cone
            rowval.push(n_eq + k * n + i);
            nzval.push(-1.0);
            colptr.push(rowval.len());
        }
    }
    for k in 0..K {
        let axis = k / 2;
        let sign = if k % 2 == 0 { 1.0 } else { -1.0 };
        rowval.push(7 * k + axis);
        nzval.push(-sign);
    }
    colptr.push(rowval.len());
    let a = CscMatrix::new(nrow, nvar, colptr, rowval, nzval);
    let mut b = vec![0.0; nrow];
    for k in 0..K {
        b[7 * k + 6] = 1.0;
    }
    let mut q = vec![0.0; nvar];
    q[nvar - 1] = -1.0;
    let p = CscMatrix::<f64>::zeros((nvar, nvar));
    let cones: [SupportedConeT<f64>; 2] = [ZeroConeT(n_eq), NonnegativeConeT(K * n)];
    let settings = match DefaultSettingsBuilder::default().verbose(false).max_iter(200).build() {
        Ok(s) => s,
        Err(_) => return LpClosure { closed: false, delta: f64::NAN, solved: false },
    };
    let mut solver = match DefaultSolver::new(&p, &q, &a, &b, &cones, settings) {
        Ok(s) => s,
        Err(_) => return LpClosure { closed: false, delta: f64::NAN, solved: false },
    };
    solver.solve();
    match solver.solution.status {
        SolverStatus::Solved | SolverStatus::AlmostSolved => {
            let delta = solver.solution.x[nvar - 1];
            LpClosure { closed: delta > LP_CLOSURE_TOLERANCE, delta, solved: true }
        }
        // Infeasible: some coordinate axis misses the hull altogether, so the origin
        // is certainly outside.
        SolverStatus::PrimalInfeasible | SolverStatus::AlmostPrimalInfeasible => {
            LpClosure { closed: false, delta: f64::NEG_INFINITY, solved: true }
        }
        _ => LpClosure { closed: false, delta: f64::NAN, solved: false },
    }
}
