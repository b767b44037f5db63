//! The lift verdict: a pure function over the recorded state of an episode.
//!
//! Lifted iff, over the whole hold window (the last `hold_seconds` of the record):
//! the chair's lowest point stays ≥ `min_height` above the floor, both pads of both
//! grippers touch the chair at the end, and the chair's tilt from its initial
//! orientation stays below `max_tilt_deg`. Numbers: lift height (lowest point, min
//! over the window), slip of each pad on the chair (pad centre in the chair frame,
//! from the end of closing to the end), tilt, peak pad contact force.
#![allow(non_snake_case)]

use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

/// One recorded instant.
#[derive(Debug, Clone)]
pub struct Sample {
    pub t: f64,
    /// Chair body pose.
    pub X_WC: Isometry3<f64>,
    /// Height of the chair's lowest point.
    pub lowest_z: f64,
    /// Pad centre in W, per gripper and pad.
    pub p_W_pad: [[Point3<f64>; 2]; 2],
    /// Normal force (N) between each pad and the chair (0 = no contact).
    pub pad_force: [[f64; 2]; 2],
}

/// A recorded episode.
#[derive(Debug, Clone, Default)]
pub struct Record {
    pub samples: Vec<Sample>,
    /// Time at which the grippers finished closing (slip is measured from here).
    pub t_grasped: f64,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VerdictParams {
    pub min_height: f64,
    pub hold_seconds: f64,
    pub max_tilt_deg: f64,
    /// Force (N) below which a pad counts as not touching.
    pub min_contact_force: f64,
}

impl Default for VerdictParams {
    fn default() -> Self {
        VerdictParams { min_height: 0.1, hold_seconds: 2.0, max_tilt_deg: 30.0, min_contact_force: 1.0 }
    }
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Verdict {
    pub lifted: bool,
    pub reason: String,
    /// Lowest point of the chair above the floor, minimum over the hold window (m).
    pub lift_height: f64,
    /// Duration of the hold window that was available (s).
    pub hold_seconds: f64,
    /// Largest tilt from the initial orientation in the hold window (deg).
    pub tilt_deg: f64,
    /// Slip of each pad on the chair [gripper][pad] (m).
    pub slip: [[f64; 2]; 2],
    /// Largest normal force of any pad on the chair over the episode (N).
    pub peak_contact_force: f64,
    /// Whether each gripper has both pads on the chair at the end.
    pub held: [bool; 2],
}

impl Verdict {
    /// Largest slip of any pad on the chair (m; 0 when none slipped).
    pub fn max_slip(&self) -> f64 {
        self.slip.iter().flatten().copied().fold(0.0, f64::max)
    }
}

/// One line: the outcome and its numbers.
impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "lifted {} ({}): lift height {:.3} m, tilt {:.1} deg, held {:.1} s, held by {:?}",
            self.lifted, self.reason, self.lift_height, self.tilt_deg, self.hold_seconds, self.held
        )
    }
}

fn tilt_deg(X0: &Isometry3<f64>, X: &Isometry3<f64>) -> f64 {
    // the chair's own "up" (its initial world z in the chair frame) after the motion
    let z_C = X0.rotation.inverse() * Vector3::z();
    let up_now = X.rotation * z_C;
    up_now.z.clamp(-1.0, 1.0).acos().to_degrees()
}

