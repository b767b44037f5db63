//! Euclidean clustering (Rusu 2009): connected components of the graph linking
//! points closer than `tolerance`.
//!
//! Exact, on a grid instead of one radius search per point: with cells of edge
//! tolerance / sqrt(3), two points in one cell are always linked, so each cell
//! is one node; two cells are joined (union-find) as soon as one pair of their
//! points is within the tolerance, checked only for cells near enough for that to
//! be possible. With the paper's 0.2 m tolerance a radius search returns hundreds
//! of points each time; here most cell pairs are decided by their first pair.

use std::collections::HashMap;

use nalgebra::Point3;

/// All clusters of at least `min_points` points, largest first (ties: lowest
/// first index first). Each cluster lists point indices in ascending order.
pub fn euclidean_clusters(points: &[Point3<f64>], tolerance: f64, min_points: usize) -> Vec<Vec<usize>> {
    if points.is_empty() || !(tolerance.is_finite() && tolerance > 0.0) {
        return Vec::new();
    }
    let cell = tolerance / 3f64.sqrt() * (1.0 - 1e-9);
    let key = |p: &Point3<f64>| [p.x, p.y, p.z].map(|c| (c / cell).floor() as i64);
    let mut cells: HashMap<[i64; 3], Vec<usize>> = HashMap::new();
    for (i, p) in points.iter().enumerate() {
        cells.entry(key(p)).or_default().push(i);
    }
    let keys: Vec<[i64; 3]> = cells.keys().copied().collect();
    let slot: HashMap<[i64; 3], usize> = keys.iter().enumerate().map(|(i, k)| (*k, i)).collect();
    let mut parent: Vec<usize> = (0..keys.len()).collect();
    let r2 = tolerance * tolerance;
    let offsets = neighbour_offsets();
    for (a, ka) in keys.iter().enumerate() {
        for d in &offsets {
            let kb = [ka[0] + d[0], ka[1] + d[1], ka[2] + d[2]];
            let Some(&b) = slot.get(&kb) else { continue };
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra == rb {
                continue;
            }
            let linked = cells[ka]
                .iter()
                .any(|&i| cells[&kb].iter().any(|&j| (points[i] - points[j]).norm_squared() <= r2));
            if linked {
                parent[ra.max(rb)] = ra.min(rb);
            }
        }
    }
    let mut groups: HashMap<usize, Vec<usize>> = HashMap::new();
    for (a, k) in keys.iter().enumerate() {
        let r = find(&mut parent, a);
        groups.entry(r).or_default().extend_from_slice(&cells[k]);
    }
    let mut clusters: Vec<Vec<usize>> = groups
        .into_values()
        .filter(|g| g.len() >= min_points)
        .map(|mut g| {
            g.sort_unstable();
            g
        })
        .collect();
    clusters.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
    clusters
}

/// The clusters lying under or over the `object` cluster: those of at least
/// `min_points` points of which at least half fall inside the object's xy
/// bounding box. Returns their positions in `clusters` (ascending).
///
/// Why: a chair is one object but not always one connected cloud. A desk
/// chair's gas column is hidden under its seat from both cameras, so the star
/// base (the five legs, 0.03-0.26 m up) is 0.13 m below the lowest seen seat
/// point at the seat's edge and more than the 0.2 m tolerance from any of it:
/// measured on the benchmark's desk chairs, 6 of 7 split into seat-and-back
/// (2,400-3,500 points) and base (690-860 points), and keeping the largest
/// removed the base. A neighbouring object beside the chair (more than the
/// tolerance away) lies outside its footprint and stays out.
pub fn stacked_clusters(points: &[Point3<f64>], clusters: &[Vec<usize>], object: usize, min_points: usize) -> Vec<usize> {
    let Some(obj) = clusters.get(object) else { return Vec::new() };
    let (mut lo, mut hi) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
    for &i in obj {
        for a in 0..2 {
            lo[a] = lo[a].min(points[i][a]);
            hi[a] = hi[a].max(points[i][a]);
        }
    }
    let inside = |i: usize| (0..2).all(|a| (lo[a]..=hi[a]).contains(&points[i][a]));
    (0..clusters.len())
        .filter(|&k| k != object && clusters[k].len() >= min_points)
        .filter(|&k| 2 * clusters[k].iter().filter(|&&i| inside(i)).count() >= clusters[k].len())
        .collect()
}

