//! CPD expectation step: posterior correspondence probabilities, never stored.
//!
//! For the current template positions `T` (M points) and the target `X` (N points)
//! the E-step needs only the sufficient statistics of the posterior matrix P
//! (M x N, `p_mn = e_mn / (sum_k e_kn + c)` with `e_mn = exp(-|x_n - t_m|^2 / 2 sigma2)`):
//! `P1` (row sums), `PX` (P times X), `sum_n (P^T 1)_n |x_n|^2`, `Np = 1^T P 1` and
//! `sum_n log(sum_k e_kn + c)` for the likelihood. So P is streamed: each target
//! point's column is computed, normalised and folded into the sums at once, in
//! parallel over blocks of nearby target points ([`TargetBlocks`], rayon), each
//! worker with its own accumulators that are added at the end.
//!
//! Truncation ([`EStepOptions::truncation`], chairlift's default): once sigma is
//! small against the chair, a target block's columns are all but empty beyond a
//! radius; each block evaluates only the template points that can reach
//! `eps / M` of its columns' largest terms ([`candidates`]; the bound is proved
//! there), so every column loses less than `eps` of its mass. On ../shared/cpd
//! the first iterations (sigma2 0.08 radii) stay nearly dense, the last ones
//! evaluate 8 % of the pairs.
//!
//! Speed: the column loop runs in f32 over a structure-of-arrays copy of the
//! template padded to a multiple of [`LANES`], with a polynomial `exp` (relative
//! error about 2e-7, well below what registration can see) that the compiler
//! vectorises; on x86-64 with AVX2 a copy compiled for AVX2 is picked at run time.
//! Accumulators are f32 within a block of [`BLOCK`] targets and f64 across blocks.

use rayon::prelude::*;

/// Vector width the inner loops are written for (two AVX2 registers of f32).
pub const LANES: usize = 16;
/// Target points per block ([`TargetBlocks`]): the unit of parallel work, of
/// f32 accumulation and of truncation.
pub const BLOCK: usize = 32;
/// Blocks per parallel chunk of the E-step: the chunks, not the thread count or
/// work-stealing, fix the order of the sums, so a seed gives the same result on
/// every run and machine (5,000 targets: 20 chunks for 2 cores to share).
pub const ESTEP_CHUNK_BLOCKS: usize = 8;

/// Template positions in f32 structure-of-arrays form, in slots: the leaves
/// of a kd-tree over the initial positions, each padded to [`LANES`] slots, so
/// every vector chunk holds nearby points (truncation skips whole chunks).
#[derive(Debug, Clone)]
pub struct TemplateSoa {
    /// Number of template points.
    pub m: usize,
    pub x: Vec<f32>,
    pub y: Vec<f32>,
    pub z: Vec<f32>,
    /// Added to squared distances: 0 for real points, +inf for padding (so
    /// padding never sets a column minimum and its exp is exactly 0).
    pub pad: Vec<f32>,
    /// Template row of each slot, [`PADDING`] for padding.
    pub order: Vec<u32>,
}

/// [`TemplateSoa::order`] of a padding slot.
pub const PADDING: u32 = u32::MAX;

impl TemplateSoa {
    pub fn new(points: &[[f64; 3]]) -> Self {
        let m = points.len();
        let mut idx: Vec<usize> = (0..m).collect();
        let mut leaves = Vec::new();
        kd_leaves(points, &mut idx, LANES, &mut leaves);
        let mut order = Vec::with_capacity(m + LANES);
        for leaf in leaves {
            order.extend(leaf.iter().map(|&i| i as u32));
            order.resize(order.len().div_ceil(LANES) * LANES, PADDING);
        }
        let slots = order.len();
        let mut soa = TemplateSoa {
            m,
            x: vec![0.0; slots],
            y: vec![0.0; slots],
            z: vec![0.0; slots],
            pad: order.iter().map(|&r| if r == PADDING { f32::INFINITY } else { 0.0 }).collect(),
            order,
        };
        soa.update(points);
        soa
    }

    /// New positions of the same points (rows as in [`TemplateSoa::new`]).
    pub fn update(&mut self, points: &[[f64; 3]]) {
        assert_eq!(points.len(), self.m);
        for (slot, &r) in self.order.iter().enumerate() {
            if r != PADDING {
                let p = points[r as usize];
                self.x[slot] = p[0] as f32;
                self.y[slot] = p[1] as f32;
                self.z[slot] = p[2] as f32;
            }
        }
    }
}

