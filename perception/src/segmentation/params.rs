//! Parameters of the segmentation pipeline, with the paper's defaults.
//!
//! Every field is both a command-line flag (`--voxel-size`) and a config-file key
//! (`voxel_size`) of `chairlift-perception segment --config FILE.json`; flags win
//! over the file, the file wins over these defaults.

use serde::{Deserialize, Serialize};

use super::SegmentError;

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct SegmentParams {
    /// Edge of the voxel grid, m (paper: 0.02).
    pub voxel_size: f64,
    /// Neighbours of each point for the statistical outlier removal (paper: 50).
    pub sor_neighbours: usize,
    /// A point is an outlier when its mean neighbour distance exceeds the mean of
    /// all points' mean distances by this many standard deviations (paper: 3).
    pub sor_std_ratio: f64,
    /// Remove outliers after the ground (default) instead of before it (the
    /// paper's order); see the module overview of `segmentation` for why.
    pub sor_after_ground: bool,
    /// Distance from the plane within which a point belongs to the ground, m (paper: 0.03).
    pub plane_threshold: f64,
    /// RANSAC iterations at most; sampling stops earlier once `plane_confidence` is reached.
    pub plane_iterations: usize,
    /// Probability of having drawn at least one all-inlier sample, for early stop.
    pub plane_confidence: f64,
    /// The ground's normal may tilt at most this much from world z, degrees. The
    /// cameras' extrinsics are known, so the floor is known to be roughly
    /// horizontal; this keeps a large backrest from being taken as the ground.
    pub plane_max_tilt_deg: f64,
    /// The ground must hold at least this fraction of the voxelised points.
    pub plane_min_inlier_fraction: f64,
    /// Seed of the RANSAC sampling.
    pub seed: u64,
    /// Two points closer than this are in the same cluster, m (paper: 0.2).
    pub cluster_tolerance: f64,
    /// Smallest cluster accepted, points (paper: 250).
    pub cluster_min_points: usize,
    /// Also keep the clusters under or over the largest one, of at least this
    /// many points (half of them inside its xy footprint: a desk chair's star
    /// base below its seat, [`super::cluster::stacked_clusters`]); 0: keep the
    /// largest cluster only (the paper).
    pub stacked_min_points: usize,
    /// Neighbours used for each normal's PCA.
    pub normal_neighbours: usize,
}

impl Default for SegmentParams {
    fn default() -> Self {
        SegmentParams {
            voxel_size: 0.02,
            sor_neighbours: 50,
            sor_std_ratio: 3.0,
            sor_after_ground: true,
            plane_threshold: 0.03,
            plane_iterations: 1000,
            plane_confidence: 0.999,
            plane_max_tilt_deg: 30.0,
            plane_min_inlier_fraction: 0.05,
            seed: 0,
            cluster_tolerance: 0.2,
            cluster_min_points: 250,
            stacked_min_points: 50,
            normal_neighbours: 20,
        }
    }
}

impl SegmentParams {
    /// Checks that every parameter makes sense; names the first one that does not.
    pub fn validate(&self) -> Result<(), SegmentError> {
        let bad = |name: &'static str, value: String, reason: &'static str| {
            Err(SegmentError::InvalidParameter { name, value, reason })
        };
        let positive = |x: f64| x.is_finite() && x > 0.0;
        if !positive(self.voxel_size) {
            return bad("voxel_size", self.voxel_size.to_string(), "must be a positive length in m");
        }
        if self.sor_neighbours < 1 {
            return bad("sor_neighbours", self.sor_neighbours.to_string(), "must be at least 1");
        }
        if !positive(self.sor_std_ratio) {
            return bad("sor_std_ratio", self.sor_std_ratio.to_string(), "must be positive");
        }
        if !positive(self.plane_threshold) {
            return bad("plane_threshold", self.plane_threshold.to_string(), "must be a positive length in m");
        }
        if self.plane_iterations < 1 {
            return bad("plane_iterations", self.plane_iterations.to_string(), "must be at least 1");
        }
        if !(self.plane_confidence > 0.0 && self.plane_confidence < 1.0) {
            return bad("plane_confidence", self.plane_confidence.to_string(), "must be in (0, 1)");
        }
        if !(self.plane_max_tilt_deg >= 0.0 && self.plane_max_tilt_deg <= 90.0) {
            return bad("plane_max_tilt_deg", self.plane_max_tilt_deg.to_string(), "must be in [0, 90] degrees");
        }
        if !(self.plane_min_inlier_fraction >= 0.0 && self.plane_min_inlier_fraction <= 1.0) {
            return bad(
                "plane_min_inlier_fraction",
                self.plane_min_inlier_fraction.to_string(),
                "must be in [0, 1]",
            );
        }
        if !positive(self.cluster_tolerance) {
            return bad("cluster_tolerance", self.cluster_tolerance.to_string(), "must be a positive length in m");
        }
        if self.cluster_min_points < 1 {
            return bad("cluster_min_points", self.cluster_min_points.to_string(), "must be at least 1");
        }
        if self.normal_neighbours < 3 {
            return bad("normal_neighbours", self.normal_neighbours.to_string(), "must be at least 3");
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn defaults_are_valid_and_config_keys_round_trip() {
        let p = SegmentParams::default();
        p.validate().unwrap();
        let json = serde_json::to_string(&p).unwrap();
        let back: SegmentParams = serde_json::from_str(&json).unwrap();
        assert_eq!(p, back);
        let partial: SegmentParams = serde_json::from_str(r#"{"voxel_size": 0.01}"#).unwrap();
        assert_eq!(partial.voxel_size, 0.01);
        assert_eq!(partial.sor_neighbours, 50);
        assert!(serde_json::from_str::<SegmentParams>(r#"{"voxel_sise": 0.01}"#).is_err());
    }

    #[test]
    fn nonsense_is_named() {
        let p = SegmentParams { cluster_tolerance: -1.0, ..Default::default() };
        let e = p.validate().unwrap_err().to_string();
        assert!(e.contains("cluster_tolerance"), "{e}");
    }
}