/// Half of the cell offsets whose cells can hold two points within the
/// tolerance (cell edge = tolerance / sqrt 3): the gap between cells offset by d
/// is edge * |(max(|d_i| - 1, 0))_i|, which must be below sqrt(3) edges.
fn neighbour_offsets() -> Vec<[i64; 3]> {
    let mut out = Vec::new();
    for dx in -2i64..=2 {
        for dy in -2i64..=2 {
            for dz in -2i64..=2 {
                let d = [dx, dy, dz];
                if d <= [0, 0, 0] {
                    continue; // the other half, and the cell itself
                }
                let gap2: i64 = d.iter().map(|c| (c.abs() - 1).max(0).pow(2)).sum();
                if gap2 < 3 {
                    out.push(d);
                }
            }
        }
    }
    out
}

fn find(parent: &mut [usize], mut a: usize) -> usize {
    while parent[a] != a {
        parent[a] = parent[parent[a]];
        a = parent[a];
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn separates_blobs_by_gap_and_drops_small_ones() {
        let mut points = Vec::new();
        // blob A: 10 x 10 grid at spacing 0.05 (connected at 0.2)
        for i in 0..10 {
            for j in 0..10 {
                points.push(Point3::new(i as f64 * 0.05, j as f64 * 0.05, 0.0));
            }
        }
        // blob B: a 6-point line 0.5 m away from A
        for i in 0..6 {
            points.push(Point3::new(1.0 + i as f64 * 0.1, 0.0, 0.0));
        }
        // a chain: points 0.19 apart stay one cluster
        for i in 0..5 {
            points.push(Point3::new(0.0, 2.0 + i as f64 * 0.19, 0.0));
        }
        let all = euclidean_clusters(&points, 0.2, 1);
        assert_eq!(all.len(), 3);
        assert_eq!(all[0], (0..100).collect::<Vec<_>>());
        assert_eq!(all[1], (100..106).collect::<Vec<_>>());
        assert_eq!(all[2], (106..111).collect::<Vec<_>>());
        let big = euclidean_clusters(&points, 0.2, 10);
        assert_eq!(big.len(), 1);
        // a gap just above the tolerance splits the chain
        assert_eq!(euclidean_clusters(&points[106..], 0.18, 1).len(), 5);
    }

    #[test]
    fn a_base_under_the_seat_is_stacked_a_neighbour_beside_it_is_not() {
        let mut points = Vec::new();
        // seat: 0.5 x 0.5 plate at 0.45 m (0.05 grid), 121 points
        for i in 0..=10 {
            for j in 0..=10 {
                points.push(Point3::new(-0.25 + i as f64 * 0.05, -0.25 + j as f64 * 0.05, 0.45));
            }
        }
        // base: a cross at 0.05 m reaching 0.3 m out (a little beyond the seat), 24 points
        for i in 1..=6 {
            let r = i as f64 * 0.05;
            for (x, y) in [(r, 0.0), (-r, 0.0), (0.0, r), (0.0, -r)] {
                points.push(Point3::new(x, y, 0.05));
            }
        }
        // a box beside the chair, 0.3 m from the seat's edge: 20 points
        for k in 0..20 {
            points.push(Point3::new(0.55 + (k % 4) as f64 * 0.05, (k / 4) as f64 * 0.05, 0.3));
        }
        let clusters = euclidean_clusters(&points, 0.2, 1);
        assert_eq!(clusters.len(), 3, "{clusters:?}");
        assert_eq!(clusters[0].len(), 121);
        let stacked = stacked_clusters(&points, &clusters, 0, 10);
        assert_eq!(stacked.len(), 1);
        assert!(clusters[stacked[0]].iter().all(|&i| points[i].z == 0.05), "the base, not the neighbour");
        // below the size floor nothing is stacked
        assert!(stacked_clusters(&points, &clusters, 0, 25).is_empty());
    }

    /// Same components as a brute-force flood fill on random clouds.
    #[test]
    fn equals_brute_force_components() {
        use rand::{Rng, SeedableRng};
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(9);
        for trial in 0..20 {
            let n = 300;
            let points: Vec<Point3<f64>> = (0..n)
                .map(|_| Point3::new(rng.random_range(0.0..3.0), rng.random_range(0.0..3.0), rng.random_range(0.0..1.0)))
                .collect();
            let tol = 0.1 + 0.02 * trial as f64;
            let mut label = vec![usize::MAX; n];
            let mut brute: Vec<Vec<usize>> = Vec::new();
            for s in 0..n {
                if label[s] != usize::MAX {
                    continue;
                }
                let id = brute.len();
                let mut stack = vec![s];
                label[s] = id;
                let mut members = vec![];
                while let Some(i) = stack.pop() {
                    members.push(i);
                    for j in 0..n {
                        if label[j] == usize::MAX && (points[i] - points[j]).norm() <= tol {
                            label[j] = id;
                            stack.push(j);
                        }
                    }
                }
                members.sort_unstable();
                brute.push(members);
            }
            brute.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
            assert_eq!(euclidean_clusters(&points, tol, 1), brute, "trial {trial}");
        }
    }
}