/// The target cloud cut into blocks of nearby points: the leaves of a kd-tree
/// split at block-size multiples along the longest side, built once (the target
/// does not move). Each block holds its points as f32 structure-of-arrays padded
/// to [`LANES`], their `|x|^2` in f64, and its bounding box (for truncation).
#[derive(Debug, Clone)]
pub struct TargetBlocks {
    pub n: usize,
    blocks: Vec<TargetBlock>,
}

#[derive(Debug, Clone)]
struct TargetBlock {
    len: usize,
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    /// `|x_n|^2` of the block's points, in f64, for `sum_n (P^T 1)_n |x_n|^2`.
    xx: Vec<f64>,
    lo: [f32; 3],
    hi: [f32; 3],
}

impl TargetBlocks {
    pub fn new(points: &[[f64; 3]]) -> Self {
        Self::with_block_size(points, BLOCK)
    }

    /// Blocks of at most `block` points (all full but one).
    pub fn with_block_size(points: &[[f64; 3]], block: usize) -> Self {
        let block = block.max(1);
        let mut idx: Vec<usize> = (0..points.len()).collect();
        let mut leaves = Vec::new();
        kd_leaves(points, &mut idx, block, &mut leaves);
        let blocks = leaves
            .into_iter()
            .map(|leaf| {
                let padded = leaf.len().div_ceil(LANES) * LANES;
                let mut b = TargetBlock {
                    len: leaf.len(),
                    x: vec![0.0; padded],
                    y: vec![0.0; padded],
                    z: vec![0.0; padded],
                    xx: Vec::with_capacity(leaf.len()),
                    lo: [f32::INFINITY; 3],
                    hi: [f32::NEG_INFINITY; 3],
                };
                for (i, &n) in leaf.iter().enumerate() {
                    let p = points[n];
                    let q = [p[0] as f32, p[1] as f32, p[2] as f32];
                    b.x[i] = q[0];
                    b.y[i] = q[1];
                    b.z[i] = q[2];
                    b.xx.push(p[0] * p[0] + p[1] * p[1] + p[2] * p[2]);
                    for d in 0..3 {
                        b.lo[d] = b.lo[d].min(q[d]);
                        b.hi[d] = b.hi[d].max(q[d]);
                    }
                }
                b
            })
            .collect();
        TargetBlocks { n: points.len(), blocks }
    }
}

/// Leaves of a kd-tree over `idx`: split along the bounding box's longest side
/// at a multiple of `block`, so every leaf but one holds exactly `block` points.
fn kd_leaves(points: &[[f64; 3]], idx: &mut [usize], block: usize, out: &mut Vec<Vec<usize>>) {
    if idx.len() <= block {
        if !idx.is_empty() {
            out.push(idx.to_vec());
        }
        return;
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for &i in idx.iter() {
        for d in 0..3 {
            lo[d] = lo[d].min(points[i][d]);
            hi[d] = hi[d].max(points[i][d]);
        }
    }
    let axis = (0..3).max_by(|&a, &b| (hi[a] - lo[a]).total_cmp(&(hi[b] - lo[b]))).unwrap_or(0);
    let at = idx.len().div_ceil(block) / 2 * block;
    idx.select_nth_unstable_by(at, |&a, &b| points[a][axis].total_cmp(&points[b][axis]));
    let (left, right) = idx.split_at_mut(at);
    kd_leaves(points, left, block, out);
    kd_leaves(points, right, block, out);
}

/// How the E-step runs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct EStepOptions {
    /// Blocks on the rayon thread pool (else on the calling thread, same blocks).
    pub parallel: bool,
    /// `Some(eps)`: per target block, skip the template points whose terms are
    /// all provably below `eps / M` of the block's targets' largest terms, so
    /// each column loses less than `eps` of its denominator ([`candidates`]);
    /// `None`: every pair.
    pub truncation: Option<f64>,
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
    /// (template, target) pairs whose term was evaluated (M N when dense).
    pub pairs: u64,
}

