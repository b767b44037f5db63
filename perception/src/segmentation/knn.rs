//! Exact k nearest neighbours for every point of a cloud, fast on voxelised data.
//!
//! The points are bucketed into a uniform grid of cubic cells; each cell gathers
//! the candidates of its 3 × 3 × 3 block once, and each of its points keeps the k
//! nearest candidates (`select_nth_unstable`, no full sort). The answer is exact
//! whenever the k-th distance is within the block, i.e. not farther than the
//! query's distance to the block's faces; every other query (sparse regions,
//! thin parts, fewer than k candidates) goes to the k-d tree (kiddo), so the
//! result always equals a k-d tree's. On a voxelised surface almost every query
//! is answered by the grid, which does the same work as a k-d tree search with
//! no tree descent and no heap, and shares the candidate gathering across a cell.

use std::collections::HashMap;
use std::num::NonZero;
use std::sync::OnceLock;

use kiddo::SquaredEuclidean;
use nalgebra::Point3;
use rayon::prelude::*;

use super::kdtree::{build_tree, key, Tree};

/// A neighbour: squared distance and index. The query itself is included (d2 = 0).
pub type Neighbour = (f64, u32);

/// Grid cell edge for `k` neighbours among points spaced about `spacing` apart
/// on surfaces: just above the k-th neighbour distance s·sqrt(k / pi).
pub fn cell_for(k: usize, spacing: f64) -> f64 {
    spacing * (k as f64 / 3.0).sqrt().max(1.0)
}

/// For every point i, calls `f(i, neighbours)` with its `k` nearest points
/// (itself included, in no particular order; fewer only if the cloud is
/// smaller) and collects the results in point order.
pub fn knn_map<R, F>(points: &[Point3<f64>], k: usize, cell: f64, f: F) -> Vec<R>
where
    R: Send + Default + Clone,
    F: Fn(usize, &[Neighbour]) -> R + Sync,
{
    let n = points.len();
    let k = k.min(n);
    if n == 0 || k == 0 {
        return vec![R::default(); n];
    }
    let tree: OnceLock<Tree> = OnceLock::new();
    let by_tree = |i: usize, buf: &mut Vec<Neighbour>| {
        let t = tree.get_or_init(|| build_tree(points));
        buf.clear();
        let found = t.nearest_n::<SquaredEuclidean>(&key(&points[i]), NonZero::new(k).expect("k > 0"));
        buf.extend(found.iter().map(|nb| (nb.distance, nb.item)));
    };
    let Some(grid) = Grid::new(points, cell) else {
        // Degenerate extent (or far too many cells): the tree answers everything.
        return (0..n)
            .into_par_iter()
            .map_init(Vec::new, |buf, i| {
                by_tree(i, buf);
                f(i, buf)
            })
            .collect();
    };
    let per_cell: Vec<Vec<(u32, R)>> = (0..grid.cells.len())
        .into_par_iter()
        .map_init(
            || (Vec::<(Point3<f64>, u32)>::new(), Vec::<Neighbour>::new()),
            |(cand, buf), c| {
                grid.gather_block(c, points, cand);
                let (start, end) = (grid.cells[c].1, grid.cells[c].2);
                let mut out = Vec::with_capacity(end - start);
                for &i in &grid.order[start..end] {
                    let i = i as usize;
                    let p = points[i];
                    buf.clear();
                    buf.extend(cand.iter().map(|(q, j)| ((q - p).norm_squared(), *j)));
                    let exact = buf.len() >= k && {
                        buf.select_nth_unstable_by(k - 1, |a, b| a.0.total_cmp(&b.0));
                        let reach = grid.guaranteed_radius(&p, grid.cells[c].0);
                        buf[k - 1].0 <= reach * reach
                    };
                    if exact {
                        buf.truncate(k);
                    } else {
                        by_tree(i, buf);
                    }
                    out.push((i as u32, f(i, buf)));
                }
                out
            },
        )
        .collect();
    let mut result = vec![R::default(); n];
    for cell in per_cell {
        for (i, r) in cell {
            result[i as usize] = r;
        }
    }
    result
}

/// Points sorted by cell; `cells[c] = (cell coordinates, start, end)` into `order`.
struct Grid {
    lo: Point3<f64>,
    cell: f64,
    order: Vec<u32>,
    cells: Vec<([i32; 3], usize, usize)>,
    index: HashMap<[i32; 3], u32>,
}

