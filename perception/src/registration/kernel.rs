//! Gaussian kernel of CPD's displacement field and its low-rank approximation.
//!
//! `G_ij = exp(-|y_i - y_j|^2 / (2 beta^2))` over the template points. CPD's
//! M-step solves an M x M system in G every iteration; the CPD paper (Myronenko &
//! Song 2010, section 4.2) replaces G by its K dominant eigenpairs `Q Lambda Q^T`
//! so the solve shrinks to K x K (Woodbury). The eigenpairs are found here by
//! randomised subspace iteration (Halko, Martinsson & Tropp 2011): multiply G with
//! a seeded random block, re-orthonormalise a few times, then solve the small
//! Rayleigh-Ritz problem. Since `trace(G) = M`, `sum(Lambda) / M` says how much of
//! the kernel the approximation keeps.

use nalgebra::{DMatrix, DVector};

/// The dense kernel matrix.
pub fn gaussian_kernel(y: &[[f64; 3]], beta: f64) -> DMatrix<f64> {
    let m = y.len();
    let k = -0.5 / (beta * beta);
    let mut g = DMatrix::zeros(m, m);
    for i in 0..m {
        g[(i, i)] = 1.0;
        for j in 0..i {
            let d2 = (y[i][0] - y[j][0]).powi(2) + (y[i][1] - y[j][1]).powi(2) + (y[i][2] - y[j][2]).powi(2);
            let v = (d2 * k).exp();
            g[(i, j)] = v;
            g[(j, i)] = v;
        }
    }
    g
}

/// `G ~ Q diag(lambda) Q^T` with orthonormal columns of Q, lambda descending.
#[derive(Debug, Clone)]
pub struct LowRankKernel {
    pub q: DMatrix<f64>,
    pub lambda: DVector<f64>,
    /// `sum(lambda) / trace(G)`: the share of the kernel kept.
    pub captured: f64,
}

/// Seeded uniform numbers in [-1, 1) (splitmix64): the random block needs no
/// more than this and the crate stays free of an RNG dependency.
fn random_block(rows: usize, cols: usize, seed: u64) -> DMatrix<f64> {
    let mut s = seed ^ 0x9E37_79B9_7F4A_7C15;
    DMatrix::from_fn(rows, cols, |_, _| {
        s = s.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = s;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    })
}

/// The `rank` dominant eigenpairs of the symmetric positive semi-definite `g`.
/// At most `power_iterations` subspace iterations (4 is plenty for a Gaussian
/// kernel, whose spectrum decays fast); they stop early once the subspace is
/// invariant to working precision, i.e. the Rayleigh-Ritz residual
/// `||G Q - Q (Q^T G Q)||_F` is below `1e-10 ||Q^T G Q||_F`. A wide kernel
/// gets there with none: `register` with the default beta = 14 on each of
/// ../shared/cpd's templates reports `kernel_iterations` 0, the range finder's
/// first product `G R` already spans the subspace. `seed` fixes the random start.
pub fn low_rank_kernel(g: &DMatrix<f64>, rank: usize, power_iterations: usize, seed: u64) -> LowRankKernel {
    low_rank_kernel_counted(g, rank, power_iterations, seed).0
}