impl EStepStats {
    fn zeros(m: usize) -> Self {
        EStepStats { p1: vec![0.0; m], px: vec![[0.0; 3]; m], np: 0.0, pt1_xx: 0.0, sum_log_den: 0.0, pairs: 0 }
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
        self.pairs += other.pairs;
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

/// Smallest lane, by halving (vector min instructions; no NaN reaches it).
#[inline(always)]
fn hmin(mut v: [f32; LANES]) -> f32 {
    let mut w = LANES / 2;
    while w > 0 {
        for l in 0..w {
            v[l] = if v[l + w] < v[l] { v[l + w] } else { v[l] };
        }
        w /= 2;
    }
    v[0]
}

/// Sum of the lanes, by halving.
#[inline(always)]
fn hsum(mut v: [f32; LANES]) -> f32 {
    let mut w = LANES / 2;
    while w > 0 {
        for l in 0..w {
            v[l] += v[l + w];
        }
        w /= 2;
    }
    v[0]
}

/// Exponent below which [`fast_exp_neg`] returns 0.
pub const EXP_CUTOFF: f32 = -40.0;

/// Template points as the block kernel reads them: the first `m` entries of
/// padded SoA slices (padding has `pad = +inf`), with `index[j]` the
/// [`TemplateSoa`] slot of entry j (`None`: entry j is slot j); `real` points
/// among them.
#[derive(Clone, Copy)]
struct TemplateView<'a> {
    m: usize,
    real: usize,
    x: &'a [f32],
    y: &'a [f32],
    z: &'a [f32],
    pad: &'a [f32],
    index: Option<&'a [u32]>,
}

/// One target block folded into `out`; per target n, two passes over the view
/// (both vectorised over m):
/// 1. the shifted terms `e_mn`, kept in a view-long row, and their sum, the
///    column's denominator;
/// 2. `e_mn / den_n` times (1, x_n) added to view-long `P1`, `PX` accumulators,
///    which are added to `out` once per block.
///
/// `shift` holds each target's squared distance to its nearest template point
/// (the log-sum-exp shift, [`nearest2`]). Row and accumulators (at most 5 x 512
/// f32) stay in L1. This beats computing each `exp` twice (second pass
/// vectorised over the block's targets; 3.1 ns per pair on one core) and
/// storing a whole block's terms (up to 64 KB, out of L1; 2.5 ns): 1.4 ns.
#[inline(always)]
fn block_impl(
    t: TemplateView,
    order: &[u32],
    b: &TargetBlock,
    k: f32,
    c: f64,
    shift: &[f32],
    w: &mut Work,
    out: &mut EStepStats,
) {
    let cm = t.x.len();
    let (tx, ty, tz, tp) = (&t.x[..cm], &t.y[..cm], &t.z[..cm], &t.pad[..cm]);
    w.e.resize(cm, 0.0);
    for a in [&mut w.a1, &mut w.ax, &mut w.ay, &mut w.az] {
        a.clear();
        a.resize(cm, 0.0);
    }
    let (row, a1, ax, ay, az) = (&mut w.e[..cm], &mut w.a1[..cm], &mut w.ax[..cm], &mut w.ay[..cm], &mut w.az[..cm]);
    // Products of denominators (each in [1, 1e15]) between logarithms.
    let mut den_product = 1.0f64;
    for i in 0..b.len {
        let (x0, x1, x2) = (b.x[i], b.y[i], b.z[i]);
        let d_min = shift[i];
        let mut acc = [0.0f32; LANES];
        for ((((cx, cy), cz), pd), er) in tx
            .chunks_exact(LANES)
            .zip(ty.chunks_exact(LANES))
            .zip(tz.chunks_exact(LANES))
            .zip(tp.chunks_exact(LANES))
            .zip(row.chunks_exact_mut(LANES))
        {
            for l in 0..LANES {
                let dx = x0 - cx[l];
                let dy = x1 - cy[l];
                let dz = x2 - cz[l];
                let d2 = dx * dx + dy * dy + dz * dz;
                let v = fast_exp_neg((d2 + pd[l] - d_min) * k);
                er[l] = v;
                acc[l] += v;
            }
        }
        let sum = hsum(acc) as f64;
        let c_shift = if c > 0.0 { c * (-(k as f64) * d_min as f64).exp() } else { 0.0 };
        let den = sum + c_shift;
        if sum <= 0.0 || !den.is_finite() || c_shift > 1e15 {
            // Explained by the outlier component alone (or, with w = 0, by nothing).
            if c > 0.0 {
                out.sum_log_den += c.ln();
            }
            continue;
        }
        den_product *= den;
        if !(1e-250..=1e250).contains(&den_product) {
            out.sum_log_den += den_product.ln();
            den_product = 1.0;
        }
        out.sum_log_den += k as f64 * d_min as f64;
        let pt1 = sum / den;
        out.np += pt1;
        out.pt1_xx += pt1 * b.xx[i];
        let wi = (1.0 / den) as f32;
        let (wx, wy, wz) = (wi * x0, wi * x1, wi * x2);
        for m in 0..cm {
            let v = row[m];
            a1[m] += v * wi;
            ax[m] += v * wx;
            ay[m] += v * wy;
            az[m] += v * wz;
        }
    }
    out.sum_log_den += den_product.ln();
    out.pairs += (t.real * b.len) as u64;
    for j in 0..t.m {
        let slot = match t.index {
            Some(ix) => ix[j] as usize,
            None => j,
        };
        let r = order[slot];
        if r == PADDING {
            continue;
        }
        let r = r as usize;
        out.p1[r] += a1[j] as f64;
        let pxr = &mut out.px[r];
        pxr[0] += ax[j] as f64;
        pxr[1] += ay[j] as f64;
        pxr[2] += az[j] as f64;
    }
}

/// Per-worker buffers of [`block_impl`].
#[derive(Debug, Default)]
struct Work {
    e: Vec<f32>,
    a1: Vec<f32>,
    ax: Vec<f32>,
    ay: Vec<f32>,
    az: Vec<f32>,
}

/// Per-worker buffers: the gathered candidate template points of one block.
#[derive(Debug, Default)]
struct Scratch {
    x: Vec<f32>,
    y: Vec<f32>,
    z: Vec<f32>,
    pad: Vec<f32>,
    index: Vec<u32>,
    near: Vec<f32>,
    shift: Vec<f32>,
    work: Work,
}

/// Truncation for one target block B: gather into `s` the template points that
/// can matter to some target of B and return how many there are.
///
/// With `U^2 = min_m maxdist^2(t_m, B)`, every target n of B has its nearest
/// template point within U, so `d_min,n^2 <= U^2`. A template point with
/// `mindist^2(t_m, B) > U^2 + r2` therefore has `|x_n - t_m|^2 - d_min,n^2 > r2`
/// for every n of B: its shifted term is below `exp(-r2 / (2 sigma2))`. With
/// `r2 = 2 sigma2 ln(M / eps)` the at most M dropped terms of a column sum to
/// less than `eps`, while its denominator is at least 1 (the nearest point's
/// shifted term): the relative loss is below eps, as stated. Candidates keep all
/// their terms (the bound is per block, not per pair).
#[inline(always)]
fn candidates(t: &TemplateSoa, b: &TargetBlock, r2: f32, s: &mut Scratch) -> usize {
    let padded = t.x.len();
    s.near.clear();
    s.near.resize(padded, 0.0);
    let (lo, hi) = (b.lo, b.hi);
    let mut far = [f32::INFINITY; LANES];
    for ((((cx, cy), cz), pd), nr) in t
        .x
        .chunks_exact(LANES)
        .zip(t.y.chunks_exact(LANES))
        .zip(t.z.chunks_exact(LANES))
        .zip(t.pad.chunks_exact(LANES))
        .zip(s.near.chunks_exact_mut(LANES))
    {
        for l in 0..LANES {
            let c = [cx[l], cy[l], cz[l]];
            let mut near2 = 0.0f32;
            let mut far2 = 0.0f32;
            for d in 0..3 {
                let below = lo[d] - c[d];
                let above = c[d] - hi[d];
                let gap = below.max(above).max(0.0);
                let span = (c[d] - lo[d]).abs().max((hi[d] - c[d]).abs());
                near2 += gap * gap;
                far2 += span * span;
            }
            nr[l] = near2 + pd[l];
            let f = far2 + pd[l];
            far[l] = if f < far[l] { f } else { far[l] };
        }
    }
    let u2 = hmin(far);
    // Relative slack for f32 rounding of the bounds (it only keeps more points).
    let threshold = (u2 + r2) * (1.0 + 1e-4);
    let room = padded + LANES;
    for v in [&mut s.x, &mut s.y, &mut s.z, &mut s.pad] {
        v.resize(room, 0.0);
    }
    s.index.resize(room, 0);
    // Chunks (kd leaves of the template) without a candidate are skipped;
    // within the others a branch-free compaction writes every point and moves
    // the cursor on only for the kept ones (padding has near = +inf).
    let mut count = 0;
    let (sx, sy, sz, si) = (&mut s.x[..room], &mut s.y[..room], &mut s.z[..room], &mut s.index[..room]);
    for (ch, nr) in s.near.chunks_exact(LANES).enumerate() {
        let mut any = false;
        for l in 0..LANES {
            any |= nr[l] <= threshold;
        }
        if !any {
            continue;
        }
        for l in 0..LANES {
            let j = ch * LANES + l;
            sx[count] = t.x[j];
            sy[count] = t.y[j];
            sz[count] = t.z[j];
            si[count] = j as u32;
            count += (nr[l] <= threshold) as usize;
        }
    }
    pad_view(s, count);
    count
}

/// Padding after the first `count` gathered points: coordinates 0, `pad` +inf
/// (and 0 for the points themselves).
#[inline(always)]
fn pad_view(s: &mut Scratch, count: usize) {
    let padded = count.div_ceil(LANES) * LANES;
    s.pad[..count].fill(0.0);
    s.pad[count..padded].fill(f32::INFINITY);
    for v in [&mut s.x, &mut s.y, &mut s.z] {
        v[count..padded].fill(0.0);
    }
}

/// The view of the first `count` gathered points.
fn gathered(s: &Scratch, count: usize) -> TemplateView<'_> {
    let padded = count.div_ceil(LANES) * LANES;
    TemplateView {
        m: count,
        real: count,
        x: &s.x[..padded],
        y: &s.y[..padded],
        z: &s.z[..padded],
        pad: &s.pad[..padded],
        index: Some(&s.index[..count]),
    }
}

