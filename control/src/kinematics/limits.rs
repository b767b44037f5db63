//! Joint limits and the ±2π wrapping of revolute joints.
//!
//! Decision (documented here, used everywhere): the analytic IK returns each
//! geometrically distinct solution once, every angle normalised to (-π, π]. That
//! value is inside every UR10 limit (±2π, elbow ±π). A joint whose range is wider
//! than 2π can also reach the same pose at q ± 2π; those *equivalent* solutions are
//! not listed by default (they are the same arm shape) but
//! [`JointLimits::equivalents`] enumerates all of them within limits, and
//! [`JointLimits::nearest_equivalent`] picks, joint by joint, the one closest to a
//! reference configuration — the choice the trajectory planner uses so that a path
//! never unwinds a joint by 2π.

use std::f64::consts::PI;

/// Position, velocity and acceleration limits of a 6-axis arm.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointLimits {
    pub lower: [f64; 6],
    pub upper: [f64; 6],
    /// rad/s
    pub velocity: [f64; 6],
    /// N·m, for reference
    pub effort: [f64; 6],
}

const TAU: f64 = 2.0 * PI;
const DEG: f64 = PI / 180.0;

/// UR10 (CB3), DESIGN.md §2.
pub const UR10_LIMITS: JointLimits = JointLimits {
    lower: [-TAU, -TAU, -PI, -TAU, -TAU, -TAU],
    upper: [TAU, TAU, PI, TAU, TAU, TAU],
    velocity: [120.0 * DEG, 120.0 * DEG, 180.0 * DEG, 180.0 * DEG, 180.0 * DEG, 180.0 * DEG],
    effort: [330.0, 330.0, 150.0, 56.0, 56.0, 56.0],
};

/// Angle to (-π, π].
pub fn wrap_pi(a: f64) -> f64 {
    let mut x = a % TAU;
    if x <= -PI {
        x += TAU;
    } else if x > PI {
        x -= TAU;
    }
    x
}

impl JointLimits {
    pub fn within(&self, q: &[f64; 6]) -> bool {
        (0..6).all(|i| q[i] >= self.lower[i] && q[i] <= self.upper[i])
    }

    /// Every configuration `q + 2π k` (k_i integer) inside the limits.
    pub fn equivalents(&self, q: &[f64; 6]) -> Vec<[f64; 6]> {
        let mut out = vec![[0.0; 6]];
        for i in 0..6 {
            let mut options = Vec::new();
            let kmin = ((self.lower[i] - q[i]) / TAU).ceil() as i64;
            let kmax = ((self.upper[i] - q[i]) / TAU).floor() as i64;
            for k in kmin..=kmax {
                options.push(q[i] + TAU * k as f64);
            }
            let mut next = Vec::with_capacity(out.len() * options.len());
            for partial in &out {
                for v in &options {
                    let mut p = *partial;
                    p[i] = *v;
                    next.push(p);
                }
            }
            out = next;
        }
        out
    }

    /// Joint by joint, the `q_i + 2π k` inside the limits nearest to `q_ref_i`; `None`
    /// if some joint has no value inside its limits.
    pub fn nearest_equivalent(&self, q: &[f64; 6], q_ref: &[f64; 6]) -> Option<[f64; 6]> {
        let mut out = [0.0; 6];
        for i in 0..6 {
            let k = ((q_ref[i] - q[i]) / TAU).round();
            let mut best: Option<f64> = None;
            for dk in [-1.0, 0.0, 1.0] {
                let v = q[i] + TAU * (k + dk);
                if v >= self.lower[i] && v <= self.upper[i] && best.is_none_or(|b| (v - q_ref[i]).abs() < (b - q_ref[i]).abs()) {
                    best = Some(v);
                }
            }
            out[i] = best?;
        }
        Some(out)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn equivalents_of_ur10_count_wraps_per_joint() {
        // q = 0.5 on a ±2π joint: 0.5 and 0.5 - 2π; elbow only itself. 2^5 = 32.
        let q = [0.5, 0.5, 0.5, 0.5, 0.5, 0.5];
        let e = UR10_LIMITS.equivalents(&q);
        assert_eq!(e.len(), 32);
        assert!(e.iter().all(|x| UR10_LIMITS.within(x)));
        assert!(e.iter().all(|x| (x[2] - 0.5).abs() < 1e-15));
    }

    #[test]
    fn nearest_equivalent_follows_reference() {
        let q = [3.0, 0.0, 0.0, 0.0, 0.0, -3.0];
        let r = [-3.0, 0.0, 0.0, 0.0, 0.0, 3.1];
        let n = UR10_LIMITS.nearest_equivalent(&q, &r).unwrap();
        assert!((n[0] - (3.0 - TAU)).abs() < 1e-12);
        assert!((n[5] - (-3.0 + TAU)).abs() < 1e-12);
        assert!((wrap_pi(7.0) - (7.0 - TAU)).abs() < 1e-12);
    }
}
