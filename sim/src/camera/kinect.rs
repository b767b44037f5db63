//! The Kinect v1 depth sensor model (DESIGN.md §2).
//!
//! Decisions written down here:
//! - Axial noise is Gaussian with sigma(z) = 0.0012 + 0.0019 (z - 0.4)^2 m (Nguyen,
//!   Izadi, Lovell 2012, their fit for incidence below 60°), added to the depth z
//!   along the pixel's own ray, so a noisy return stays in its pixel. Lateral noise
//!   and the projector's shadow are not modelled.
//! - No return where the ray meets the surface at more than `max_incidence_deg`
//!   from the surface normal (80° by default: the pattern's dots smear out and the
//!   Kinect reports nothing, which is what it does at the floor's far end).
//! - Depth is reported in whole millimetres (the PNG's unit); values outside
//!   [`min_depth`, `max_depth`] after noise are no return (0), as the device does.

use perception::depth::Intrinsics;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KinectModel {
    pub intrinsics: Intrinsics,
    /// Valid depth range, m.
    pub min_depth: f64,
    pub max_depth: f64,
    /// sigma(z) = noise_a + noise_b (z - noise_z0)^2, m.
    pub noise_a: f64,
    pub noise_b: f64,
    pub noise_z0: f64,
    /// Largest angle between the ray and the surface normal that still returns, degrees.
    pub max_incidence_deg: f64,
}

impl Default for KinectModel {
    fn default() -> Self {
        KinectModel {
            intrinsics: Intrinsics::kinect_v1(),
            min_depth: 0.5,
            max_depth: 4.0,
            noise_a: 0.0012,
            noise_b: 0.0019,
            noise_z0: 0.4,
            max_incidence_deg: 80.0,
        }
    }
}

impl KinectModel {
    /// Standard deviation of the axial (depth) noise at depth z, m.
    pub fn sigma(&self, z: f64) -> f64 {
        self.noise_a + self.noise_b * (z - self.noise_z0).powi(2)
    }

    /// The reading for true depth `z` (m) hit at incidence cosine `cos_incidence`,
    /// with standard-normal draw `gauss`: depth in mm, or 0 for no return.
    pub fn measure(&self, z: f64, cos_incidence: f64, gauss: f64) -> u16 {
        if cos_incidence < self.max_incidence_deg.to_radians().cos() {
            return 0;
        }
        let noisy = z + self.sigma(z) * gauss;
        let mm = (noisy * 1000.0).round();
        let (lo, hi) = ((self.min_depth * 1000.0).round(), (self.max_depth * 1000.0).round());
        if mm < lo || mm > hi {
            0
        } else {
            mm as u16
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measurement_follows_the_model() {
        let k = KinectModel::default();
        assert!((k.sigma(0.4) - 0.0012).abs() < 1e-15);
        assert!((k.sigma(3.0) - (0.0012 + 0.0019 * 6.76)).abs() < 1e-15);
        assert_eq!(k.measure(1.2344, 1.0, 0.0), 1234);
        // one sigma up at 1 m: 1 + 0.001884 m -> 1002 mm
        assert_eq!(k.measure(1.0, 1.0, 1.0), 1002);
        // out of range, before or after noise
        assert_eq!(k.measure(0.45, 1.0, 0.0), 0);
        assert_eq!(k.measure(4.2, 1.0, 0.0), 0);
        assert_eq!(k.measure(3.99, 1.0, 1.0), 0);
        // grazing: 85 deg from the normal gives nothing, 70 deg does
        assert_eq!(k.measure(2.0, 85f64.to_radians().cos(), 0.0), 0);
        assert_eq!(k.measure(2.0, 70f64.to_radians().cos(), 0.0), 2000);
    }
}