/// Each target's squared distance to its nearest point of the view (the
/// log-sum-exp shift) into `shift`; returns the largest.
#[inline(always)]
fn nearest2(t: TemplateView, b: &TargetBlock, shift: &mut [f32]) -> f32 {
    let mut worst = 0.0f32;
    for i in 0..b.len {
        let (x0, x1, x2) = (b.x[i], b.y[i], b.z[i]);
        let mut dmin = [f32::INFINITY; LANES];
        for (((cx, cy), cz), pd) in t
            .x
            .chunks_exact(LANES)
            .zip(t.y.chunks_exact(LANES))
            .zip(t.z.chunks_exact(LANES))
            .zip(t.pad.chunks_exact(LANES))
        {
            for l in 0..LANES {
                let dx = x0 - cx[l];
                let dy = x1 - cy[l];
                let dz = x2 - cz[l];
                let d2 = dx * dx + dy * dy + dz * dz + pd[l];
                dmin[l] = if d2 < dmin[l] { d2 } else { dmin[l] };
            }
        }
        let d = hmin(dmin);
        shift[i] = d;
        worst = worst.max(d);
    }
    worst
}

/// Keep the gathered candidates whose box distance is at most `threshold`
/// (in place, order kept, branch-free as in [`candidates`]).
#[inline(always)]
fn refilter(s: &mut Scratch, count: usize, threshold: f32) -> usize {
    let mut kept = 0;
    for j in 0..count {
        let m = s.index[j];
        s.x[kept] = s.x[j];
        s.y[kept] = s.y[j];
        s.z[kept] = s.z[j];
        s.index[kept] = m;
        kept += (s.near[m as usize] <= threshold) as usize;
    }
    pad_view(s, kept);
    kept
}

