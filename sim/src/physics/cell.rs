//! The robot cell in Bullet, driven and read like the real hardware.
//!
//! Floor, the chair as one dynamic compound body, and arms a and b (UR10 with a
//! 2F-140, `ur10.rs`) at their DESIGN.md §1 bases. The cell takes what a real
//! cell takes — a joint position/velocity target per arm (UR's servoj) and gripper
//! commands (close with a force, open) — and reports what a real cell reports:
//! joint states (position, velocity, effort) and gripper states (width, velocity,
//! force, object detected). The ground truth the judge needs (chair pose, pad
//! contact forces) is recorded beside it every 10 ms for [`verdict::judge`]; it is
//! never handed to a controller.
//!
//! Both the in-process episode runner and the simulator process on the bus
//! (`chairlift-sim run`) step this one type, so a lift means the same in both.
#![allow(non_snake_case)]

use super::bullet::{MotorId, MultiBody, ObjectId, PhysicsError, World};
use super::chair_body::ChairBody;
use super::gripper::GripperModel;
use super::lift::{floor_and_chair, LiftConfig};
use super::ur10::{self, ArmLinks};
use super::verdict::{judge, Record, Sample, Verdict, VerdictParams};
use nalgebra::{Isometry3, Point3};

/// Six joint angles of one arm (rad), UR order.
pub type Joints = [f64; 6];

/// A gripper command as the 2F-140 takes it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum GripperAction {
    /// Hold the pads where they are.
    Stop,
    /// Close at `speed` (m/s per pad) until blocked, then squeeze with `force` (N).
    Close { speed: f64, force: f64 },
    /// Open fully at `speed`.
    Open { speed: f64 },
}

/// What the gripper reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GripperReading {
    /// Distance between the pads' inner faces (m).
    pub width: f64,
    /// Rate of change of the width (m/s, negative while closing).
    pub velocity: f64,
    /// Grip force the actuator applies (N).
    pub force: f64,
    pub moving: bool,
    /// Closing and stopped short of fully closed: something is between the pads.
    pub object_detected: bool,
}

/// What an arm reports.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JointReading {
    pub position: Joints,
    pub velocity: Joints,
    /// Motor torque over the last step (N m).
    pub effort: Joints,
}

struct Arm {
    mb: MultiBody,
    links: ArmLinks,
    joints: [MotorId; 6],
    pads: [MotorId; 2],
    pad_objects: [ObjectId; 2],
    target: (Joints, Joints),
    action: GripperAction,
}

/// Floor, chair and the two arms; see the module docs.
pub struct RobotCell {
    world: World,
    chair: ChairBody,
    chair_object: ObjectId,
    arms: [Arm; 2],
    cfg: LiftConfig,
    steps: u64,
    record: Record,
    grasped_at: Option<f64>,
}

/// Arm names in cell order.
pub const ARMS: [char; 2] = ['a', 'b'];

impl RobotCell {
    /// The chair standing as given, arm a at `q0[0]`, arm b at `q0[1]`, grippers
    /// open. Physics parameters (friction, step, solver, gripper) from `cfg`.
    pub fn new(chair: &ChairBody, q0: [Joints; 2], cfg: &LiftConfig) -> Result<RobotCell, PhysicsError> {
        let (mut world, chair_object) = floor_and_chair(chair, cfg)?;
        let mut arms = Vec::with_capacity(2);
        for (g, name) in ARMS.iter().enumerate() {
            let X_WB = ur10::base_pose(*name).expect("arms a and b have bases");
            let (spec, links) = ur10::ur10_with_gripper(X_WB, &cfg.gripper);
            let mb = world.add_multibody(&spec)?;
            for o in mb.link_objects.iter().flatten() {
                world.set_friction(*o, cfg.mu)?;
            }
            // pads: torsional friction on top of that Coulomb mu, as in the gantry and arm lifts
            cfg.gripper.set_pad_friction(&mut world, &mb, &links.gripper)?;
            let mut joints = Vec::with_capacity(6);
            for j in 0..6 {
                world.set_joint_position(mb.id, links.joints[j], q0[g][j])?;
                joints.push(world.add_motor(mb.id, links.joints[j], ur10::EFFORT[j] * cfg.dt)?);
            }
            let mut pads = Vec::with_capacity(2);
            for &p in &links.gripper.pads {
                world.add_joint_limit(mb.id, p, 0.0, cfg.gripper.stroke())?;
                pads.push(world.add_motor(mb.id, p, cfg.gripper.max_force * cfg.dt)?);
            }
            let pad_object = |k: usize| {
                mb.link_objects[links.gripper.pads[k]]
                    .ok_or(PhysicsError::BadArgument { call: "robot cell", detail: "gripper pads have no colliders".into() })
            };
            let pad_objects = [pad_object(0)?, pad_object(1)?];
            arms.push(Arm {
                mb,
                links,
                joints: [joints[0], joints[1], joints[2], joints[3], joints[4], joints[5]],
                pads: [pads[0], pads[1]],
                pad_objects,
                target: (q0[g], [0.0; 6]),
                action: GripperAction::Open { speed: cfg.gripper.closing_speed },
            });
        }
        let [a, b]: [Arm; 2] = arms.try_into().map_err(|_| PhysicsError::BadArgument { call: "robot cell", detail: "two arms".into() })?;
        Ok(RobotCell {
            world,
            chair: chair.clone(),
            chair_object,
            arms: [a, b],
            cfg: *cfg,
            steps: 0,
            record: Record { samples: Vec::new(), t_grasped: f64::INFINITY },
            grasped_at: None,
        })
    }

