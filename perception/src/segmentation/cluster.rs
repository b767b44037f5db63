//! Euclidean clustering (Rusu 2009): connected components of the graph linking
//! points closer than `tolerance`, found by breadth-first search over a k-d tree.

use kiddo::SquaredEuclidean;
use nalgebra::Point3;

use super::kdtree::{build_tree, key};

/// All clusters of at least `min_points` points, largest first (ties: lowest
/// first index first). Each cluster lists point indices in ascending order.
pub fn euclidean_clusters(points: &[Point3<f64>], tolerance: f64, min_points: usize) -> Vec<Vec<usize>> {
    if points.is_empty() {
        return Vec::new();
    }
    let tree = build_tree(points);
    let r2 = tolerance * tolerance;
    let mut visited = vec![false; points.len()];
    let mut clusters = Vec::new();
    let mut queue = Vec::new();
    for seed in 0..points.len() {
        if visited[seed] {
            continue;
        }
        visited[seed] = true;
        queue.clear();
        queue.push(seed);
        let mut head = 0;
        while head < queue.len() {
            let i = queue[head];
            head += 1;
            for n in tree.within_unsorted::<SquaredEuclidean>(&key(&points[i]), r2) {
                let j = n.item as usize;
                if !visited[j] {
                    visited[j] = true;
                    queue.push(j);
                }
            }
        }
        if queue.len() >= min_points {
            let mut c = queue.clone();
            c.sort_unstable();
            clusters.push(c);
        }
    }
    clusters.sort_by(|a, b| b.len().cmp(&a.len()).then(a[0].cmp(&b[0])));
    clusters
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
}
