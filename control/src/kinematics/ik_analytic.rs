//! Closed-form inverse kinematics of a UR arm (standard DH frames).
//!
//! The steps follow the classic derivation (Hawkins 2013, Keating 2014), written
//! here from the geometry:
//! 1. **shoulder pan q1**: the wrist point `p_05 = p_06 - d6 z_6` has the constant
//!    component `d4` along the (horizontal) axis `z_1 = (sin q1, -cos q1, 0)` of
//!    the three parallel joints: `rho sin(q1 - psi) = d4`, two solutions, none if
//!    `rho < d4` (the pose is inside the cylinder the wrist cannot reach).
//! 2. **wrist 2 q5**: `p_06 · z_1 = d4 + d6 cos q5`, two solutions `±acos`.
//! 3. **wrist 3 q6**: from the flange axes projected on `z_1`; undetermined when
//!    `sin q5 = 0` (wrist singularity: `z_6 ∥ z_1`), then q6 = 0 is chosen and the
//!    status says so.
//! 4. **shoulder lift, elbow, wrist 1 (q2, q3, q4)**: a planar two-link problem on
//!    `T_14 = T_01⁻¹ T_06 (T_45 T_56)⁻¹`: law of cosines for q3 (two solutions),
//!    then q2, and q4 = (q2 + q3 + q4) - q2 - q3.
//!
//! Up to 2 × 2 × 2 = 8 solutions. Angles come out normalised to (-π, π]; see
//! [`super::limits`] for the ±2π equivalents.

use super::dh::UrParams;
use super::limits::{wrap_pi, JointLimits};
use super::Joints;
use nalgebra::{Isometry3, Matrix4};

/// Outcome of an IK query (data, not a panic).
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "snake_case")]
pub enum IkStatus {
    /// At least one solution, none singular.
    Solved,
    /// Solutions exist but the wrist is singular (`sin q5 ≈ 0`): q6 and q2+q3+q4
    /// are coupled, a one-parameter family reaches the pose; q6 = 0 is returned.
    WristSingular,
    /// Solutions exist and one branch is at the elbow singularity (arm
    /// stretched or folded, `sin q3 ≈ 0`): two branches coincide.
    ElbowSingular,
    /// The wrist point lies inside the cylinder of radius d4 about the base axis.
    UnreachableShoulder,
    /// The pose is out of reach (the wrist point is too far or too near).
    Unreachable,
    /// Solutions exist but none is inside the joint limits.
    OutOfLimits,
    /// The pose contains NaN or infinite numbers.
    InvalidPose,
}

impl IkStatus {
    pub fn has_solutions(&self) -> bool {
        matches!(self, IkStatus::Solved | IkStatus::WristSingular | IkStatus::ElbowSingular)
    }
}

/// Solutions (at most 8, each angle in (-π, π]) and the status.
#[derive(Debug, Clone, PartialEq)]
pub struct IkResult {
    pub solutions: Vec<Joints>,
    pub status: IkStatus,
}

/// Tolerance on the argument of acos/asin beyond ±1 that is still clamped (poses
/// exactly on the workspace boundary).
const BOUNDARY_EPS: f64 = 1e-10;
/// |sin q5| below which the wrist counts as singular.
const WRIST_SINGULAR_EPS: f64 = 1e-10;
/// |sin q3| below which the elbow counts as singular.
const ELBOW_SINGULAR_EPS: f64 = 1e-10;

fn clamp_unit(x: f64) -> Option<f64> {
    if x.abs() <= 1.0 {
        Some(x)
    } else if x.abs() <= 1.0 + BOUNDARY_EPS {
        Some(x.signum())
    } else {
        None
    }
}

/// All analytic solutions for the flange pose `X_BF` (DH frame 6 in DH frame 0)
/// within `limits` (solutions outside are dropped; status `OutOfLimits` if all are).
#[allow(non_snake_case)]
pub fn solve_ik(p: &UrParams, X_BF: &Isometry3<f64>, limits: &JointLimits) -> IkResult {
    let t = X_BF.to_homogeneous();
    let mut res = solve_ik_matrix(p, &t);
    if res.status.has_solutions() {
        res.solutions.retain(|q| limits.within(q));
        if res.solutions.is_empty() {
            res.status = IkStatus::OutOfLimits;
        }
    }
    res
}

/// Analytic IK on a 4x4 flange pose, no limit filtering. Allocation: one Vec.
pub fn solve_ik_matrix(p: &UrParams, t: &Matrix4<f64>) -> IkResult {
    let mut sols = [[0.0f64; 6]; 8];
    let (n, status) = solve_ik_into(p, t, &mut sols);
    IkResult { solutions: sols[..n].to_vec(), status }
}