    /// Simulated time since the start (s).
    pub fn time(&self) -> f64 {
        self.steps as f64 * self.cfg.dt
    }

    pub fn dt(&self) -> f64 {
        self.cfg.dt
    }

    pub fn gripper_model(&self) -> &GripperModel {
        &self.cfg.gripper
    }

    /// The servo target of arm `arm` (0 = a, 1 = b): position and feed-forward velocity.
    pub fn set_joint_target(&mut self, arm: usize, q: &Joints, qd: &Joints) {
        self.arms[arm].target = (*q, *qd);
    }

    pub fn set_gripper(&mut self, arm: usize, action: GripperAction) {
        self.arms[arm].action = action;
    }

    /// One physics step of `dt`; a judge sample every 10 ms.
    pub fn step(&mut self) -> Result<(), PhysicsError> {
        let dt = self.cfg.dt;
        for arm in &self.arms {
            let (q, qd) = arm.target;
            for j in 0..6 {
                self.world.set_motor(arm.joints[j], q[j], 0.2, qd[j], 1.0, ur10::EFFORT[j] * dt)?;
            }
            for &m in &arm.pads {
                match arm.action {
                    // hold: a stiff position motor at the current travel would need the
                    // travel; a zero-velocity motor with the full force does the same
                    GripperAction::Stop => self.world.set_motor(m, 0.0, 0.0, 0.0, 1.0, self.cfg.gripper.max_force * dt)?,
                    GripperAction::Close { speed, force } => {
                        let f = force.clamp(0.0, self.cfg.gripper.max_force);
                        self.world.set_motor(m, 0.0, 0.0, speed.abs(), 1.0, f * dt)?
                    }
                    GripperAction::Open { speed } => {
                        self.world.set_motor(m, 0.0, 0.0, -speed.abs(), 1.0, self.cfg.gripper.max_force * dt)?
                    }
                }
            }
        }
        self.world.step(dt, 1)?;
        self.steps += 1;
        if self.steps % 10 == 0 {
            self.sample()?;
        }
        Ok(())
    }

    fn sample(&mut self) -> Result<(), PhysicsError> {
        let t = self.time();
        let X_WC = self.world.rigid_pose(self.chair_object)?;
        let mut p_W_pad = [[Point3::origin(); 2]; 2];
        let mut pad_force = [[0.0; 2]; 2];
        for g in 0..2 {
            for k in 0..2 {
                let arm = &self.arms[g];
                p_W_pad[g][k] = Point3::from(self.world.link_pose(&arm.mb, Some(arm.links.gripper.pads[k]))?.translation.vector);
                let c = self.world.contacts(self.chair_object, arm.pad_objects[k])?;
                pad_force[g][k] = c.iter().filter(|c| c.distance < 1e-3).map(|c| c.impulse).sum::<f64>() / self.cfg.dt;
            }
        }
        // the grasp is complete when both grippers report an object
        if self.grasped_at.is_none() && (0..2).all(|g| self.gripper_state(g).is_ok_and(|s| s.object_detected)) {
            self.grasped_at = Some(t);
            self.record.t_grasped = t;
        }
        self.record.samples.push(Sample { t, lowest_z: self.chair.lowest_z(&X_WC), X_WC, p_W_pad, pad_force });
        Ok(())
    }

    pub fn joint_state(&self, arm: usize) -> Result<JointReading, PhysicsError> {
        let a = &self.arms[arm];
        let mut r = JointReading { position: [0.0; 6], velocity: [0.0; 6], effort: [0.0; 6] };
        for j in 0..6 {
            let (q, qd) = self.world.joint_state(a.mb.id, a.links.joints[j])?;
            r.position[j] = q;
            r.velocity[j] = qd;
            r.effort[j] = self.world.motor_impulse(a.joints[j])? / self.cfg.dt;
        }
        Ok(r)
    }

    pub fn gripper_state(&self, arm: usize) -> Result<GripperReading, PhysicsError> {
        let a = &self.arms[arm];
        let g = &self.cfg.gripper;
        let (mut travel, mut speed, mut force) = (0.0, 0.0, 0.0f64);
        for k in 0..2 {
            let (q, qd) = self.world.joint_state(a.mb.id, a.links.gripper.pads[k])?;
            travel += q;
            speed += qd;
            force = force.max(self.world.motor_impulse(a.pads[k])?.abs() / self.cfg.dt);
        }
        let width = (g.hand.max_opening - travel).max(0.0);
        let moving = speed.abs() > 2e-3;
        let closing = matches!(a.action, GripperAction::Close { .. });
        let object_detected = closing && !moving && travel < 2.0 * g.stroke() - 2e-3 && force > 0.5 * g.max_force.min(10.0);
        Ok(GripperReading { width, velocity: -speed, force, moving, object_detected })
    }

