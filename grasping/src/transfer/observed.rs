//! A transferred grasp checked against what the cameras saw, not only against
//! the reconstruction.
//!
//! The reconstruction (the warped template) is 9-43 mm from a real chair's
//! surface at the fingers, so a grasp that is free and closes on it can still
//! sweep its open finger through material the reconstruction lacks, or close
//! its pads where the real chair has none. The observed cloud (the segmented
//! chair's points of both cameras, what [`crate::detect::detect`] receives) is
//! the only evidence of the true surface, so each gripper of a dual grasp is
//! checked against it with the OPEN gripper model of [`crate::gripper`] (the
//! boxes the collision check uses):
//!
//! - **pre-grasp**: the open gripper at the pre-grasp, `pregrasp_distance`
//!   back along the TCP's -z (`control::reach::ReachConfig::pregrasp_distance`,
//!   0.15 m: where the controller's straight approach starts);
//! - **approach**: the volume the open gripper sweeps from there to the grasp.
//!   The approach is a pure translation along the TCP's z, so each box sweeps
//!   exactly into the same box lengthened by the distance along -z; a point
//!   counts here when it is in that swept volume but in neither end pose;
//! - **grasp**: the open gripper at the grasp;
//! - **between the pads**: the closing region, the box the pads' faces sweep
//!   when they close (pad width along x, the open distance along y, pad length
//!   along z), must hold at least `min_between` observed points;
//! - **on the contacts**: the part of that region the reconstruction says the
//!   pads will clamp — the pad footprint, inflated by `margin`, between the two
//!   contact points along the closing axis (± `margin`) — must hold at least
//!   `min_on_contacts` observed points. The closing region is the whole 136 mm
//!   opening: an observed point 50 mm beside the part the reconstruction puts
//!   between the pads passes it, and the pads then close on air (the real
//!   chairs of `chairlift-sim bench`: ikea_agne's first two grasps had both
//!   TCPs 28-52 mm from the true surface, no true material between the open
//!   pads, and observed points in the closing region).
//!
//! Every gripper box is inflated by `margin`, and up to `max_stray` points
//! inside a pose (or the approach) are tolerated as noise: the segmented cloud
//! is a 2 cm voxel grid of noisy depth points, with an occasional stray point.
//! A k-d tree over the observed cloud makes it cheap: each gripper queries one
//! ball around its swept volume and tests the few hundred points in it against
//! its five boxes.
#![allow(non_snake_case)]

use kiddo::SquaredEuclidean;
use perception::segmentation::kdtree::{build_tree, key, Tree};
use nalgebra::{Isometry3, Point3, Vector3};
use serde::Serialize;

use crate::gripper::GripperParams;
use crate::synthesis::DualGrasp;

/// Parameters of the check against the observed cloud.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ObservedParams {
    /// Every gripper box is inflated by this much (m). Default 0.005: the
    /// depth noise at the cameras' range (1.2-3 mm) plus a little. Measured
    /// with `detect-bench` (grasping/README.md): 10 and 15 mm gave the same
    /// first grasps in force closure on the true chairs as 5 mm but demoted
    /// two and three times as many grasps that do hold there (97 and 135
    /// against 47 of 868); 0 mm gave one chair fewer.
    pub margin: f64,
    /// Observed points tolerated inside one gripper pose or its approach
    /// sweep before the grasp fails (noise). Default 1.
    pub max_stray: usize,
    /// Observed points required between the pads of each gripper. Default 1:
    /// at the segmentation's 2 cm voxels a pad's 30 × 40 mm footprint on a
    /// seen face holds only one or two voxel centroids, so more would demote
    /// good grasps; measured with `detect-bench`, 0 (off) gave one chair fewer
    /// whose first grasp is in force closure on the true chair, 2 no gain.
    pub min_between: usize,
    /// Observed points required where the pads will clamp, between the two
    /// contacts (see the module docs). Default 1 (0: off).
    pub min_on_contacts: usize,
}

impl Default for ObservedParams {
    fn default() -> Self {
        ObservedParams { margin: 0.005, max_stray: 1, min_between: 1, min_on_contacts: 1 }
    }
}