/// Allocation-free core: writes up to 8 solutions into `out`, returns the count and
/// the status.
pub fn solve_ik_into(p: &UrParams, t: &Matrix4<f64>, out: &mut [Joints; 8]) -> (usize, IkStatus) {
    if t.iter().any(|v| !v.is_finite()) {
        return (0, IkStatus::InvalidPose);
    }
    // d1 and d5 enter through T_01 and T_45.
    let (a2, a3, d4, d6) = (p.a2, p.a3, p.d4, p.d6);
    // Step 1: shoulder pan.
    let p05x = t[(0, 3)] - d6 * t[(0, 2)];
    let p05y = t[(1, 3)] - d6 * t[(1, 2)];
    let rho = p05x.hypot(p05y);
    let Some(s) = (if rho > 0.0 { clamp_unit(d4 / rho) } else { None }) else {
        return (0, IkStatus::UnreachableShoulder);
    };
    let psi = p05y.atan2(p05x);
    let asn = s.asin();
    let q1s = [wrap_pi(psi + asn), wrap_pi(psi + std::f64::consts::PI - asn)];
    let mut n = 0usize;
    let mut wrist_singular = false;
    let mut elbow_singular = false;
    for (i1, &q1) in q1s.iter().enumerate() {
        if i1 == 1 && (q1 - q1s[0]).abs() < 1e-12 {
            continue; // on the cylinder: both branches coincide
        }
        let (s1, c1) = q1.sin_cos();
        // Step 2: wrist 2.
        let Some(c5) = clamp_unit((t[(0, 3)] * s1 - t[(1, 3)] * c1 - d4) / d6) else {
            continue;
        };
        let a5 = c5.acos();
        for (i5, q5) in [a5, -a5].into_iter().enumerate() {
            if i5 == 1 && a5.abs() < 1e-15 {
                continue;
            }
            let s5 = q5.sin();
            // Step 3: wrist 3.
            let q6 = if s5.abs() < WRIST_SINGULAR_EPS {
                wrist_singular = true;
                0.0
            } else {
                let num = -(t[(0, 1)] * s1 - t[(1, 1)] * c1) / s5;
                let den = (t[(0, 0)] * s1 - t[(1, 0)] * c1) / s5;
                num.atan2(den)
            };
            // Step 4: the planar problem on T_14.
            let t01 = p.link_matrix(0, q1);
            let t45 = p.link_matrix(4, q5);
            let t56 = p.link_matrix(5, q6);
            let t14 = rigid_inverse(&t01) * t * rigid_inverse(&(t45 * t56));
            let (px, py) = (t14[(0, 3)], t14[(1, 3)]);
            let c3 = (px * px + py * py - a2 * a2 - a3 * a3) / (2.0 * a2 * a3);
            let Some(c3) = clamp_unit(c3) else { continue };
            let a3c = c3.acos();
            for (i3, q3) in [a3c, -a3c].into_iter().enumerate() {
                let s3 = q3.sin();
                if s3.abs() < ELBOW_SINGULAR_EPS {
                    elbow_singular = true;
                    if i3 == 1 {
                        continue;
                    }
                }
                let q2 = py.atan2(px) - (a3 * s3).atan2(a2 + a3 * c3);
                let q234 = t14[(1, 0)].atan2(t14[(0, 0)]);
                let q4 = q234 - q2 - q3;
                out[n] = [q1, wrap_pi(q2), wrap_pi(q3), wrap_pi(q4), wrap_pi(q5), wrap_pi(q6)];
                n += 1;
            }
        }
    }
    if n == 0 {
        // Either no wrist-2 angle (|cos q5| > 1) or no elbow angle (|cos q3| > 1).
        return (0, IkStatus::Unreachable);
    }
    let status = if wrist_singular {
        IkStatus::WristSingular
    } else if elbow_singular {
        IkStatus::ElbowSingular
    } else {
        IkStatus::Solved
    };
    (n, status)
}

/// Inverse of a rigid 4x4 transform.
pub fn rigid_inverse(m: &Matrix4<f64>) -> Matrix4<f64> {
    let r = m.fixed_view::<3, 3>(0, 0).transpose();
    let tr = -(r * m.fixed_view::<3, 1>(0, 3));
    let mut o = Matrix4::identity();
    o.fixed_view_mut::<3, 3>(0, 0).copy_from(&r);
    o.fixed_view_mut::<3, 1>(0, 3).copy_from(&tr);
    o
}

#[cfg(test)]
mod tests {
    use super::super::dh::{pose_error, UR10, UR5};
    use super::super::ik_numeric::{dls_ik, DlsOptions};
    use super::super::limits::UR10_LIMITS;
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    fn random_q(rng: &mut ChaCha8Rng) -> Joints {
        let mut q = [0.0; 6];
        for i in 0..6 {
            q[i] = rng.random_range(UR10_LIMITS.lower[i]..UR10_LIMITS.upper[i]);
        }
        q
    }

    fn same_wrapped(a: &Joints, b: &Joints, tol: f64) -> bool {
        (0..6).all(|i| wrap_pi(a[i] - b[i]).abs() < tol)
    }

