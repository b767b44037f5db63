//! Statistical outlier removal (Rusu et al. 2008, as in PCL and Open3D): a point
//! whose mean distance to its k nearest neighbours exceeds the mean of all those
//! means by more than `std_ratio` standard deviations is an outlier.

use nalgebra::Point3;

use super::knn::{cell_for, knn_map};

/// Returns one flag per point, `true` for the points kept. `spacing` is the
/// typical distance between neighbouring points (the voxel size), a hint for the
/// neighbour search only: the result does not depend on it. With fewer points
/// than `neighbours + 1`, each point uses the neighbours it has.
pub fn statistical_outlier_mask(points: &[Point3<f64>], neighbours: usize, std_ratio: f64, spacing: f64) -> Vec<bool> {
    if points.len() < 2 || neighbours == 0 {
        return vec![true; points.len()];
    }
    // k + 1: the query point is its own nearest neighbour; it does not count (PCL).
    let k = neighbours + 1;
    let mean_distances: Vec<f64> = knn_map(points, k, cell_for(k, spacing), |i, nb| {
        let mut sum = 0.0;
        let mut count = 0;
        let mut skipped_self = false;
        for &(d2, j) in nb {
            if !skipped_self && j as usize == i {
                skipped_self = true;
                continue;
            }
            sum += d2.sqrt();
            count += 1;
        }
        sum / count.max(1) as f64
    });
    let (mean, std) = mean_and_std(&mean_distances);
    let limit = mean + std_ratio * std;
    mean_distances.iter().map(|&d| d <= limit).collect()
}

/// Mean and sample standard deviation.
fn mean_and_std(x: &[f64]) -> (f64, f64) {
    let n = x.len() as f64;
    let mean = x.iter().sum::<f64>() / n;
    let var = x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0);
    (mean, var.sqrt())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isolated_points_are_removed_and_a_grid_is_kept() {
        let mut points = Vec::new();
        for i in 0..30 {
            for j in 0..30 {
                points.push(Point3::new(i as f64 * 0.02, j as f64 * 0.02, 0.0));
            }
        }
        let grid = points.len();
        points.push(Point3::new(3.0, 3.0, 3.0));
        points.push(Point3::new(-2.0, 0.3, 1.0));
        let keep = statistical_outlier_mask(&points, 50, 3.0, 0.02);
        assert!(!keep[grid] && !keep[grid + 1]);
        assert_eq!(keep[..grid].iter().filter(|&&k| k).count(), grid);
    }
}