impl Grid {
    fn new(points: &[Point3<f64>], cell: f64) -> Option<Grid> {
        if !(cell.is_finite() && cell > 0.0) {
            return None;
        }
        let mut lo = points[0];
        let mut hi = points[0];
        for p in points {
            for a in 0..3 {
                lo[a] = lo[a].min(p[a]);
                hi[a] = hi[a].max(p[a]);
            }
        }
        let extent = (0..3).map(|a| (hi[a] - lo[a]) / cell).fold(0.0, f64::max);
        if extent.is_nan() || extent >= 1e6 {
            return None;
        }
        let coord = |p: &Point3<f64>| [0, 1, 2].map(|a| ((p[a] - lo[a]) / cell).floor() as i32);
        let mut keyed: Vec<([i32; 3], u32)> = points.iter().enumerate().map(|(i, p)| (coord(p), i as u32)).collect();
        keyed.par_sort_unstable();
        let order: Vec<u32> = keyed.iter().map(|k| k.1).collect();
        let mut cells = Vec::new();
        let mut start = 0;
        for i in 1..=keyed.len() {
            if i == keyed.len() || keyed[i].0 != keyed[start].0 {
                cells.push((keyed[start].0, start, i));
                start = i;
            }
        }
        let index = cells.iter().enumerate().map(|(c, cell)| (cell.0, c as u32)).collect();
        Some(Grid { lo, cell, order, cells, index })
    }

    /// All points of the 3 × 3 × 3 cells around cell `c`.
    fn gather_block(&self, c: usize, points: &[Point3<f64>], out: &mut Vec<(Point3<f64>, u32)>) {
        out.clear();
        let [x, y, z] = self.cells[c].0;
        for dx in -1..=1 {
            for dy in -1..=1 {
                for dz in -1..=1 {
                    if let Some(&nc) = self.index.get(&[x + dx, y + dy, z + dz]) {
                        let (_, s, e) = self.cells[nc as usize];
                        out.extend(self.order[s..e].iter().map(|&j| (points[j as usize], j)));
                    }
                }
            }
        }
    }

    /// Every point within this distance of `p` (in cell `cell`) lies in its block.
    fn guaranteed_radius(&self, p: &Point3<f64>, cell: [i32; 3]) -> f64 {
        (0..3)
            .map(|a| {
                let lo = self.lo[a] + (cell[a] as f64 - 1.0) * self.cell;
                let hi = self.lo[a] + (cell[a] as f64 + 2.0) * self.cell;
                (p[a] - lo).min(hi - p[a])
            })
            .fold(f64::INFINITY, f64::min)
            .max(0.0)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};

    /// The grid's answer equals the k-d tree's, as sets of distances, on a cloud
    /// with dense surfaces, sparse stragglers and a thin line.
    #[test]
    fn equals_the_kd_tree() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut points = Vec::new();
        for i in 0..60 {
            for j in 0..60 {
                points.push(Point3::new(i as f64 * 0.02, j as f64 * 0.02, rng.random_range(-0.003..0.003)));
            }
        }
        for _ in 0..200 {
            points.push(Point3::new(rng.random_range(-1.0..2.0), rng.random_range(-1.0..2.0), rng.random_range(0.0..1.0)));
        }
        for i in 0..40 {
            points.push(Point3::new(0.5, 0.5, 0.1 + i as f64 * 0.02));
        }
        let tree = build_tree(&points);
        for k in [1, 7, 51] {
            let got = knn_map(&points, k, cell_for(k, 0.02), |_, nb| {
                let mut d: Vec<f64> = nb.iter().map(|n| n.0).collect();
                d.sort_by(f64::total_cmp);
                d
            });
            for (i, p) in points.iter().enumerate() {
                let want: Vec<f64> = tree
                    .nearest_n::<SquaredEuclidean>(&key(p), NonZero::new(k).unwrap())
                    .iter()
                    .map(|n| n.distance)
                    .collect();
                assert_eq!(got[i].len(), k);
                for (a, b) in got[i].iter().zip(&want) {
                    assert!((a - b).abs() < 1e-12, "point {i}, k {k}: {:?} vs {:?}", got[i], want);
                }
            }
        }
    }

    #[test]
    fn tiny_clouds() {
        let points = vec![Point3::new(0.0, 0.0, 0.0), Point3::new(1.0, 0.0, 0.0)];
        let counts = knn_map(&points, 5, 0.1, |_, nb| nb.len());
        assert_eq!(counts, vec![2, 2]);
        let same = vec![Point3::new(0.5, 0.5, 0.5); 10];
        assert_eq!(knn_map(&same, 3, 0.1, |_, nb| nb.len()), vec![3; 10]);
        assert!(knn_map(&[] as &[Point3<f64>], 3, 0.1, |_, nb| nb.len()).is_empty());
    }
}