    /// The chair's pose (ground truth, for the judge and pictures only).
    pub fn chair_pose(&self) -> Result<Isometry3<f64>, PhysicsError> {
        self.world.rigid_pose(self.chair_object)
    }

    /// TCP pose of an arm's gripper in W (ground truth).
    pub fn tcp_pose(&self, arm: usize) -> Result<Isometry3<f64>, PhysicsError> {
        let a = &self.arms[arm];
        self.world.link_pose(&a.mb, Some(a.links.gripper.palm))
    }

    /// Take `t` as the end of grasping if the grippers never both reported an
    /// object (slip is measured from here).
    pub fn mark_grasped(&mut self, t: f64) {
        if self.grasped_at.is_none() {
            self.record.t_grasped = t;
        }
    }

    /// A new grasp attempt starts (closed-loop retries): forget when an earlier
    /// attempt's grippers reported an object, so slip is measured from this
    /// attempt's grasp.
    pub fn begin_attempt(&mut self) {
        self.grasped_at = None;
        self.record.t_grasped = f64::INFINITY;
    }

    /// When both grippers first reported an object (s), if they did.
    pub fn grasped_at(&self) -> Option<f64> {
        self.grasped_at
    }

    pub fn record(&self) -> &Record {
        &self.record
    }

    /// The verdict over what was recorded so far.
    pub fn verdict(&self, p: &VerdictParams) -> Verdict {
        let mut record = self.record.clone();
        if !record.t_grasped.is_finite() {
            record.t_grasped = record.samples.last().map_or(0.0, |s| s.t);
        }
        judge(&record, p)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::physics::chair_body::ChairMass;
    use geometry::chair::{Chair, ChairKind};

    fn home() -> [Joints; 2] {
        [control::cell::home(control::cell::ArmId::A), control::cell::home(control::cell::ArmId::B)]
    }

    /// Arms held at a pose stay there; a commanded joint move is followed; a chair
    /// nobody touches stays on the floor (verdict: not lifted).
    #[test]
    fn arms_track_targets_and_an_untouched_chair_is_not_lifted() {
        let chair = ChairBody::from_chair(&Chair::generate(ChairKind::Dining, 3), ChairMass::Total(6.0)).unwrap();
        let q0 = home();
        let mut cell = RobotCell::new(&chair, q0, &LiftConfig::default()).unwrap();
        for _ in 0..300 {
            cell.step().unwrap();
        }
        let s = cell.joint_state(0).unwrap();
        for j in 0..6 {
            assert!((s.position[j] - q0[0][j]).abs() < 2e-3, "joint {j} held: {} vs {}", s.position[j], q0[0][j]);
        }
        // move arm b's base joint by 0.2 rad with a linear ramp over 1 s
        let mut q = q0[1];
        for k in 1..=1500 {
            let f = (k as f64 / 1000.0).min(1.0);
            q[0] = q0[1][0] + 0.2 * f;
            cell.set_joint_target(1, &q, &[if k <= 1000 { 0.2 } else { 0.0 }, 0.0, 0.0, 0.0, 0.0, 0.0]);
            cell.step().unwrap();
        }
        let s = cell.joint_state(1).unwrap();
        assert!((s.position[0] - (q0[1][0] + 0.2)).abs() < 5e-3, "tracked: {}", s.position[0] - q0[1][0]);
        let g = cell.gripper_state(0).unwrap();
        assert!((g.width - cell.gripper_model().hand.max_opening).abs() < 1e-3 && !g.object_detected, "{g:?}");
        let v = cell.verdict(&VerdictParams::default());
        assert!(!v.lifted && v.lift_height < 0.01, "{v:?}");
        assert!((cell.time() - 1.8).abs() < 1e-9);
    }

    /// Closing on air: the pads travel to fully closed and report no object.
    #[test]
    fn a_gripper_closing_on_air_closes_fully_and_detects_nothing() {
        let chair = ChairBody::from_chair(&Chair::generate(ChairKind::Stool, 0), ChairMass::Total(3.0)).unwrap();
        let mut cell = RobotCell::new(&chair, home(), &LiftConfig::default()).unwrap();
        cell.set_gripper(0, GripperAction::Close { speed: 0.1, force: 100.0 });
        for _ in 0..1500 {
            cell.step().unwrap();
        }
        let g = cell.gripper_state(0).unwrap();
        assert!(g.width < 2e-3, "closed: {g:?}");
        assert!(!g.object_detected, "{g:?}");
        let open = cell.gripper_state(1).unwrap();
        assert!((open.width - cell.gripper_model().hand.max_opening).abs() < 1e-3, "arm b untouched: {open:?}");
    }
}
