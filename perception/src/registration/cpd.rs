//! Non-rigid Coherent Point Drift (Myronenko & Song, "Point Set Registration:
//! Coherent Point Drift", TPAMI 2010, Fig. 4 / section 5).
//!
//! The template Y (M points, the Gaussian-mixture centroids) moves as
//! `T = Y + G W` onto the target X (N points); EM alternates
//! 1. E-step ([`super::estep`]): posteriors `P` with a uniform outlier component of
//!    weight `w`;
//! 2. M-step ([`m_step_exact`] / [`m_step_low_rank`]): solve
//!    `(G + lambda sigma2 d(P1)^-1) W = d(P1)^-1 P X - Y` for W,
//! 3. update `sigma2` from the new T,
//!
//! until the relative change of the negative log-likelihood drops below
//! `tolerance` ([`CpdStatus::Converged`]) or `max_iterations` is reached
//! ([`CpdStatus::IterationCap`], a result, not an error).
//!
//! The M-step is solved in a symmetric form: with `S = d(P1)^(1/2)`,
//! `(S G S + lambda sigma2 I) V = S^-1 (P X - d(P1) Y)`, `W = S V`: a symmetric
//! positive definite system (eigenvalues >= lambda sigma2) for a Cholesky
//! factorisation, with no division by template points that explain nothing.
//! The low-rank path replaces G by `Q Lambda Q^T` ([`super::kernel`]) and solves
//! with the Woodbury identity:
//! `W = (R - d(P1) Q (lambda sigma2 Lambda^-1 + Q^T d(P1) Q)^-1 Q^T R) / (lambda sigma2)`
//! with `R = P X - d(P1) Y`: K x K instead of M x M.

use std::time::Instant;

use nalgebra::{DMatrix, Point3};
use serde::Serialize;
use thiserror::Error;

use super::estep::{expectation, EStepOptions, TargetBlocks, TemplateSoa};
use super::kernel::{gaussian_kernel, low_rank_kernel_counted, LowRankKernel};
use super::normalize::{normalisation, Normalization, Similarity};

/// Parameters of non-rigid CPD. Lengths (`beta`, `sigma2_init`) are in the
/// normalised coordinates of `normalization` (metres when it is `None`).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CpdParams {
    /// Smoothness weight of the displacement field (the paper's lambda, pycpd's alpha).
    pub lambda: f64,
    /// Width of the Gaussian kernel G.
    pub beta: f64,
    /// Weight of the uniform outlier component, in [0, 1).
    pub w: f64,
    /// Iteration cap.
    pub max_iterations: usize,
    /// Stop when the relative change of the negative log-likelihood is below this.
    pub tolerance: f64,
    pub normalization: Normalization,
    /// `Some(K)`: use the K dominant eigenpairs of G (fast path); `None`: exact G.
    pub low_rank: Option<usize>,
    /// Run the E-step on the rayon thread pool.
    pub parallel: bool,
    /// Initial sigma2; `None` = CPD's `sum |x_n - y_m|^2 / (D M N)`.
    pub sigma2_init: Option<f64>,
    /// Seed of the random start of the low-rank eigensolver.
    pub seed: u64,
    /// `Some(eps)`: truncated E-step, skipping per target block the template
    /// points whose terms are provably below `eps` of each column's
    /// denominator together ([`super::estep::EStepOptions`]); `None`: dense.
    pub truncation: Option<f64>,
}

impl CpdParams {
    /// The paper's setting: lambda = beta = 3, 30 iterations, in metres (the
    /// reference code does not normalise), exact kernel.
    pub fn paper() -> Self {
        CpdParams {
            lambda: 3.0,
            beta: 3.0,
            w: 0.0,
            max_iterations: 30,
            tolerance: 1e-5,
            normalization: Normalization::None,
            low_rank: None,
            parallel: true,
            sigma2_init: None,
            seed: 0,
            truncation: None,
        }
    }
}

