//! CPD expectation step: posterior correspondence probabilities, never stored.
//!
//! For the current template positions `T` (M points) and the target `X` (N points)
//! the E-step needs only the sufficient statistics of the posterior matrix P
//! (M x N, `p_mn = e_mn / (sum_k e_kn + c)` with `e_mn = exp(-|x_n - t_m|^2 / 2 sigma2)`):
//! `P1` (row sums), `PX` (P times X), `sum_n (P^T 1)_n |x_n|^2`, `Np = 1^T P 1` and
//! `sum_n log(sum_k e_kn + c)` for the likelihood. So P is streamed: each target
//! point's column is computed, normalised and folded into the sums at once, in
//! parallel over blocks of target points (rayon), each block with its own
//! accumulators that are added at the end.
//!
//! Speed: the column loop runs in f32 over a structure-of-arrays copy of the
//! template padded to a multiple of [`LANES`], with a polynomial `exp` (relative
//! error about 2e-7, well below what registration can see) that the compiler
//! vectorises; on x86-64 with AVX2 a copy compiled for AVX2 is picked at run time.
//! Accumulators are f32 within a block of [`BLOCK`] targets and f64 across blocks.

use rayon::prelude::*;

/// Vector width the inner loops are written for (two AVX2 registers of f32).
pub const LANES: usize = 16;
/// Target points per parallel work item (and per f32 accumulation run).
pub const BLOCK: usize = 128;

/// Template positions in f32 structure-of-arrays form, padded to [`LANES`].
#[derive(Debug, Clone)]
pub struct TemplateSoa {
    pub m: usize,
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub z: Vec<f32>,
    /// Added to squared distances: 0 for real points, +inf for padding (so
    /// padding never sets a column minimum and its exp is exactly 0).
    pub pad: Vec<f32>,
}

impl TemplateSoa {
    pub fn new(points: &[[f64; 3]]) -> Self {
        let m = points.len();
        let padded = m.div_ceil(LANES) * LANES;
        let mut soa = TemplateSoa {
            m,
            x: vec![0.0; padded],
            y: vec![0.0; padded],
            z: vec![0.0; padded],
            pad: vec![f32::INFINITY; padded],
        };
        soa.update(points);
        soa
    }

    pub fn update(&mut self, points: &[[f64; 3]]) {
        assert_eq!(points.len(), self.m);
        for (i, p) in points.iter().enumerate() {
            self.x[i] = p[0] as f32;
            self.y[i] = p[1] as f32;
            self.z[i] = p[2] as f32;
            self.pad[i] = 0.0;
        }
    }

}

/// Sufficient statistics of one E-step.
#[derive(Debug, Clone)]
pub struct EStepStats {
    /// `P1`: expected number of target points explained by each template point.
    pub p1: Vec<f64>,
    /// `PX`: probability-weighted sum of target points for each template point.
    pub px: Vec<[f64; 3]>,
    /// `Np = 1^T P 1`.
    pub np: f64,
    /// `sum_n (P^T 1)_n |x_n|^2`.
    pub pt1_xx: f64,
    /// `sum_n log(sum_m e_mn + c)` (for the negative log-likelihood).
    pub sum_log_den: f64,
}

impl EStepStats {
    fn zeros(m: usize) -> Self {
        EStepStats { p1: vec![0.0; m], px: vec![[0.0; 3]; m], np: 0.0, pt1_xx: 0.0, sum_log_den: 0.0 }
    }

    fn add(mut self, other: EStepStats) -> Self {
        for (a, b) in self.p1.iter_mut().zip(&other.p1) {
            *a += b;
        }
        for (a, b) in self.px.iter_mut().zip(&other.px) {
            a[0] += b[0];
            a[1] += b[1];
            a[2] += b[2];
        }
        self.np += other.np;
        self.pt1_xx += other.pt1_xx;
        self.sum_log_den += other.sum_log_den;
        self
    }
}