/// [`low_rank_kernel`] and the number of subspace iterations it ran (products
/// `G Q` re-orthogonalised after the first `G R`; 0 when the first settled,
/// at most `power_iterations`).
pub fn low_rank_kernel_counted(
    g: &DMatrix<f64>,
    rank: usize,
    power_iterations: usize,
    seed: u64,
) -> (LowRankKernel, usize) {
    let m = g.nrows();
    let rank = rank.clamp(1, m);
    let oversample = (rank + 10).min(m);
    let mut iterations = 0;
    let (basis, evals) = if oversample >= m || 2 * oversample >= m {
        // Small problem: the full eigendecomposition is as cheap.
        let e = nalgebra::SymmetricEigen::new(g.clone());
        (e.eigenvectors, e.eigenvalues)
    } else {
        let mut q = (g * random_block(m, oversample, seed)).qr().q();
        loop {
            let z = g * &q;
            let b = q.transpose() * &z;
            let settled = (&z - &q * &b).norm() <= 1e-10 * b.norm();
            if settled || iterations >= power_iterations {
                let b = (&b + b.transpose()) * 0.5;
                let e = nalgebra::SymmetricEigen::new(b);
                break (q * e.eigenvectors, e.eigenvalues);
            }
            q = z.qr().q();
            iterations += 1;
        }
    };
    let mut order: Vec<usize> = (0..evals.len()).collect();
    order.sort_by(|&a, &b| evals[b].total_cmp(&evals[a]));
    let top = evals[order[0]].max(0.0);
    let keep: Vec<usize> =
        order.into_iter().take(rank).filter(|&i| evals[i] > 1e-12 * top.max(1e-300)).collect();
    let q = DMatrix::from_fn(m, keep.len(), |r, c| basis[(r, keep[c])]);
    let lambda = DVector::from_iterator(keep.len(), keep.iter().map(|&i| evals[i]));
    let captured = lambda.sum() / g.trace();
    (LowRankKernel { q, lambda, captured }, iterations)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn grid(n: usize) -> Vec<[f64; 3]> {
        let mut v = Vec::new();
        for i in 0..n {
            for j in 0..n {
                v.push([i as f64 / n as f64, j as f64 / n as f64, ((i * j) % 5) as f64 * 0.02]);
            }
        }
        v
    }

    #[test]
    fn low_rank_matches_full_eigendecomposition() {
        let y = grid(12); // 144 points
        let g = gaussian_kernel(&y, 0.3);
        let full = nalgebra::SymmetricEigen::new(g.clone());
        let mut ev: Vec<f64> = full.eigenvalues.iter().copied().collect();
        ev.sort_by(|a, b| b.total_cmp(a));
        let lr = low_rank_kernel(&g, 20, 4, 7);
        for k in 0..20 {
            assert!((lr.lambda[k] - ev[k]).abs() < 1e-6 * ev[0], "eigenvalue {k}: {} vs {}", lr.lambda[k], ev[k]);
        }
        // Orthonormal columns and a good reconstruction where the spectrum is kept.
        let qtq = lr.q.transpose() * &lr.q;
        assert!((qtq - DMatrix::identity(20, 20)).amax() < 1e-9);
        let rec = &lr.q * DMatrix::from_diagonal(&lr.lambda) * lr.q.transpose();
        let err = (rec - &g).amax();
        assert!(err <= ev[20] * 1.01 + 1e-9, "reconstruction error {err} vs next eigenvalue {}", ev[20]);
        assert!(lr.captured > 0.0 && lr.captured <= 1.0 + 1e-12);
    }

    /// A wide kernel (beta three times the cloud's extent, as chairlift's
    /// default) settles after fewer subspace iterations than the cap and still
    /// gives the full eigendecomposition's pairs; a narrow one uses the cap.
    #[test]
    fn wide_kernel_stops_early_and_stays_exact() {
        let y = grid(12);
        let g = gaussian_kernel(&y, 3.0);
        let full = nalgebra::SymmetricEigen::new(g.clone());
        let mut ev: Vec<f64> = full.eigenvalues.iter().copied().collect();
        ev.sort_by(|a, b| b.total_cmp(a));
        let (lr, iterations) = low_rank_kernel_counted(&g, 20, 4, 7);
        assert!(iterations < 4, "{iterations} subspace iterations");
        for k in 0..lr.lambda.len() {
            assert!((lr.lambda[k] - ev[k]).abs() < 1e-9 * ev[0], "eigenvalue {k}: {} vs {}", lr.lambda[k], ev[k]);
        }
        let rec = &lr.q * DMatrix::from_diagonal(&lr.lambda) * lr.q.transpose();
        assert!((rec - &g).amax() < 1e-9 * ev[0]);
        let (_, narrow) = low_rank_kernel_counted(&gaussian_kernel(&y, 0.3), 20, 4, 7);
        assert_eq!(narrow, 4);
    }
}