/// Judge a record.
pub fn judge(record: &Record, p: &VerdictParams) -> Verdict {
    let s = &record.samples;
    let empty = Verdict {
        lifted: false,
        reason: "empty record".into(),
        lift_height: 0.0,
        hold_seconds: 0.0,
        tilt_deg: 0.0,
        slip: [[0.0; 2]; 2],
        peak_contact_force: 0.0,
        held: [false; 2],
    };
    let (Some(first), Some(last)) = (s.first(), s.last()) else { return empty };
    let t_start = last.t - p.hold_seconds;
    let window: Vec<&Sample> = s.iter().filter(|x| x.t >= t_start - 1e-9).collect();
    let hold = last.t - window[0].t;
    let lift_height = window.iter().map(|x| x.lowest_z).fold(f64::INFINITY, f64::min);
    let tilt = window.iter().map(|x| tilt_deg(&first.X_WC, &x.X_WC)).fold(0.0, f64::max);
    let peak = s.iter().flat_map(|x| x.pad_force.iter().flatten().copied()).fold(0.0, f64::max);
    let grasped = s.iter().find(|x| x.t >= record.t_grasped).unwrap_or(first);
    let mut slip = [[0.0; 2]; 2];
    for g in 0..2 {
        for k in 0..2 {
            let a = grasped.X_WC.inverse() * grasped.p_W_pad[g][k];
            let b = last.X_WC.inverse() * last.p_W_pad[g][k];
            slip[g][k] = (b - a).norm();
        }
    }
    let held = [0, 1].map(|g| last.pad_force[g].iter().all(|&f| f >= p.min_contact_force));
    let reason = if first.t > t_start + 1e-9 || hold + 1e-9 < p.hold_seconds {
        format!("record {:.2} s shorter than the {:.1} s hold", last.t - first.t, p.hold_seconds)
    } else if lift_height < p.min_height {
        format!("lowest point {lift_height:.3} m < {:.2} m during the hold", p.min_height)
    } else if !held[0] || !held[1] {
        let who: Vec<&str> = [("a", held[0]), ("b", held[1])].iter().filter(|x| !x.1).map(|x| x.0).collect();
        format!("not held by gripper {}", who.join(" and "))
    } else if tilt >= p.max_tilt_deg {
        format!("tilted {tilt:.1}° ≥ {:.0}°", p.max_tilt_deg)
    } else {
        "lifted".into()
    };
    Verdict {
        lifted: reason == "lifted",
        reason,
        lift_height,
        hold_seconds: hold,
        tilt_deg: tilt,
        slip,
        peak_contact_force: peak,
        held,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::{Translation3, UnitQuaternion};

    fn sample(t: f64, z: f64, roll: f64, force: f64) -> Sample {
        let X = Isometry3::from_parts(Translation3::new(0.0, 0.0, z), UnitQuaternion::from_euler_angles(roll, 0.0, 0.0));
        let pad = |y: f64| X * Point3::new(0.1, y, 0.5);
        Sample { t, X_WC: X, lowest_z: z, p_W_pad: [[pad(0.1), pad(-0.1)], [pad(0.2), pad(-0.2)]], pad_force: [[force; 2]; 2] }
    }

    fn record(f: impl Fn(f64) -> (f64, f64, f64)) -> Record {
        let samples = (0..=400).map(|i| {
            let t = i as f64 * 0.01;
            let (z, roll, force) = f(t);
            sample(t, z, roll, force)
        });
        Record { samples: samples.collect(), t_grasped: 0.5 }
    }

    #[test]
    fn a_held_high_level_chair_is_lifted_and_no_slip_is_measured() {
        let v = judge(&record(|t| ((t - 1.0).clamp(0.0, 0.25), 0.0, 100.0)), &VerdictParams::default());
        assert!(v.lifted, "{v:?}");
        assert!((v.lift_height - 0.25).abs() < 1e-12);
        assert!(v.slip.iter().flatten().all(|&s| s < 1e-12));
        assert_eq!(v.peak_contact_force, 100.0);
    }

    #[test]
    fn each_criterion_fails_on_its_own() {
        let p = VerdictParams::default();
        let low = judge(&record(|t| ((t - 1.0).clamp(0.0, 0.05), 0.0, 100.0)), &p);
        assert!(!low.lifted && low.reason.contains("lowest point"), "{low:?}");
        let dropped = judge(&record(|t| ((t - 1.0).clamp(0.0, 0.25), 0.0, if t > 3.5 { 0.0 } else { 100.0 })), &p);
        assert!(!dropped.lifted && dropped.reason.contains("not held"), "{dropped:?}");
        let tilted = judge(&record(|t| ((t - 1.0).clamp(0.0, 0.25), if t > 2.5 { 0.6 } else { 0.0 }, 100.0)), &p);
        assert!(!tilted.lifted && tilted.reason.contains("tilted"), "{tilted:?}");
        assert!((tilted.tilt_deg - 0.6f64.to_degrees()).abs() < 1e-9);
        let short = judge(&Record { samples: record(|_| (0.3, 0.0, 100.0)).samples[..100].to_vec(), t_grasped: 0.0 }, &p);
        assert!(!short.lifted && short.reason.contains("shorter"), "{short:?}");
    }

    #[test]
    fn slip_is_pad_motion_in_the_chair_frame() {
        let mut r = record(|t| ((t - 1.0).clamp(0.0, 0.25), 0.0, 100.0));
        let last = r.samples.last_mut().unwrap();
        last.p_W_pad[1][0] += Vector3::new(0.0, 0.0, 0.03);
        let v = judge(&r, &VerdictParams::default());
        assert!((v.slip[1][0] - 0.03).abs() < 1e-12 && v.slip[0][0] < 1e-12, "{:?}", v.slip);
    }
}