/// `exp(x)` for `x <= 0` in f32: round-to-nearest split `x log2 e = i + f`,
/// `2^f` by its degree-6 Taylor polynomial on `|f| <= 1/2`, `2^i` by building
/// the exponent bits. Arguments below [`EXP_CUTOFF`] give exactly 0: the E-step
/// shifts every column so its largest term is `exp(0)`, so what is dropped is
/// below 4e-18 of it, and no denormal ever reaches the arithmetic (denormal
/// operands cost the E-step a factor of five).
#[inline(always)]
pub fn fast_exp_neg(x: f32) -> f32 {
    const LOG2E: f32 = std::f32::consts::LOG2_E;
    const MAGIC: f32 = 12_582_912.0; // 1.5 * 2^23: adding it rounds to an integer
    const L: f32 = std::f32::consts::LN_2;
    const C2: f32 = L * L / 2.0;
    const C3: f32 = C2 * L / 3.0;
    const C4: f32 = C3 * L / 4.0;
    const C5: f32 = C4 * L / 5.0;
    const C6: f32 = C5 * L / 6.0;
    let keep = x >= EXP_CUTOFF;
    let x = if keep { x } else { EXP_CUTOFF };
    let t = x * LOG2E;
    let shifted = t + MAGIC;
    let r = shifted - MAGIC;
    let f = t - r;
    let i = (shifted.to_bits() as i32).wrapping_sub(0x4B40_0000);
    let scale = f32::from_bits(((i + 127) as u32) << 23);
    let p = 1.0 + f * (L + f * (C2 + f * (C3 + f * (C4 + f * (C5 + f * C6)))));
    if keep {
        scale * p
    } else {
        0.0
    }
}

/// Exponent below which [`fast_exp_neg`] returns 0.
pub const EXP_CUTOFF: f32 = -40.0;