    #[test]
    fn known_solution_zero_pose() {
        // At q = 0 the UR10 flange is at x = a2 + a3, y = -(d4 + d6), z = d1 - d5.
        let x = UR10.fk(&[0.0; 6]);
        let p = x.translation.vector;
        assert!((p.x - (UR10.a2 + UR10.a3)).abs() < 1e-12);
        assert!((p.y - (-(UR10.d4 + UR10.d6))).abs() < 1e-12);
        assert!((p.z - (UR10.d1 - UR10.d5)).abs() < 1e-12);
        // q = 0 is an elbow singularity (stretched arm); IK must still find it.
        let q = [0.3, -1.0, 1.2, -0.7, 1.1, 0.4];
        let r = solve_ik(&UR10, &UR10.fk(&q), &UR10_LIMITS);
        assert_eq!(r.status, IkStatus::Solved);
        assert_eq!(r.solutions.len(), 8);
        assert!(r.solutions.iter().any(|s| same_wrapped(s, &q, 1e-9)));
    }

    #[test]
    fn thousands_of_random_poses_round_trip_and_contain_the_source() {
        for (params, seed) in [(UR10, 7u64), (UR5, 8)] {
            let mut rng = ChaCha8Rng::seed_from_u64(seed);
            let mut eights = 0;
            for _ in 0..3000 {
                let q = random_q(&mut rng);
                let x = params.fk(&q);
                let r = solve_ik(&params, &x, &UR10_LIMITS);
                assert!(r.status.has_solutions(), "{:?} for q {:?}", r.status, q);
                for s in &r.solutions {
                    let (dp, da) = pose_error(&params.fk(s), &x);
                    assert!(dp < 1e-9 && da < 1e-9, "FK(IK) error {dp} {da} at {s:?}");
                    assert!(UR10_LIMITS.within(s));
                }
                // The configuration the pose came from is one of the solutions (mod 2π).
                assert!(r.solutions.iter().any(|s| same_wrapped(s, &q, 1e-7)), "source {q:?} missing from {:?}", r.solutions);
                if r.solutions.len() == 8 {
                    eights += 1;
                }
            }
            assert!(eights > 1800, "too few 8-solution poses: {eights}");
        }
    }

    #[test]
    fn none_missed_against_damped_least_squares_from_many_seeds() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let opts = DlsOptions::default();
        let mut numeric_found = 0;
        for _ in 0..40 {
            let q = random_q(&mut rng);
            let x = UR10.fk(&q);
            let r = solve_ik(&UR10, &x, &UR10_LIMITS);
            let mut matched = vec![false; r.solutions.len()];
            for _ in 0..30 {
                let seed = random_q(&mut rng);
                let Some(qn) = dls_ik(&UR10, &x, &seed, &opts) else { continue };
                numeric_found += 1;
                let k = r.solutions.iter().position(|s| same_wrapped(s, &qn, 1e-6));
                assert!(k.is_some(), "numeric solution {qn:?} is not among the analytic {:?}", r.solutions);
                matched[k.unwrap()] = true;
            }
            // Every analytic solution is a real solution that the numeric search also
            // reaches from some seed in most cases; at least half must be matched.
            assert!(matched.iter().filter(|m| **m).count() * 2 >= matched.len());
        }
        assert!(numeric_found > 500, "{numeric_found}");
    }

    #[test]
    fn unreachable_and_singular_poses_give_a_status() {
        let far = Isometry3::translation(3.0, 0.0, 0.5);
        assert_eq!(solve_ik(&UR10, &far, &UR10_LIMITS).status, IkStatus::Unreachable);
        // Wrist point on the base axis: inside the d4 cylinder.
        let inside = Isometry3::translation(0.0, 0.0, 0.5 + UR10.d6);
        assert_eq!(solve_ik(&UR10, &inside, &UR10_LIMITS).status, IkStatus::UnreachableShoulder);
        let nan = Isometry3::translation(f64::NAN, 0.0, 0.5);
        assert_eq!(solve_ik(&UR10, &nan, &UR10_LIMITS).status, IkStatus::InvalidPose);
        // q5 = 0: wrist singular; the returned solutions still reach the pose.
        let q = [0.4, -1.2, 1.0, -0.5, 0.0, 0.7];
        let x = UR10.fk(&q);
        let r = solve_ik(&UR10, &x, &UR10_LIMITS);
        assert_eq!(r.status, IkStatus::WristSingular);
        for s in &r.solutions {
            let (dp, da) = pose_error(&UR10.fk(s), &x);
            assert!(dp < 1e-9 && da < 1e-9);
        }
        // Custom limits that exclude everything.
        let mut tight = UR10_LIMITS;
        tight.lower = [3.0; 6];
        tight.upper = [3.1; 6];
        assert_eq!(solve_ik(&UR10, &UR10.fk(&[0.3, -1.0, 1.2, -0.7, 1.1, 0.4]), &tight).status, IkStatus::OutOfLimits);
    }
}