impl Default for CpdParams {
    /// Chairlift's default, chosen by measurement on ../shared/cpd (M = 500,
    /// N = 5,000; perception/README.md "Registration" has the table):
    ///
    /// - joint normalisation (one similarity, the target's centroid and RMS
    ///   radius s): parameters become chair-size free; separate centring (the
    ///   reference C++ code) costs 6-15 mm there because the partial view moves
    ///   the target centroid;
    /// - a wide kernel, beta = 14 radii, with a light lambda = 0.37: the best of
    ///   a grid over beta in {1 .. 20} m-equivalent and lambda in {0.1 .. 30};
    ///   narrower kernels (beta <= 3 radii) fit the cloud more closely but slide
    ///   points along the surfaces (seat points drift 75 mm backward), doubling
    ///   the error against the true correspondences;
    /// - sigma2 starts at 0.08 (0.28 radii) instead of CPD's all-pairs variance:
    ///   the template and the observed chair are both in the world frame, already
    ///   roughly aligned; this alone takes 18.8 mm to 14.5 mm at 30 iterations;
    /// - the low-rank kernel with 20 eigenpairs: at beta = 14 it keeps all but
    ///   1e-11 of G's trace and gives the same result as the exact kernel.
    fn default() -> Self {
        CpdParams {
            lambda: 0.37,
            beta: 14.0,
            w: 0.0,
            max_iterations: 30,
            tolerance: 1e-5,
            normalization: Normalization::Joint,
            low_rank: Some(20),
            parallel: true,
            sigma2_init: Some(0.08),
            seed: 0,
            truncation: Some(1e-6),
        }
    }
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum CpdStatus {
    Converged,
    IterationCap,
}

#[derive(Debug, Clone, Serialize)]
pub struct CpdStats {
    pub iterations: usize,
    /// Final sigma2 in normalised units.
    pub sigma2: f64,
    /// Final sigma2 in the input units (metres^2).
    pub sigma2_input_units: f64,
    pub seconds: f64,
    pub negative_log_likelihood: f64,
    /// Rank and kept share of the kernel's trace on the low-rank path.
    pub rank: Option<usize>,
    pub kernel_captured: Option<f64>,
    /// Subspace iterations the low-rank kernel ran ([`super::kernel::low_rank_kernel`]).
    pub kernel_iterations: Option<usize>,
    /// Seconds before the first iteration (normalisation, kernel, eigenpairs).
    pub setup_seconds: f64,
    /// Seconds in E-steps, all iterations together.
    pub estep_seconds: f64,
    /// Share of the M x N (template, target) pairs the E-steps evaluated,
    /// over all iterations (1 when dense).
    pub pairs_share: f64,
}

/// The fitted displacement field, usable at any point (not only template points):
/// `p -> S_X^-1( S_Y(p) + sum_j G(S_Y(p), y_j) w_j )`.
#[derive(Debug, Clone)]
pub struct DisplacementField {
    pub y: Vec<[f64; 3]>,
    pub w: DMatrix<f64>,
    pub beta: f64,
    pub template_similarity: Similarity,
    pub target_similarity: Similarity,
}

impl DisplacementField {
    pub fn apply(&self, p: &Point3<f64>) -> Point3<f64> {
        let q = self.template_similarity.apply(&[p.x, p.y, p.z]);
        let k = -0.5 / (self.beta * self.beta);
        let mut v = [0.0; 3];
        for (j, yj) in self.y.iter().enumerate() {
            let d2 = (q[0] - yj[0]).powi(2) + (q[1] - yj[1]).powi(2) + (q[2] - yj[2]).powi(2);
            let g = (d2 * k).exp();
            for d in 0..3 {
                v[d] += g * self.w[(j, d)];
            }
        }
        let r = self.target_similarity.invert(&[q[0] + v[0], q[1] + v[1], q[2] + v[2]]);
        Point3::new(r[0], r[1], r[2])
    }
}

#[derive(Debug, Clone)]
pub struct CpdResult {
    /// The template points after registration, in input units, template order.
    pub warped: Vec<Point3<f64>>,
    pub status: CpdStatus,
    pub stats: CpdStats,
    pub field: DisplacementField,
}

#[derive(Debug, Error, PartialEq)]
pub enum CpdError {
    #[error("{cloud} cloud is empty")]
    Empty { cloud: &'static str },
    #[error("{cloud} cloud: point {index} is not finite")]
    NonFinite { cloud: &'static str, index: usize },
    #[error("parameter {name} = {value}: {reason}")]
    BadParameter { name: &'static str, value: f64, reason: &'static str },
    #[error("M-step system is not positive definite (sigma2 = {sigma2})")]
    Singular { sigma2: f64 },
}

fn validate(template: &[Point3<f64>], target: &[Point3<f64>], p: &CpdParams) -> Result<(), CpdError> {
    for (cloud, pts) in [("template", template), ("target", target)] {
        if pts.is_empty() {
            return Err(CpdError::Empty { cloud });
        }
        if let Some(index) = pts.iter().position(|q| !(q.x.is_finite() && q.y.is_finite() && q.z.is_finite())) {
            return Err(CpdError::NonFinite { cloud, index });
        }
    }
    let bad = |name, value: f64, reason| Err(CpdError::BadParameter { name, value, reason });
    if !(p.lambda > 0.0 && p.lambda.is_finite()) {
        return bad("lambda", p.lambda, "must be positive and finite");
    }
    if !(p.beta > 0.0 && p.beta.is_finite()) {
        return bad("beta", p.beta, "must be positive and finite");
    }
    if !(0.0..1.0).contains(&p.w) {
        return bad("w", p.w, "must be in [0, 1)");
    }
    if p.max_iterations == 0 {
        return bad("iterations", 0.0, "must be at least 1");
    }
    if !(p.tolerance >= 0.0 && p.tolerance.is_finite()) {
        return bad("tolerance", p.tolerance, "must be non-negative and finite");
    }
    if let Some(k) = p.low_rank {
        if k == 0 {
            return bad("low_rank", 0.0, "rank must be at least 1");
        }
    }
    if let Some(s) = p.sigma2_init {
        if !(s > 0.0 && s.is_finite()) {
            return bad("sigma2_init", s, "must be positive and finite");
        }
    }
    if let Some(e) = p.truncation {
        if !(e > 0.0 && e < 1.0) {
            return bad("truncation", e, "must be in (0, 1)");
        }
    }
    Ok(())
}

/// CPD's initial variance `sum_mn |x_n - y_m|^2 / (D M N)` in closed form.
pub fn initial_sigma2(y: &[[f64; 3]], x: &[[f64; 3]]) -> f64 {
    let (m, n) = (y.len() as f64, x.len() as f64);
    let sq = |v: &[[f64; 3]]| v.iter().map(|p| p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sum::<f64>();
    let sum = |v: &[[f64; 3]]| {
        v.iter().fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]])
    };
    let (sx, sy) = (sum(x), sum(y));
    (m * sq(x) + n * sq(y) - 2.0 * (sx[0] * sy[0] + sx[1] * sy[1] + sx[2] * sy[2])) / (3.0 * m * n)
}

/// `R = P X - d(P1) Y`, the right-hand side shared by both M-step forms.
fn residual_rhs(p1: &[f64], px: &[[f64; 3]], y: &[[f64; 3]]) -> DMatrix<f64> {
    DMatrix::from_fn(y.len(), 3, |m, d| px[m][d] - p1[m] * y[m][d])
}

/// Exact M-step: W from the symmetric positive definite form (module docs).
pub fn m_step_exact(g: &DMatrix<f64>, p1: &[f64], r: &DMatrix<f64>, lambda_sigma2: f64) -> Option<DMatrix<f64>> {
    let m = g.nrows();
    let s: Vec<f64> = p1.iter().map(|&v| v.max(0.0).sqrt()).collect();
    let mut a = g.clone();
    for j in 0..m {
        for i in 0..m {
            a[(i, j)] *= s[i] * s[j];
        }
        a[(j, j)] += lambda_sigma2;
    }
    // S^-1 R: a row with P1 = 0 has R = 0 (P X row is 0 too), so it stays 0.
    let rhs = DMatrix::from_fn(m, 3, |i, d| if s[i] > 0.0 { r[(i, d)] / s[i] } else { 0.0 });
    let chol = a.cholesky()?;
    let v = chol.solve(&rhs);
    Some(DMatrix::from_fn(m, 3, |i, d| s[i] * v[(i, d)]))
}

/// Low-rank M-step by the Woodbury identity (module docs).
pub fn m_step_low_rank(k: &LowRankKernel, p1: &[f64], r: &DMatrix<f64>, lambda_sigma2: f64) -> Option<DMatrix<f64>> {
    let q = &k.q;
    let kk = q.ncols();
    // d(P1) Q
    let mut dq = q.clone();
    for j in 0..kk {
        for i in 0..q.nrows() {
            dq[(i, j)] *= p1[i];
        }
    }
    let mut inner = q.transpose() * &dq;
    for j in 0..kk {
        inner[(j, j)] += lambda_sigma2 / k.lambda[j];
    }
    let chol = inner.cholesky()?;
    let qtr = q.transpose() * r;
    let z = chol.solve(&qtr);
    Some((r - dq * z) / lambda_sigma2)
}

/// `G W`, exactly or through the low-rank factors.
fn kernel_times(g: &DMatrix<f64>, lr: Option<&LowRankKernel>, w: &DMatrix<f64>) -> DMatrix<f64> {
    match lr {
        None => g * w,
        Some(k) => {
            let mut c = k.q.transpose() * w;
            for i in 0..c.nrows() {
                for d in 0..3 {
                    c[(i, d)] *= k.lambda[i];
                }
            }
            &k.q * c
        }
    }
}

fn to_arrays(p: &[Point3<f64>], s: &Similarity) -> Vec<[f64; 3]> {
    p.iter().map(|q| s.apply(&[q.x, q.y, q.z])).collect()
}

/// Register only the template points flagged `visible` (e.g. those a camera
/// could see, [`super::visibility`]) and carry the rest along through the fitted
/// displacement field, so that an unobserved face (a seat's underside) does
/// not pull the observed one toward it. `warped` holds all template points.
pub fn register_visible(
    template: &[Point3<f64>],
    visible: &[bool],
    target: &[Point3<f64>],
    params: &CpdParams,
) -> Result<CpdResult, CpdError> {
    if visible.len() != template.len() {
        return Err(CpdError::BadParameter {
            name: "visible",
            value: visible.len() as f64,
            reason: "mask length differs from the template's point count",
        });
    }
    let subset: Vec<Point3<f64>> = template.iter().zip(visible).filter(|(_, &v)| v).map(|(p, _)| *p).collect();
    let mut r = register_nonrigid(&subset, target, params)?;
    r.warped = template.iter().map(|p| r.field.apply(p)).collect();
    Ok(r)
}

/// Register `template` onto `target` by non-rigid CPD.
pub fn register_nonrigid(template: &[Point3<f64>], target: &[Point3<f64>], params: &CpdParams) -> Result<CpdResult, CpdError> {
    let start = Instant::now();
    validate(template, target, params)?;
    let (sy, sx) = {
        let ya: Vec<[f64; 3]> = template.iter().map(|p| [p.x, p.y, p.z]).collect();
        let xa: Vec<[f64; 3]> = target.iter().map(|p| [p.x, p.y, p.z]).collect();
        normalisation(params.normalization, &ya, &xa)
    };
    let y = to_arrays(template, &sy);
    let x = to_arrays(target, &sx);
    let m = y.len();

    let g = gaussian_kernel(&y, params.beta);
    let (lr, kernel_iterations) = match params.low_rank.map(|k| low_rank_kernel_counted(&g, k, 4, params.seed)) {
        Some((k, n)) => (Some(k), Some(n)),
        None => (None, None),
    };

    let mut sigma2 = params.sigma2_init.unwrap_or_else(|| initial_sigma2(&y, &x));
    if !(sigma2 > 0.0) {
        sigma2 = 1e-6; // template and target identical single points
    }
    let mut w_mat = DMatrix::<f64>::zeros(m, 3);
    let mut gw = DMatrix::<f64>::zeros(m, 3);
    let mut t = y.clone();
    let mut soa = TemplateSoa::new(&t);
    let blocks = TargetBlocks::new(&x);
    let opt = EStepOptions { parallel: params.parallel, truncation: params.truncation };
    let setup_seconds = start.elapsed().as_secs_f64();
    let mut estep_seconds = 0.0;
    let mut pairs = 0u64;
    let mut nll_old = f64::NAN;
    let mut nll = f64::NAN;
    let mut status = CpdStatus::IterationCap;
    let mut iterations = 0;
    while iterations < params.max_iterations {
        let e_start = Instant::now();
        let e = expectation(&soa, &blocks, sigma2, params.w, opt);
        estep_seconds += e_start.elapsed().as_secs_f64();
        pairs += e.pairs;
        let reg: f64 = (0..m).map(|i| (0..3).map(|d| w_mat[(i, d)] * gw[(i, d)]).sum::<f64>()).sum();
        nll = -e.sum_log_den + 1.5 * x.len() as f64 * sigma2.ln() + 0.5 * params.lambda * reg;
        let converged = iterations > 0 && ((nll - nll_old) / nll).abs() < params.tolerance;
        nll_old = nll;

        let r = residual_rhs(&e.p1, &e.px, &y);
        let ls = params.lambda * sigma2;
        let solved = match &lr {
            None => m_step_exact(&g, &e.p1, &r, ls),
            Some(k) => m_step_low_rank(k, &e.p1, &r, ls),
        };
        w_mat = solved.ok_or(CpdError::Singular { sigma2 })?;
        gw = kernel_times(&g, lr.as_ref(), &w_mat);
        for i in 0..m {
            for d in 0..3 {
                t[i][d] = y[i][d] + gw[(i, d)];
            }
        }
        soa.update(&t);
        iterations += 1;

        // sigma2 from the new T: (sum Pt1 |x|^2 - 2 tr(PX^T T) + tr(T^T d(P1) T)) / (Np D)
        let mut cross = 0.0;
        let mut tt = 0.0;
        for i in 0..m {
            for d in 0..3 {
                cross += e.px[i][d] * t[i][d];
                tt += e.p1[i] * t[i][d] * t[i][d];
            }
        }
        let s2 = (e.pt1_xx - 2.0 * cross + tt) / (3.0 * e.np);
        sigma2 = if s2.is_finite() && s2 > 1e-10 { s2 } else { 1e-10 };
        if converged {
            status = CpdStatus::Converged;
            break;
        }
    }
    let warped = t
        .iter()
        .map(|p| {
            let q = sx.invert(p);
            Point3::new(q[0], q[1], q[2])
        })
        .collect();
    let stats = CpdStats {
        iterations,
        sigma2,
        sigma2_input_units: sigma2 * sx.scale * sx.scale,
        seconds: start.elapsed().as_secs_f64(),
        negative_log_likelihood: nll,
        rank: lr.as_ref().map(|k| k.lambda.len()),
        kernel_captured: lr.as_ref().map(|k| k.captured),
        kernel_iterations,
        setup_seconds,
        estep_seconds,
        pairs_share: pairs as f64 / (iterations.max(1) * m * x.len()) as f64,
    };
    let field = DisplacementField { y, w: w_mat, beta: params.beta, template_similarity: sy, target_similarity: sx };
    Ok(CpdResult { warped, status, stats, field })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::registration::xyz::read_xyz;
    use std::path::Path;

    /// Points on the surface of a chair-like set of boxes (deterministic).
    fn box_chair(step: f64) -> Vec<Point3<f64>> {
        let boxes = [
            ([0.0, 0.0, 0.41], [0.45, 0.45, 0.45]),
            ([0.0, 0.41, 0.45], [0.45, 0.45, 0.9]),
            ([0.0, 0.0, 0.0], [0.04, 0.04, 0.41]),
            ([0.41, 0.41, 0.0], [0.45, 0.45, 0.41]),
        ];
        let mut pts = Vec::new();
        for (lo, hi) in boxes {
            let n = |a: f64, b: f64| ((b - a) / step).ceil().max(1.0) as usize;
            let (nx, ny, nz) = (n(lo[0], hi[0]), n(lo[1], hi[1]), n(lo[2], hi[2]));
            for i in 0..=nx {
                for j in 0..=ny {
                    for k in 0..=nz {
                        let on = i == 0 || i == nx || j == 0 || j == ny || k == 0 || k == nz;
                        if on {
                            let f = |lo: f64, hi: f64, t: usize, n: usize| lo + (hi - lo) * t as f64 / n as f64;
                            pts.push(Point3::new(f(lo[0], hi[0], i, nx), f(lo[1], hi[1], j, ny), f(lo[2], hi[2], k, nz)));
                        }
                    }
                }
            }
        }
        pts
    }

    fn mean_dist(a: &[Point3<f64>], b: &[Point3<f64>]) -> f64 {
        a.iter().zip(b).map(|(p, q)| (p - q).norm()).sum::<f64>() / a.len() as f64
    }

    #[test]
    fn pure_translation_is_recovered() {
        let y = box_chair(0.07);
        let shift = nalgebra::Vector3::new(0.04, -0.03, 0.02);
        let x: Vec<_> = y.iter().map(|p| p + shift).collect();
        let r = register_nonrigid(&y, &x, &CpdParams { max_iterations: 60, ..CpdParams::default() }).unwrap();
        let e = mean_dist(&r.warped, &x);
        assert!(e < 2e-3, "mean error {e} m after a pure translation of 5.4 cm");
        // The field carries other points the same way.
        let q = r.field.apply(&Point3::new(0.2, 0.2, 0.3));
        assert!((q - Point3::new(0.24, 0.17, 0.32)).norm() < 4e-3, "{q}");
    }

    #[test]
    fn identical_clouds_stay_put_and_status_is_reported() {
        let y = box_chair(0.06);
        let r = register_nonrigid(&y, &y, &CpdParams { tolerance: 1e-3, max_iterations: 200, ..CpdParams::default() }).unwrap();
        assert_eq!(r.status, CpdStatus::Converged);
        assert!(r.stats.iterations < 200);
        assert!(mean_dist(&r.warped, &y) < 2e-3);
        let capped = register_nonrigid(&y, &y, &CpdParams { tolerance: 0.0, max_iterations: 3, ..CpdParams::default() }).unwrap();
        assert_eq!(capped.status, CpdStatus::IterationCap);
        assert_eq!(capped.stats.iterations, 3);
    }

    #[test]
    fn low_rank_path_matches_exact() {
        // A genuinely non-rigid case (bend + stretch) with a kernel narrow enough
        // that the rank matters: rank 40 keeps > 1 - 1e-6 of G.
        let y = box_chair(0.08);
        let x: Vec<_> = y.iter().map(|p| Point3::new(p.x, p.y + 0.1 * p.z * p.z, p.z * 1.1)).collect();
        let base = CpdParams { beta: 2.0, lambda: 1.0, max_iterations: 15, ..CpdParams::default() };
        let exact = register_nonrigid(&y, &x, &CpdParams { low_rank: None, ..base.clone() }).unwrap();
        let fast = register_nonrigid(&y, &x, &CpdParams { low_rank: Some(40), ..base.clone() }).unwrap();
        assert!(fast.stats.kernel_captured.unwrap() > 1.0 - 1e-6, "{:?}", fast.stats.kernel_captured);
        let d = mean_dist(&exact.warped, &fast.warped);
        assert!(d < 1e-4, "low-rank and exact results differ by {d} m");
        let serial = register_nonrigid(&y, &x, &CpdParams { low_rank: None, parallel: false, ..base }).unwrap();
        assert!(mean_dist(&exact.warped, &serial.warped) < 1e-9);
        // And the registration did something: much closer to the target than the start.
        assert!(mean_dist(&exact.warped, &x) < 0.3 * mean_dist(&y, &x));
    }

    /// The truncated E-step (the default) against the dense one on a bent,
    /// stretched box chair: the same registration within 10 micrometres, the
    /// same iteration count, while evaluating well under all pairs.
    #[test]
    fn truncated_path_matches_dense() {
        // The target is sampled apart from the template (finer), so sigma2
        // settles at the sampling's scale instead of running into f32 noise.
        let bend = |p: &Point3<f64>| Point3::new(p.x + 0.05 * p.z * p.z, p.y, p.z * 1.1);
        let y = box_chair(0.05);
        let x: Vec<_> = box_chair(0.04).iter().map(bend).collect();
        let gt: Vec<_> = y.iter().map(bend).collect();
        let base = CpdParams { max_iterations: 30, ..CpdParams::default() };
        assert!(base.truncation.is_some(), "the default is truncated");
        let tr = register_nonrigid(&y, &x, &base).unwrap();
        let dense = register_nonrigid(&y, &x, &CpdParams { truncation: None, ..base }).unwrap();
        assert_eq!(dense.stats.pairs_share, 1.0);
        assert!(tr.stats.pairs_share < 0.5, "truncation kept {:.2} of the pairs", tr.stats.pairs_share);
        assert_eq!(tr.stats.iterations, dense.stats.iterations);
        let d = mean_dist(&tr.warped, &dense.warped);
        assert!(d < 1e-5, "truncated and dense results differ by {d} m");
        assert!(mean_dist(&tr.warped, &gt) < 0.3 * mean_dist(&y, &gt));
    }

    #[test]
    fn bad_input_is_an_error() {
        let y = box_chair(0.1);
        assert_eq!(register_nonrigid(&[], &y, &CpdParams::default()).unwrap_err(), CpdError::Empty { cloud: "template" });
        let mut bad = y.clone();
        bad[3].x = f64::NAN;
        assert_eq!(register_nonrigid(&y, &bad, &CpdParams::default()).unwrap_err(), CpdError::NonFinite { cloud: "target", index: 3 });
        for p in [
            CpdParams { w: 1.0, ..CpdParams::default() },
            CpdParams { beta: 0.0, ..CpdParams::default() },
            CpdParams { lambda: -1.0, ..CpdParams::default() },
            CpdParams { max_iterations: 0, ..CpdParams::default() },
            CpdParams { low_rank: Some(0), ..CpdParams::default() },
            CpdParams { truncation: Some(0.0), ..CpdParams::default() },
            CpdParams { truncation: Some(1.0), ..CpdParams::default() },
        ] {
            assert!(matches!(register_nonrigid(&y, &y, &p), Err(CpdError::BadParameter { .. })));
        }
    }

    fn reference(m: usize, n: usize) -> Option<(Vec<Point3<f64>>, Vec<Point3<f64>>, Vec<Point3<f64>>)> {
        let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../shared/cpd");
        if !dir.is_dir() {
            eprintln!("SKIP: {} is absent (reference CPD clouds)", dir.display());
            return None;
        }
        let r = |f: String| read_xyz(&dir.join(f)).unwrap();
        Some((r(format!("template_M{m}.xyz")), r(format!("target_N{n}.xyz")), r(format!("template_M{m}_gt.xyz"))))
    }

    /// The default registration on the reference clouds: <= 15 mm mean error
    /// against the ground-truth correspondences (pycpd, paper settings: 31.7 mm).
    #[test]
    #[cfg_attr(debug_assertions, ignore = "heavy (2.5M pairs x 30 iterations): run with cargo test --release")]
    fn reference_clouds_default_within_15mm() {
        let Some((y, x, gt)) = reference(500, 5000) else { return };
        let r = register_nonrigid(&y, &x, &CpdParams::default()).unwrap();
        let e = mean_dist(&r.warped, &gt);
        eprintln!("default: {:.1} mm, {} iterations, {:.3} s", e * 1e3, r.stats.iterations, r.stats.seconds);
        assert!(e <= 0.015, "mean error {:.1} mm > 15 mm", e * 1e3);
        assert!(e < 0.5 * mean_dist(&y, &gt), "no better than not registering");
    }

    /// On the reference clouds the truncated E-step (the default) gives the
    /// dense E-step's registration: same iterations, within 10 micrometres.
    #[test]
    #[cfg_attr(debug_assertions, ignore = "heavy: run with cargo test --release")]
    fn reference_clouds_truncated_matches_dense() {
        let Some((y, x, _)) = reference(500, 5000) else { return };
        let tr = register_nonrigid(&y, &x, &CpdParams::default()).unwrap();
        let dense = register_nonrigid(&y, &x, &CpdParams { truncation: None, ..CpdParams::default() }).unwrap();
        assert_eq!(tr.stats.iterations, dense.stats.iterations);
        let d = mean_dist(&tr.warped, &dense.warped);
        assert!(d < 1e-5, "truncated and dense differ by {d} m");
        assert!(tr.stats.pairs_share < 0.5, "truncation kept {:.2} of the pairs", tr.stats.pairs_share);
    }

    /// The paper's mode agrees with the peer implementation: PyPI pycpd 2.0.0
    /// (DeformableRegistration alpha = beta = 3, w = 0, 30 iterations, metres)
    /// leaves 31.7 mm on the same clouds.
    #[test]
    #[cfg_attr(debug_assertions, ignore = "heavy: run with cargo test --release")]
    fn paper_mode_matches_pycpd() {
        let Some((y, x, gt)) = reference(500, 5000) else { return };
        let r = register_nonrigid(&y, &x, &CpdParams::paper()).unwrap();
        let e = mean_dist(&r.warped, &gt);
        assert!((e - 0.0317).abs() < 0.0007, "paper mode {:.2} mm, pycpd 31.7 mm", e * 1e3);
    }
}
