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
    /// 1 for real points, 0 for padding.
    pub mask: Vec<f32>,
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
            mask: vec![0.0; padded],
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
            self.mask[i] = 1.0;
        }
    }

    fn padded(&self) -> usize {
        self.x.len()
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
/// the exponent bits. Arguments below -87 are clamped (result about 1.6e-38).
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
    let x = if x < -87.0 { -87.0 } else { x };
    let t = x * LOG2E;
    let shifted = t + MAGIC;
    let r = shifted - MAGIC;
    let f = t - r;
    let i = (shifted.to_bits() as i32).wrapping_sub(0x4B40_0000);
    let scale = f32::from_bits(((i + 127) as u32) << 23);
    let p = 1.0 + f * (L + f * (C2 + f * (C3 + f * (C4 + f * (C5 + f * C6)))));
    scale * p
}

/// One block of target points folded into fresh statistics.
#[inline(always)]
fn block_impl(t: &TemplateSoa, block: &[[f64; 3]], k: f32, c: f64, col: &mut [f32]) -> EStepStats {
    let padded = t.padded();
    let mut p1 = vec![0.0f32; padded];
    let mut pxx = vec![0.0f32; padded];
    let mut pxy = vec![0.0f32; padded];
    let mut pxz = vec![0.0f32; padded];
    let mut out = EStepStats::zeros(t.m);
    for xn in block {
        let (x0, x1, x2) = (xn[0] as f32, xn[1] as f32, xn[2] as f32);
        // Column of unnormalised responsibilities and its sum.
        let mut acc = [0.0f32; LANES];
        for ((((cc, tx), ty), tz), mk) in col
            .chunks_exact_mut(LANES)
            .zip(t.x.chunks_exact(LANES))
            .zip(t.y.chunks_exact(LANES))
            .zip(t.z.chunks_exact(LANES))
            .zip(t.mask.chunks_exact(LANES))
        {
            for l in 0..LANES {
                let dx = x0 - tx[l];
                let dy = x1 - ty[l];
                let dz = x2 - tz[l];
                let d2 = dx * dx + dy * dy + dz * dz;
                let e = fast_exp_neg(d2 * k) * mk[l];
                cc[l] = e;
                acc[l] += e;
            }
        }
        let sum: f64 = acc.iter().map(|&a| a as f64).sum();
        let den = sum + c;
        if den <= 0.0 || !den.is_finite() {
            continue; // w = 0 and the point is beyond reach of every template point
        }
        out.sum_log_den += den.ln();
        let pt1 = sum / den;
        out.np += pt1;
        out.pt1_xx += pt1 * (xn[0] * xn[0] + xn[1] * xn[1] + xn[2] * xn[2]);
        let inv = (1.0 / den) as f32;
        for (((((cc, a), bx), by), bz), _) in col
            .chunks_exact(LANES)
            .zip(p1.chunks_exact_mut(LANES))
            .zip(pxx.chunks_exact_mut(LANES))
            .zip(pxy.chunks_exact_mut(LANES))
            .zip(pxz.chunks_exact_mut(LANES))
            .zip(0..)
        {
            for l in 0..LANES {
                let p = cc[l] * inv;
                a[l] += p;
                bx[l] += p * x0;
                by[l] += p * x1;
                bz[l] += p * x2;
            }
        }
    }
    for m in 0..t.m {
        out.p1[m] = p1[m] as f64;
        out.px[m] = [pxx[m] as f64, pxy[m] as f64, pxz[m] as f64];
    }
    out
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn block_avx2(t: &TemplateSoa, block: &[[f64; 3]], k: f32, c: f64, col: &mut [f32]) -> EStepStats {
    block_impl(t, block, k, c, col)
}

fn block(t: &TemplateSoa, block: &[[f64; 3]], k: f32, c: f64, col: &mut [f32]) -> EStepStats {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features the function was compiled for.
            return unsafe { block_avx2(t, block, k, c, col) };
        }
    }
    block_impl(t, block, k, c, col)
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
    let run = |b: &[[f64; 3]]| {
        let mut col = vec![0.0f32; soa.padded()];
        block(soa, b, k, c, &mut col)
    };
    if parallel {
        x.par_chunks(BLOCK).map(run).reduce(|| EStepStats::zeros(soa.m), EStepStats::add)
    } else {
        x.chunks(BLOCK).map(run).fold(EStepStats::zeros(soa.m), EStepStats::add)
    }
}

/// Reference E-step in plain f64 with `f64::exp`, for tests.
pub fn expectation_reference(t: &[[f64; 3]], x: &[[f64; 3]], sigma2: f64, w: f64) -> EStepStats {
    let m = t.len();
    let c = outlier_constant(sigma2, w, m, x.len());
    let mut out = EStepStats::zeros(m);
    let mut col = vec![0.0; m];
    for xn in x {
        let mut sum = 0.0;
        for (cm, tm) in col.iter_mut().zip(t) {
            let d2 = (xn[0] - tm[0]).powi(2) + (xn[1] - tm[1]).powi(2) + (xn[2] - tm[2]).powi(2);
            *cm = (-d2 / (2.0 * sigma2)).exp();
            sum += *cm;
        }
        let den = sum + c;
        if den <= 0.0 {
            continue;
        }
        out.sum_log_den += den.ln();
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
        for i in 0..100_000 {
            let x = -(i as f32) * 87.0 / 100_000.0;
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
        for &(sigma2, w) in &[(0.5, 0.1), (0.01, 0.0), (0.05, 0.5)] {
            let soa = TemplateSoa::new(&t);
            let fast = expectation(&soa, &x, sigma2, w, true);
            let serial = expectation(&soa, &x, sigma2, w, false);
            let slow = expectation_reference(&t, &x, sigma2, w);
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-9);
            assert!(rel(fast.np, slow.np) < 1e-5, "np {} vs {}", fast.np, slow.np);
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
