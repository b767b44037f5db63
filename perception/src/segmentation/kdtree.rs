//! The k-d tree every neighbour query of the pipeline uses (kiddo's immutable,
//! balanced tree; it copes with many equal coordinates, which mm-quantised depth
//! produces).

use kiddo::immutable::float::kdtree::ImmutableKdTree;
use nalgebra::Point3;

pub type Tree = ImmutableKdTree<f64, u32, 3, 32>;

/// Builds the tree over `points`; item `i` is `points[i]`.
pub fn build_tree(points: &[Point3<f64>]) -> Tree {
    let coords: Vec<[f64; 3]> = points.iter().map(|p| [p.x, p.y, p.z]).collect();
    ImmutableKdTree::new_from_slice(&coords)
}

pub fn key(p: &Point3<f64>) -> [f64; 3] {
    [p.x, p.y, p.z]
}