impl ObservedParams {
    pub fn validate(&self) -> Result<(), String> {
        if !(self.margin.is_finite() && (0.0..=0.05).contains(&self.margin)) {
            return Err(format!("observed-check margin = {} m must be in [0, 0.05]", self.margin));
        }
        Ok(())
    }
}

/// Observed points each check found for one gripper.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize)]
pub struct GripperObservation {
    /// Inside the (inflated) open gripper at the pre-grasp.
    pub pre_grasp: usize,
    /// Inside the approach sweep, in neither end pose.
    pub approach: usize,
    /// Inside the open gripper at the grasp.
    pub grasp: usize,
    /// In the closing region between the pads.
    pub between: usize,
    /// In the pad footprint between the two contacts (0 when not counted).
    pub on_contacts: usize,
}

/// The outcome for a dual grasp: the first check (in the order the robot meets
/// them: pre-grasp, approach, grasp, then the closing) that one of its grippers fails.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum ObservedOutcome {
    Clear,
    PreGrasp,
    Approach,
    Grasp,
    EmptyBetweenPads,
}

/// Both grippers' counts and the outcome.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
pub struct ObservedCheck {
    pub outcome: ObservedOutcome,
    pub grippers: [GripperObservation; 2],
}

impl ObservedCheck {
    pub fn clear(&self) -> bool {
        self.outcome == ObservedOutcome::Clear
    }
}

/// How many transferred grasps each check demoted (each grasp counted once,
/// by its first failing check; see [`ObservedOutcome`]).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize)]
pub struct ObservedCounts {
    /// Grasps checked (0: the check was off).
    pub checked: usize,
    pub clear: usize,
    pub pre_grasp: usize,
    pub approach: usize,
    pub grasp: usize,
    pub empty_between_pads: usize,
    /// Seconds the check took (tree and every grasp).
    pub seconds: f64,
}

impl ObservedCounts {
    pub fn add(&mut self, c: &ObservedCheck) {
        self.checked += 1;
        match c.outcome {
            ObservedOutcome::Clear => self.clear += 1,
            ObservedOutcome::PreGrasp => self.pre_grasp += 1,
            ObservedOutcome::Approach => self.approach += 1,
            ObservedOutcome::Grasp => self.grasp += 1,
            ObservedOutcome::EmptyBetweenPads => self.empty_between_pads += 1,
        }
    }
    /// Grasps ranked last by the check.
    pub fn demoted(&self) -> usize {
        self.checked - self.clear
    }
}

/// The observed cloud with its k-d tree.
pub struct ObservedCloud {
    points: Vec<Point3<f64>>,
    tree: Tree,
}

impl ObservedCloud {
    pub fn new(points: &[Point3<f64>]) -> Self {
        ObservedCloud { points: points.to_vec(), tree: build_tree(points) }
    }