/// One block: truncated to its candidates when that leaves out at least a
/// tenth of the template, else dense. The candidates of [`candidates`] (a
/// bound through the box alone) are narrowed once more with the block's
/// actual largest nearest distance in place of `U`: the same argument with
/// `max_n d_min,n^2 <= U^2`.
#[inline(always)]
fn block_step(t: &TemplateSoa, b: &TargetBlock, k: f32, c: f64, r2: Option<f32>, out: &mut EStepStats, s: &mut Scratch) {
    let nb = b.x.len();
    s.shift.resize(nb.max(s.shift.len()), 0.0);
    if let Some(r2) = r2 {
        let mut count = candidates(t, b, r2, s);
        if 10 * count < 9 * t.m {
            let mut shift = std::mem::take(&mut s.shift);
            let threshold = (nearest2(gathered(s, count), b, &mut shift) + r2) * (1.0 + 1e-4);
            s.shift = shift;
            // Each target's nearest point has box distance <= its d_min <= the
            // largest, so it survives: the shifts stay exact.
            count = refilter(s, count, threshold);
            let mut work = std::mem::take(&mut s.work);
            block_impl(gathered(s, count), &t.order, b, k, c, &s.shift, &mut work, out);
            s.work = work;
            return;
        }
    }
    let full = TemplateView { m: t.x.len(), real: t.m, x: &t.x, y: &t.y, z: &t.z, pad: &t.pad, index: None };
    nearest2(full, b, &mut s.shift);
    block_impl(full, &t.order, b, k, c, &s.shift, &mut s.work, out);
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
fn block_avx2(t: &TemplateSoa, b: &TargetBlock, k: f32, c: f64, r2: Option<f32>, out: &mut EStepStats, s: &mut Scratch) {
    block_step(t, b, k, c, r2, out, s)
}

fn block(t: &TemplateSoa, b: &TargetBlock, k: f32, c: f64, r2: Option<f32>, out: &mut EStepStats, s: &mut Scratch) {
    #[cfg(target_arch = "x86_64")]
    {
        if std::is_x86_feature_detected!("avx2") && std::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports the features the function was compiled for.
            return unsafe { block_avx2(t, b, k, c, r2, out, s) };
        }
    }
    block_step(t, b, k, c, r2, out, s)
}