/// One block of target points folded into fresh statistics, in two passes
/// that keep every accumulator in registers:
/// 1. per target n: the column sum `sum_m e_mn` (vectorised over m);
/// 2. per template point m: `sum_n e_mn / den_n` times (1, x_n) (vectorised
///    over the block's targets), recomputing `e_mn`.
///
/// The second `exp` is cheaper than the alternative: a single pass that
/// accumulates `P1` and `PX` into M-long arrays for every target was bound by
/// those loads and stores (about 13 ns per pair against about 4 here).
#[inline(always)]
fn block_impl(t: &TemplateSoa, block: &[[f64; 3]], k: f32, c: f64) -> EStepStats {
    let mut out = EStepStats::zeros(t.m);
    let nb = block.len().div_ceil(LANES) * LANES;
    let mut bx = vec![0.0f32; nb];
    let mut by = vec![0.0f32; nb];
    let mut bz = vec![0.0f32; nb];
    let mut inv = vec![0.0f32; nb]; // 0 for padding and for unreachable targets
    let mut shift = vec![0.0f32; nb];
    for (i, xn) in block.iter().enumerate() {
        let (x0, x1, x2) = (xn[0] as f32, xn[1] as f32, xn[2] as f32);
        bx[i] = x0;
        by[i] = x1;
        bz[i] = x2;
        // Column minimum of the squared distance: the shift of log-sum-exp.
        let mut dmin = [f32::INFINITY; LANES];
        for (((tx, ty), tz), pd) in
            t.x.chunks_exact(LANES).zip(t.y.chunks_exact(LANES)).zip(t.z.chunks_exact(LANES)).zip(t.pad.chunks_exact(LANES))
        {
            for l in 0..LANES {
                let dx = x0 - tx[l];
                let dy = x1 - ty[l];
                let dz = x2 - tz[l];
                let d2 = dx * dx + dy * dy + dz * dz + pd[l];
                dmin[l] = if d2 < dmin[l] { d2 } else { dmin[l] };
            }
        }
        let d_min = dmin.iter().copied().fold(f32::INFINITY, f32::min);
        shift[i] = d_min;
        let mut acc = [0.0f32; LANES];
        for (((tx, ty), tz), pd) in t
            .x
            .chunks_exact(LANES)
            .zip(t.y.chunks_exact(LANES))
            .zip(t.z.chunks_exact(LANES))
            .zip(t.pad.chunks_exact(LANES))
        {
            for l in 0..LANES {
                let dx = x0 - tx[l];
                let dy = x1 - ty[l];
                let dz = x2 - tz[l];
                let d2 = dx * dx + dy * dy + dz * dz;
                acc[l] += fast_exp_neg((d2 + pd[l] - d_min) * k);
            }
        }
        // sum_m e_mn = exp(k d_min) * sum; den = exp(k d_min) * (sum + c exp(-k d_min)).
        let sum: f64 = acc.iter().map(|&a| a as f64).sum();
        let c_shift = if c > 0.0 { c * (-(k as f64) * d_min as f64).exp() } else { 0.0 };
        let den = sum + c_shift;
        if sum <= 0.0 || !den.is_finite() || c_shift > 1e15 {
            // Explained by the outlier component alone (or, with w = 0, by nothing).
            if c > 0.0 {
                out.sum_log_den += c.ln();
            }
            continue;
        }
        out.sum_log_den += den.ln() + k as f64 * d_min as f64;
        let pt1 = sum / den;
        out.np += pt1;
        out.pt1_xx += pt1 * (xn[0] * xn[0] + xn[1] * xn[1] + xn[2] * xn[2]);
        inv[i] = (1.0 / den) as f32;
    }
    for m in 0..t.m {
        let (t0, t1, t2) = (t.x[m], t.y[m], t.z[m]);
        let mut a1 = [0.0f32; LANES];
        let mut ax = [0.0f32; LANES];
        let mut ay = [0.0f32; LANES];
        let mut az = [0.0f32; LANES];
        for ((((xs, ys), zs), is), sh) in bx
            .chunks_exact(LANES)
            .zip(by.chunks_exact(LANES))
            .zip(bz.chunks_exact(LANES))
            .zip(inv.chunks_exact(LANES))
            .zip(shift.chunks_exact(LANES))
        {
            for l in 0..LANES {
                let dx = xs[l] - t0;
                let dy = ys[l] - t1;
                let dz = zs[l] - t2;
                let d2 = dx * dx + dy * dy + dz * dz;
                let p = fast_exp_neg((d2 - sh[l]) * k) * is[l];
                a1[l] += p;
                ax[l] += p * xs[l];
                ay[l] += p * ys[l];
                az[l] += p * zs[l];
            }
        }
        let hsum = |a: &[f32; LANES]| a.iter().map(|&v| v as f64).sum::<f64>();
        out.p1[m] = hsum(&a1);
        out.px[m] = [hsum(&ax), hsum(&ay), hsum(&az)];
    }
    out
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn block_avx2(t: &TemplateSoa, block: &[[f64; 3]], k: f32, c: f64) -> EStepStats {
    block_impl(t, block, k, c)
}

fn block(t: &TemplateSoa, block: &[[f64; 3]], k: f32, c: f64) -> EStepStats {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features the function was compiled for.
            return unsafe { block_avx2(t, block, k, c) };
        }
    }
    block_impl(t, block, k, c)
}

/// The outlier constant `c = (2 pi sigma2)^(D/2) w/(1-w) M/N` of CPD (D = 3).
pub fn outlier_constant(sigma2: f64, w: f64, m: usize, n: usize) -> f64 {
    (2.0 * std::f64::consts::PI * sigma2).powf(1.5) * w / (1.0 - w) * m as f64 / n as f64
}

/// Run the E-step for template positions `t` (already in `soa`), target `x`.
/// `parallel = false` runs the same blocks on the calling thread.
pub fn expectation(soa: &TemplateSoa, x: &[[f64; 3]], sigma2: f64, w: f64, parallel: bool) -> EStepStats {
    let k = (-0.5 / sigma2) as f32;
    let c = outlier_constant(sigma2, w, soa.m, x.len());
    let run = |b: &[[f64; 3]]| block(soa, b, k, c);
    if parallel {
        x.par_chunks(BLOCK).map(run).reduce(|| EStepStats::zeros(soa.m), EStepStats::add)
    } else {
        x.chunks(BLOCK).map(run).fold(EStepStats::zeros(soa.m), EStepStats::add)
    }
}