    fn within(&self, c: &Point3<f64>, radius: f64) -> impl Iterator<Item = &Point3<f64>> + '_ {
        self.tree.within_unsorted::<SquaredEuclidean>(&key(c), radius * radius).into_iter().map(|nn| &self.points[nn.item as usize])
    }

    /// The counts of one open gripper at `X_WG` approaching from `pregrasp_distance` back along its -z.
    pub fn gripper(&self, gripper: &GripperParams, X_WG: &Isometry3<f64>, pregrasp_distance: f64, p: &ObservedParams) -> GripperObservation {
        let m = p.margin;
        let back = Vector3::new(0.0, 0.0, pregrasp_distance);
        // the open boxes in G, inflated: (centre, half extents)
        let boxes: Vec<(Vector3<f64>, Vector3<f64>)> = gripper.open_boxes().iter().map(|(_, X_GB, c)| (X_GB.translation.vector, c.half_extents + Vector3::repeat(m))).collect();
        let (mut lo, mut hi) = (Vector3::repeat(f64::INFINITY), Vector3::repeat(f64::NEG_INFINITY));
        for (c, h) in &boxes {
            lo = lo.inf(&(c - h - back));
            hi = hi.sup(&(c + h));
        }
        let centre_G = Point3::from((lo + hi) / 2.0);
        let radius = (hi - lo).norm() / 2.0;
        let inside = |q: &Vector3<f64>, c: &Vector3<f64>, h: &Vector3<f64>| (q - c).abs().iter().zip(h.iter()).all(|(d, h)| d <= h);
        let (half_between, inv) = (Vector3::new(gripper.pad_width / 2.0, gripper.max_opening / 2.0, gripper.pad_length / 2.0), X_WG.inverse());
        let mut out = GripperObservation::default();
        for q_W in self.within(&(X_WG * centre_G), radius) {
            let q = (inv * q_W).coords;
            let at_grasp = boxes.iter().any(|(c, h)| inside(&q, c, h));
            let at_pre = boxes.iter().any(|(c, h)| inside(&q, &(c - back), h));
            // the sweep of a box along -z: the box lengthened by the distance toward -z
            let swept = boxes.iter().any(|(c, h)| (q.x - c.x).abs() <= h.x && (q.y - c.y).abs() <= h.y && q.z <= c.z + h.z && q.z >= c.z - h.z - pregrasp_distance);
            out.grasp += at_grasp as usize;
            out.pre_grasp += at_pre as usize;
            out.approach += (swept && !at_grasp && !at_pre) as usize;
            out.between += inside(&q, &Vector3::zeros(), &half_between) as usize;
        }
        out
    }

    /// Observed points in the pad footprint (inflated by `margin`) between the
    /// contacts `p_W_contacts` along the closing axis (± `margin`) of a gripper at `X_WG`.
    pub fn on_contacts(&self, gripper: &GripperParams, X_WG: &Isometry3<f64>, p_W_contacts: &[Point3<f64>; 2], margin: f64) -> usize {
        let inv = X_WG.inverse();
        let y = p_W_contacts.map(|c| (inv * c).y);
        let (lo, hi) = (y[0].min(y[1]) - margin, y[0].max(y[1]) + margin);
        let half = Vector3::new(gripper.pad_width / 2.0 + margin, (hi - lo) / 2.0, gripper.pad_length / 2.0 + margin);
        let centre_G = Point3::new(0.0, (lo + hi) / 2.0, 0.0);
        self.within(&(X_WG * centre_G), half.norm())
            .filter(|q_W| {
                let q = inv * *q_W;
                q.x.abs() <= half.x && q.z.abs() <= half.z && q.y >= lo && q.y <= hi
            })
            .count()
    }

    /// Both grippers of `g` and the first check one of them fails.
    pub fn check(&self, gripper: &GripperParams, g: &DualGrasp, pregrasp_distance: f64, p: &ObservedParams) -> ObservedCheck {
        let grippers = [0, 1].map(|k| {
            let a = &g.arms[k];
            let mut o = self.gripper(gripper, &a.X_WG, pregrasp_distance, p);
            if p.min_on_contacts > 0 {
                o.on_contacts = self.on_contacts(gripper, &a.X_WG, &[a.contacts[0].p, a.contacts[1].p], p.margin);
            }
            o
        });
        let any = |f: &dyn Fn(&GripperObservation) -> bool| grippers.iter().any(f);
        let outcome = if any(&|o| o.pre_grasp > p.max_stray) {
            ObservedOutcome::PreGrasp
        } else if any(&|o| o.approach > p.max_stray) {
            ObservedOutcome::Approach
        } else if any(&|o| o.grasp > p.max_stray) {
            ObservedOutcome::Grasp
        } else if any(&|o| o.between < p.min_between || o.on_contacts < p.min_on_contacts) {
            ObservedOutcome::EmptyBetweenPads
        } else {
            ObservedOutcome::Clear
        };
        ObservedCheck { outcome, grippers }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::analysis::Contact;
    use crate::synthesis::ArmGrasp;
    use nalgebra::{Translation3, UnitQuaternion};

    /// Points on a regular grid over the surface of an axis-aligned box, `step` apart.
    fn box_surface(lo: Point3<f64>, hi: Point3<f64>, step: f64) -> Vec<Point3<f64>> {
        let n = |a: f64, b: f64| ((b - a) / step).round().max(1.0) as usize;
        let (nx, ny, nz) = (n(lo.x, hi.x), n(lo.y, hi.y), n(lo.z, hi.z));
        let mut out = Vec::new();
        for i in 0..=nx {
            for j in 0..=ny {
                for k in 0..=nz {
                    if i == 0 || i == nx || j == 0 || j == ny || k == 0 || k == nz {
                        out.push(Point3::new(lo.x + (hi.x - lo.x) * i as f64 / nx as f64, lo.y + (hi.y - lo.y) * j as f64 / ny as f64, lo.z + (hi.z - lo.z) * k as f64 / nz as f64));
                    }
                }
            }
        }
        out
    }

    /// Both arms at `X`, their contacts on the faces of the 4 cm bar (G's y = ±0.02).
    fn dual(X: Isometry3<f64>) -> DualGrasp {
        let c = |y: f64| Contact { p: X * Point3::new(0.0, y, 0.0), n: X.rotation * Vector3::new(0.0, -y.signum(), 0.0) };
        let a = ArmGrasp { X_WG: X, contacts: [c(0.02), c(-0.02)], closed_y: [0.0, 0.0] };
        DualGrasp { q: 1.0, v1: 0.0, epsilon: 0.0, arms: [a.clone(), a] }
    }

    /// A 4 cm square bar along world z, observed on a 1 cm grid; the gripper
    /// approaches along world +x and closes along world y around it.
    fn scene() -> (Vec<Point3<f64>>, Isometry3<f64>) {
        let bar = box_surface(Point3::new(-0.02, -0.02, 0.0), Point3::new(0.02, 0.02, 0.6), 0.01);
        // TCP x = y × z = world -z
        let R = UnitQuaternion::from_basis_unchecked(&[-Vector3::z(), Vector3::y(), Vector3::x()]);
        (bar, Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.3), R))
    }

    #[test]
    fn a_clean_grasp_on_a_bar_is_clear_and_has_the_bar_between_its_pads() {
        let (bar, X) = scene();
        let cloud = ObservedCloud::new(&bar);
        let g = GripperParams::robotiq_2f140();
        let c = cloud.check(&g, &dual(X), 0.15, &ObservedParams::default());
        assert_eq!(c.outcome, ObservedOutcome::Clear, "{c:?}");
        // the closing box (30 × 136 × 40 mm) holds 3 of the bar's 1 cm layers, at
        // least the 6 points per layer on its two faces toward the pads
        assert!(c.grippers[0].between >= 18, "{c:?}");
        assert_eq!((c.grippers[0].pre_grasp, c.grippers[0].approach, c.grippers[0].grasp), (0, 0, 0));
    }

    /// A small cluster of points (3 × 3 × 3, 4 mm apart) around `c`.
    fn blob(c: Point3<f64>) -> Vec<Point3<f64>> {
        (0..27).map(|i| c + Vector3::new((i % 3) as f64 - 1.0, ((i / 3) % 3) as f64 - 1.0, (i / 9) as f64 - 1.0) * 0.004).collect()
    }

    #[test]
    fn a_blob_on_the_approach_path_fails_the_approach_and_one_at_the_finger_fails_the_grasp() {
        let (mut bar, X) = scene();
        let g = GripperParams::robotiq_2f140();
        // material 2 mm inside the +y pad's open face, 5 cm behind the pad's final
        // place: the pad passes through it in the last centimetres of the approach,
        // and neither end pose holds it (the finger link is further out in y, the palm further back)
        let at = X * Point3::new(0.0, g.max_opening / 2.0 - 0.002, -0.05);
        bar.extend(blob(at));
        let c = ObservedCloud::new(&bar).check(&g, &dual(X), 0.15, &ObservedParams::default());
        assert_eq!(c.outcome, ObservedOutcome::Approach, "{c:?}");
        assert!(c.grippers[0].approach > 1 && c.grippers[0].grasp == 0 && c.grippers[0].pre_grasp == 0, "{c:?}");
        // the other gripper of the dual grasp (same pose here) sees the same
        assert_eq!(c.grippers[0], c.grippers[1]);
        // a single stray point there is tolerated
        let (mut one, _) = scene();
        one.push(at);
        assert_eq!(ObservedCloud::new(&one).check(&g, &dual(X), 0.15, &ObservedParams::default()).outcome, ObservedOutcome::Clear);
        // a blob against the +y finger link's outer side at the grasp
        let (mut side, _) = scene();
        side.extend(blob(X * Point3::new(0.0, g.max_opening / 2.0 + g.pad_thickness + g.finger_thickness + 0.004, -0.03)));
        let c2 = ObservedCloud::new(&side).check(&g, &dual(X), 0.15, &ObservedParams::default());
        assert_eq!(c2.outcome, ObservedOutcome::Grasp, "{c2:?}");
        // without the margin the same blob (0-8 mm outside the link) is clear
        let tight = ObservedParams { margin: 0.0, ..Default::default() };
        let c3 = ObservedCloud::new(&side).check(&g, &dual(X), 0.15, &tight);
        assert!(c3.grippers[0].grasp < c2.grippers[0].grasp, "{c3:?} {c2:?}");
    }

    #[test]
    fn a_grasp_beyond_the_end_of_the_bar_has_nothing_between_its_pads() {
        let (bar, X) = scene();
        let g = GripperParams::robotiq_2f140();
        // 4 cm above the bar's top (world z 0.6): the pads (±1.5 cm in world z) close on air
        let above = Isometry3::from_parts(Translation3::new(0.0, 0.0, 0.64), X.rotation);
        let c = ObservedCloud::new(&bar).check(&g, &dual(above), 0.15, &ObservedParams::default());
        assert_eq!(c.outcome, ObservedOutcome::EmptyBetweenPads, "{c:?}");
        assert_eq!(c.grippers[0].between, 0);
        // asking for no point between the pads accepts it
        let none = ObservedParams { min_between: 0, min_on_contacts: 0, ..Default::default() };
        assert_eq!(ObservedCloud::new(&bar).check(&g, &dual(above), 0.15, &none).outcome, ObservedOutcome::Clear);
    }

    #[test]
    fn observed_points_only_beside_the_contacts_do_not_confirm_the_part() {
        let (bar, X) = scene();
        let g = GripperParams::robotiq_2f140();
        // the reconstruction puts a 2 cm part 4 cm along the closing axis from
        // the bar: TCP moved to world y = -0.04, contacts at G's y = ±0.01.
        // The bar is still inside the 136 mm closing region (G's y = +0.02 to
        // +0.06 from this TCP, clear of the open pad) but not where the pads will clamp.
        let off = Isometry3::from_parts(Translation3::new(0.0, -0.04, 0.3), X.rotation);
        let mut d = dual(off);
        for a in d.arms.iter_mut() {
            a.contacts = [0.01, -0.01].map(|y| Contact { p: off * Point3::new(0.0, y, 0.0), n: off.rotation * Vector3::new(0.0, -f64::signum(y), 0.0) });
        }
        let c = ObservedCloud::new(&bar).check(&g, &d, 0.15, &ObservedParams::default());
        assert!(c.grippers[0].between > 0, "the bar is in the closing region: {c:?}");
        assert_eq!(c.grippers[0].on_contacts, 0, "{c:?}");
        assert_eq!(c.outcome, ObservedOutcome::EmptyBetweenPads, "{c:?}");
        // with the check off the same grasp is clear (the closing-region check alone passes it)
        let off_check = ObservedParams { min_on_contacts: 0, ..Default::default() };
        assert_eq!(ObservedCloud::new(&bar).check(&g, &d, 0.15, &off_check).outcome, ObservedOutcome::Clear);
        // the grasp centred on the bar has the bar's points on its contacts
        let on = ObservedCloud::new(&bar).check(&g, &dual(X), 0.15, &ObservedParams::default());
        assert!(on.grippers[0].on_contacts >= 6 && on.clear(), "{on:?}");
    }

    #[test]
    fn the_pre_grasp_is_checked_where_the_approach_starts() {
        let (mut bar, X) = scene();
        let g = GripperParams::robotiq_2f140();
        // material 30 cm back on the TCP axis: inside the palm at the 0.15 m pre-grasp
        // (palm from 0.2 to 0.075 m behind the TCP), behind the palm at the grasp
        bar.extend(blob(X * Point3::new(0.0, 0.0, -0.30)));
        let c = ObservedCloud::new(&bar).check(&g, &dual(X), 0.15, &ObservedParams::default());
        assert_eq!(c.outcome, ObservedOutcome::PreGrasp, "{c:?}");
        assert_eq!(c.grippers[0].grasp, 0);
        // an approach of 5 cm starts in front of it: clear
        let short = ObservedCloud::new(&bar).check(&g, &dual(X), 0.05, &ObservedParams::default());
        assert_eq!(short.outcome, ObservedOutcome::Clear, "{short:?}");
    }
}