/// The outlier constant `c = (2 pi sigma2)^(D/2) w/(1-w) M/N` of CPD (D = 3).
pub fn outlier_constant(sigma2: f64, w: f64, m: usize, n: usize) -> f64 {
    (2.0 * std::f64::consts::PI * sigma2).powf(1.5) * w / (1.0 - w) * m as f64 / n as f64
}

/// The truncation radius `r2 = 2 sigma2 ln(M / eps)` (squared, see
/// [`candidates`]), or `None` for the dense E-step.
pub fn truncation_radius2(sigma2: f64, m: usize, eps: Option<f64>) -> Option<f32> {
    let eps = eps?;
    let r2 = 2.0 * sigma2 * (m as f64 / eps).ln();
    (eps > 0.0 && eps < 1.0 && r2.is_finite() && r2 > 0.0 && r2 < f32::MAX as f64).then_some(r2 as f32)
}

/// Run the E-step for template positions `t` (already in `soa`), target blocks `x`.
pub fn expectation(soa: &TemplateSoa, x: &TargetBlocks, sigma2: f64, w: f64, opt: EStepOptions) -> EStepStats {
    let m = soa.m;
    let k = (-0.5 / sigma2) as f32;
    let c = outlier_constant(sigma2, w, m, x.n);
    let r2 = truncation_radius2(sigma2, m, opt.truncation);
    // One chunk of blocks into fresh sums; the scratch buffers are reused
    // between chunks (their contents never reach the sums).
    let chunk_stats = |s: &mut Scratch, chunk: &[TargetBlock]| {
        let mut acc = EStepStats::zeros(m);
        for b in chunk {
            block(soa, b, k, c, r2, &mut acc, s);
        }
        acc
    };
    let sums = if opt.parallel {
        // Fixed chunks of blocks summed in chunk order: rayon's fold/reduce
        // splits where work-stealing happens to, so the float sums (and the
        // registration, the grasps, a marginal lift) changed from run to run
        // of the same seed at ~1e-9.
        let parts: Vec<EStepStats> =
            x.blocks.par_chunks(ESTEP_CHUNK_BLOCKS).map_init(Scratch::default, chunk_stats).collect();
        parts.into_iter().reduce(EStepStats::add)
    } else {
        // The same chunks in the same order as the parallel path, so
        // `--serial` gives the same bits.
        let mut s = Scratch::default();
        x.blocks.chunks(ESTEP_CHUNK_BLOCKS).map(|chunk| chunk_stats(&mut s, chunk)).reduce(EStepStats::add)
    };
    sums.unwrap_or_else(|| EStepStats::zeros(m))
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
        out.pairs += m as u64;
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

    /// Every sum of `s` as bits, to compare two E-steps exactly.
    fn stats_bits(s: &EStepStats) -> (Vec<u64>, Vec<u64>, [u64; 3], u64) {
        (s.p1.iter().map(|v| v.to_bits()).collect(), s.px.iter().flatten().map(|v| v.to_bits()).collect(), [s.np, s.pt1_xx, s.sum_log_den].map(f64::to_bits), s.pairs)
    }

    const DENSE: EStepOptions = EStepOptions { parallel: true, truncation: None };

    #[test]
    fn streamed_estep_matches_reference() {
        let t = lcg_points(37, 1, 1.0); // not a multiple of LANES: padding must not leak
        let x = lcg_points(300, 2, 1.2);
        let xb = TargetBlocks::new(&x);
        // (1e-4, 0): most columns lie beyond exp(-40) of every template point
        // and must still normalise onto their nearest ones, as in f64.
        for &(sigma2, w) in &[(0.5, 0.1), (0.01, 0.0), (0.05, 0.5), (1e-4, 0.0)] {
            let soa = TemplateSoa::new(&t);
            let fast = expectation(&soa, &xb, sigma2, w, DENSE);
            let serial = expectation(&soa, &xb, sigma2, w, EStepOptions { parallel: false, ..DENSE });
            let slow = expectation_reference(&t, &x, sigma2, w);
            assert_eq!(fast.pairs, (t.len() * x.len()) as u64);
            // Serial and parallel sum the same chunks in the same order.
            assert_eq!(stats_bits(&fast), stats_bits(&serial), "sigma2 {sigma2} w {w}: serial differs");
            let rel = |a: f64, b: f64| (a - b).abs() / b.abs().max(1e-9);
            assert!(rel(fast.np, slow.np) < 1e-5, "sigma2 {sigma2} w {w}: np {} vs {}", fast.np, slow.np);
            assert!(rel(fast.pt1_xx, slow.pt1_xx) < 1e-5);
            assert!(rel(fast.sum_log_den, slow.sum_log_den) < 1e-5);
            for m in 0..t.len() {
                assert!((fast.p1[m] - slow.p1[m]).abs() < 1e-5 * slow.np.max(1.0));
                for d in 0..3 {
                    assert!((fast.px[m][d] - slow.px[m][d]).abs() < 1e-5 * slow.np.max(1.0));
                }
            }
        }
    }

    /// The parallel E-step gives the same bits on 1, 2 or 4 threads and on every
    /// repetition: its sums go in a fixed order, whatever rayon's work-stealing
    /// does (a fold/reduce left 1e-9 differences that a marginal lift turned
    /// into different bench outcomes for one seed).
    #[test]
    fn parallel_estep_is_bit_identical_across_threads_and_runs() {
        let t = lcg_points(300, 11, 1.0);
        let x = lcg_points(5000, 12, 1.1);
        let xb = TargetBlocks::new(&x);
        let soa = TemplateSoa::new(&t);
        let run = |threads: usize, truncation: Option<f64>| {
            let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().unwrap();
            pool.install(|| expectation(&soa, &xb, 0.01, 0.1, EStepOptions { parallel: true, truncation }))
        };
        for truncation in [None, Some(1e-6)] {
            let one = run(1, truncation);
            // 5000 points fill several chunks: the serial path must still agree.
            let serial = expectation(&soa, &xb, 0.01, 0.1, EStepOptions { parallel: false, truncation });
            assert!(stats_bits(&one) == stats_bits(&serial), "serial, truncation {truncation:?}: np {} vs {}", serial.np, one.np);
            for threads in [2, 4, 4, 2, 4] {
                let other = run(threads, truncation);
                assert!(stats_bits(&one) == stats_bits(&other), "{threads} threads, truncation {truncation:?}: np {} vs {}", other.np, one.np);
            }
        }
    }

    #[test]
    fn kd_blocks_partition_the_target() {
        let x = lcg_points(1000, 5, 2.0);
        let b = TargetBlocks::with_block_size(&x, 64);
        assert_eq!(b.blocks.iter().map(|b| b.len).sum::<usize>(), 1000);
        assert_eq!(b.blocks.iter().filter(|b| b.len != 64).count(), 1, "all blocks full but one");
        // Every point of a block lies in its box; the boxes do not overlap (their
        // volumes add up to at most the cloud's 8) and are compact: 16 leaves
        // of a cube are split about 4 times along alternating sides, so no side
        // is longer than about half the cube's 2.
        let mut volume = 0.0;
        let mut longest = 0.0f64;
        for bl in &b.blocks {
            for i in 0..bl.len {
                let q = [bl.x[i], bl.y[i], bl.z[i]];
                assert!((0..3).all(|d| bl.lo[d] <= q[d] && q[d] <= bl.hi[d]));
            }
            volume += (0..3).map(|d| (bl.hi[d] - bl.lo[d]) as f64).product::<f64>();
            longest = longest.max((0..3).map(|d| (bl.hi[d] - bl.lo[d]) as f64).fold(0.0, f64::max));
        }
        assert!(volume <= 8.0, "blocks' boxes cover {volume} of the cloud's 8");
        assert!(longest < 1.2, "longest block side {longest} of 2");
    }

    /// The truncated E-step on a surface (targets = template points + noise,
    /// as in registration): each column loses less than eps of its mass, so
    /// against the dense f32 path `sum_m |P1_m - P1dense_m|` is at most
    /// `2 eps N` plus rounding (a slack 20 times below that bound at eps = 1e-6);
    /// against the f64 reference it adds the dense path's own f32 error; and the
    /// truncation must actually skip most pairs once sigma is small.
    #[test]
    fn truncated_estep_matches_dense_within_its_bound() {
        // Template on a sphere of radius 0.5 (a surface, as chairs are).
        let t: Vec<[f64; 3]> = lcg_points(400, 3, 1.0)
            .into_iter()
            .map(|p| {
                let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt() / 0.5;
                [p[0] / r, p[1] / r, p[2] / r]
            })
            .collect();
        let x: Vec<[f64; 3]> = (0..4000)
            .map(|i| {
                let p = t[i % t.len()];
                let e = lcg_points(1, 100 + i as u64, 0.02)[0];
                [p[0] + e[0], p[1] + e[1], p[2] + e[2]]
            })
            .collect();
        let xb = TargetBlocks::new(&x);
        let soa = TemplateSoa::new(&t);
        for &eps in &[1e-6, 1e-3] {
            for &(sigma2, w) in &[(0.1, 0.0), (0.01, 0.0), (1e-3, 0.0), (1e-3, 0.2), (1e-4, 0.0)] {
                let tr = expectation(&soa, &xb, sigma2, w, EStepOptions { parallel: true, truncation: Some(eps) });
                let dense = expectation(&soa, &xb, sigma2, w, DENSE);
                let slow = expectation_reference(&t, &x, sigma2, w);
                let n = x.len() as f64;
                let l1: f64 = tr.p1.iter().zip(&slow.p1).map(|(a, b)| (a - b).abs()).sum();
                let l1_dense: f64 = dense.p1.iter().zip(&slow.p1).map(|(a, b)| (a - b).abs()).sum();
                assert!(l1 <= 2.0 * eps * n + l1_dense + 1e-4 * n, "eps {eps} sigma2 {sigma2}: L1 {l1} (dense {l1_dense})");
                let own: f64 = tr.p1.iter().zip(&dense.p1).map(|(a, b)| (a - b).abs()).sum();
                let own_x: f64 = tr.px.iter().zip(&dense.px).map(|(a, b)| (0..3).map(|d| (a[d] - b[d]).abs()).sum::<f64>()).sum();
                // the truncation's own loss, against the same f32 arithmetic with
                // nothing skipped: within 2 eps N plus summation-order rounding
                // (measured up to 1.1e-4 here at eps 1e-6, against a bound of 8e-3)
                assert!(own <= 2.0 * eps * n + 1e-7 * n, "eps {eps} sigma2 {sigma2}: L1 to dense f32 {own} > {}", 2.0 * eps * n);
                assert!(own_x <= 3.0 * (2.0 * eps * n + 1e-7 * n), "eps {eps} sigma2 {sigma2}: PX L1 to dense f32 {own_x}");
                let lx: f64 =
                    tr.px.iter().zip(&slow.px).map(|(a, b)| (0..3).map(|d| (a[d] - b[d]).abs()).sum::<f64>()).sum();
                assert!(lx <= 3.0 * (2.0 * eps * n + 1e-4 * n), "eps {eps} sigma2 {sigma2}: PX L1 {lx}");
                assert!((tr.np - slow.np).abs() <= eps * n + 1e-5 * n);
                assert!((tr.sum_log_den - slow.sum_log_den).abs() <= eps * n + 1e-5 * n.max(slow.sum_log_den.abs()));
                let share = tr.pairs as f64 / dense.pairs as f64;
                if sigma2 <= 1e-3 {
                    assert!(share < 0.3, "eps {eps} sigma2 {sigma2}: truncation kept {share:.2} of the pairs");
                }
            }
        }
    }
}