/// Reference E-step in plain f64 with `f64::exp` (log-sum-exp shifted), for tests.
pub fn expectation_reference(t: &[[f64; 3]], x: &[[f64; 3]], sigma2: f64, w: f64) -> EStepStats {
    let m = t.len();
    let c = outlier_constant(sigma2, w, m, x.len());
    let mut out = EStepStats::zeros(m);
    let mut col = vec![0.0; m];
    for xn in x {
        let d2: Vec<f64> =
            t.iter().map(|tm| (xn[0] - tm[0]).powi(2) + (xn[1] - tm[1]).powi(2) + (xn[2] - tm[2]).powi(2)).collect();
        let dmin = d2.iter().copied().fold(f64::INFINITY, f64::min);
        let mut sum = 0.0;
        for (cm, d) in col.iter_mut().zip(&d2) {
            *cm = (-(d - dmin) / (2.0 * sigma2)).exp();
            sum += *cm;
        }
        let den = sum + if c > 0.0 { c * (dmin / (2.0 * sigma2)).exp() } else { 0.0 };
        if !den.is_finite() {
            out.sum_log_den += c.ln();
            continue;
        }
        out.sum_log_den += den.ln() - dmin / (2.0 * sigma2);
        out.np += sum / den;
        out.pt1_xx += sum / den * (xn[0] * xn[0] + xn[1] * xn[1] + xn[2] * xn[2]);
        for (i, cm) in col.iter().enumerate() {
            let p = cm / den;
            out.p1[i] += p;
            for d in 0..3 {
                out.px[i][d] += p * xn[d];
            }
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lcg_points(n: usize, seed: u64, scale: f64) -> Vec<[f64; 3]> {
        let mut s = seed;
        let mut next = || {
            s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((s >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * scale
        };
        (0..n).map(|_| [next(), next(), next()]).collect()
    }

    #[test]
    fn fast_exp_matches_libm() {
        let mut worst = 0.0f64;
        assert_eq!(fast_exp_neg(EXP_CUTOFF - 0.01), 0.0);
        assert_eq!(fast_exp_neg(f32::NEG_INFINITY), 0.0);
        for i in 0..100_000 {
            let x = -(i as f32) * -EXP_CUTOFF / 100_000.0;
            let a = fast_exp_neg(x) as f64;
            let b = (x as f64).exp();
            // f32 rounding of x log2(e) costs |x| * 6e-8 relative: bound it so.
            worst = worst.max(((a - b) / b).abs() / (1.0 + (x as f64).abs()));
        }
        assert!(worst < 2e-7, "worst scaled relative error {worst}");
    }

    #[test]
    fn streamed_estep_matches_reference() {
        let t = lcg_points(37, 1, 1.0); // not a multiple of LANES: padding must not leak
        let x = lcg_points(300, 2, 1.2);
        // (1e-4, 0): most columns lie beyond exp(-40) of every template point
        // and must still normalise onto their nearest ones, as in f64.
        for &(sigma2, w) in &[(0.5, 0.1), (0.01, 0.0), (0.05, 0.5), (1e-4, 0.0)] {
            let soa = TemplateSoa::new(&t);
            let fast = expectation(&soa, &x, sigma2, w, true);
            let serial = expectation(&soa, &x, sigma2, w, false);
            let slow = expectation_reference(&t, &x, sigma2, w);
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-9);
            assert!(rel(fast.np, slow.np) < 1e-5, "sigma2 {sigma2} w {w}: np {} vs {}", fast.np, slow.np);
            assert!(rel(fast.pt1_xx, slow.pt1_xx) < 1e-5);
            assert!(rel(fast.sum_log_den, slow.sum_log_den) < 1e-5);
            for m in 0..t.len() {
                assert!((fast.p1[m] - slow.p1[m]).abs() < 1e-5 * slow.np.max(1.0));
                assert!((fast.p1[m] - serial.p1[m]).abs() < 1e-5 * slow.np.max(1.0));
                for d in 0..3 {
                    assert!((fast.px[m][d] - slow.px[m][d]).abs() < 1e-5 * slow.np.max(1.0));
                }
            }
        }
    }
}
