//! A scripted lift: floor, the chair as one dynamic compound body, two 2F-140
//! grippers, 1 kHz.
//!
//! The gripper bases are driven by strong position motors on a gantry mount
//! (`mount.rs`), not yet by the UR10 multibodies: the grasp pose is reached by
//! construction, the pads close with the force-limited actuators (125 N), and the
//! mounts then lift the TCPs along +z. Phases: settle, close, lift (quintic),
//! hold; the record feeds the pure [`verdict::judge`](super::verdict::judge).
#![allow(non_snake_case)]

use super::bullet::{MotorId, MultiBody, ObjectId, PhysicsError, World};
use super::chair_body::ChairBody;
use super::gripper::{GripperLinks, GripperModel};
use super::mount::gantry_gripper;
use super::verdict::{judge, Record, Sample, Verdict, VerdictParams};
use nalgebra::{Isometry3, Point3, Vector3};
use std::time::Instant;

/// Parameters of the scripted lift.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LiftConfig {
    /// Coulomb friction of pads, chair on floor (reference implementation: 0.8).
    pub mu: f64,
    pub dt: f64,
    pub gripper: GripperModel,
    /// How far the TCPs rise (m).
    pub lift_height: f64,
    pub settle_s: f64,
    pub close_s: f64,
    pub lift_s: f64,
    pub hold_s: f64,
    /// Force limit of each gantry axis (N).
    pub mount_force: f64,
    /// Sequential-impulse iterations per step.
    pub solver_iterations: u32,
    pub verdict: VerdictParams,
}

impl Default for LiftConfig {
    fn default() -> Self {
        LiftConfig {
            mu: 0.8,
            dt: 1e-3,
            gripper: GripperModel::default(),
            lift_height: 0.25,
            settle_s: 0.2,
            close_s: 0.8,
            lift_s: 1.5,
            hold_s: 2.2,
            mount_force: 2000.0,
            solver_iterations: 20,
            verdict: VerdictParams::default(),
        }
    }
}

/// What a lift produced.
#[derive(Debug, Clone)]
pub struct LiftOutcome {
    pub verdict: Verdict,
    pub record: Record,
    pub steps: u64,
    pub sim_seconds: f64,
    pub wall_seconds: f64,
}

impl LiftOutcome {
    /// Simulated seconds per wall-clock second.
    pub fn real_time_factor(&self) -> f64 {
        self.sim_seconds / self.wall_seconds.max(1e-9)
    }
}

struct Rig {
    mb: MultiBody,
    links: GripperLinks,
    axes: [MotorId; 3],
    pads: [MotorId; 2],
    pad_objects: [ObjectId; 2],
}

/// The world every lift starts from: the floor (friction `cfg.mu`) and the chair
/// as one dynamic compound body standing as generated. Returns the chair's body.
pub(crate) fn floor_and_chair(chair: &ChairBody, cfg: &LiftConfig) -> Result<(World, ObjectId), PhysicsError> {
    let mut world = World::new()?;
    world.set_solver_iterations(cfg.solver_iterations)?;
    let plane = world.add_plane_shape(Vector3::z(), 0.0)?;
    let floor = world.add_rigid_body(plane, 0.0, Vector3::zeros(), &Isometry3::identity())?;
    world.set_friction(floor, cfg.mu)?;
    let shape = world.add_compound(&chair.pieces)?;
    let body = world.add_rigid_body(shape, chair.mass, chair.inertia_diag, &chair.X_WI)?;
    // Bullet multiplies the frictions of a pair: chair 1.0 × pad (or floor) mu;
    // likewise the torsional friction: chair 1.0 × the pad's (floor: 0)
    world.set_friction(body, 1.0)?;
    world.set_spinning_friction(body, 1.0)?;
    Ok((world, body))
}

/// Run the lift of `chair` (standing as generated) with the two TCPs starting at
/// `grasps` (gripper open).
pub fn scripted_lift(chair: &ChairBody, grasps: [Isometry3<f64>; 2], cfg: &LiftConfig) -> Result<LiftOutcome, PhysicsError> {
    let dt = cfg.dt;
    let (mut world, body) = floor_and_chair(chair, cfg)?;

    let mut rigs = Vec::new();
    for X_WG in grasps {
        let (spec, links) = gantry_gripper(&cfg.gripper, X_WG);
        let mb = world.add_multibody(&spec)?;
        for o in mb.link_objects.iter().flatten() {
            world.set_friction(*o, cfg.mu)?;
        }
        cfg.gripper.set_pad_friction(&mut world, &mb, &links)?;
        let imp = cfg.mount_force * dt;
        let axes = [world.add_motor(mb.id, 0, imp)?, world.add_motor(mb.id, 1, imp)?, world.add_motor(mb.id, 2, imp)?];
        let f = cfg.gripper.max_force * dt;
        let mut pads = Vec::new();
        for &p in &links.pads {
            world.add_joint_limit(mb.id, p, 0.0, cfg.gripper.stroke())?;
            let m = world.add_motor(mb.id, p, f)?;
            // hold open during settling
            world.set_motor(m, 0.0, 0.5, 0.0, 1.0, f)?;
            pads.push(m);
        }
        let pad_objects = [
            mb.link_objects[links.pads[0]].expect("pads have colliders"),
            mb.link_objects[links.pads[1]].expect("pads have colliders"),
        ];
        rigs.push(Rig { mb, links, axes, pads: [pads[0], pads[1]], pad_objects });
    }

    let t_close = cfg.settle_s;
    let t_lift = t_close + cfg.close_s;
    let t_hold = t_lift + cfg.lift_s;
    let t_end = t_hold + cfg.hold_s;
    let n_steps = (t_end / dt).round() as u64;
    let mut record = Record { samples: Vec::with_capacity((n_steps / 10) as usize + 1), t_grasped: t_lift };
    let wall = Instant::now();
    for k in 0..n_steps {
        let t = k as f64 * dt;
        // mount setpoints: quintic rise of the TCP along +z
        let s = ((t - t_lift) / cfg.lift_s).clamp(0.0, 1.0);
        let z = cfg.lift_height * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5));
        let vz = if (0.0..1.0).contains(&s) {
            cfg.lift_height * (30.0 * s * s - 60.0 * s.powi(3) + 30.0 * s.powi(4)) / cfg.lift_s
        } else {
            0.0
        };
        for rig in &rigs {
            let imp = cfg.mount_force * dt;
            world.set_motor(rig.axes[0], 0.0, 0.5, 0.0, 1.0, imp)?;
            world.set_motor(rig.axes[1], 0.0, 0.5, 0.0, 1.0, imp)?;
            world.set_motor(rig.axes[2], z, 0.5, vz, 1.0, imp)?;
            if k == (t_close / dt).round() as u64 {
                let f = cfg.gripper.max_force * dt;
                for &m in &rig.pads {
                    world.set_motor(m, 0.0, 0.0, cfg.gripper.closing_speed, 1.0, f)?;
                }
            }
        }
        world.step(dt, 1)?;
        if k % 10 == 9 || k + 1 == n_steps {
            let X_WC = world.rigid_pose(body)?;
            let mut p_W_pad = [[Point3::origin(); 2]; 2];
            let mut pad_force = [[0.0; 2]; 2];
            for (g, rig) in rigs.iter().enumerate() {
                for j in 0..2 {
                    p_W_pad[g][j] = Point3::from(world.link_pose(&rig.mb, Some(rig.links.pads[j]))?.translation.vector);
                    let c = world.contacts(body, rig.pad_objects[j])?;
                    pad_force[g][j] = c.iter().filter(|c| c.distance < 1e-3).map(|c| c.impulse).sum::<f64>() / dt;
                }
            }
            record.samples.push(Sample { t: (k + 1) as f64 * dt, lowest_z: chair.lowest_z(&X_WC), X_WC, p_W_pad, pad_force });
        }
    }
    let wall_seconds = wall.elapsed().as_secs_f64();
    let verdict = judge(&record, &cfg.verdict);
    Ok(LiftOutcome { verdict, record, steps: n_steps, sim_seconds: n_steps as f64 * dt, wall_seconds })
}

/// Hand-placed grasps on a four-legged chair with a backrest (dining, ladder,
/// armchair): gripper 0 from the front on the front-left leg at 0.25 m, closing
/// across the leg; gripper 1 from above on the -y top corner of the backrest
/// plate, closing across its thickness. None if the parts are missing.
pub fn backrest_and_leg_grasps(chair: &geometry::chair::Chair) -> Option<[Isometry3<f64>; 2]> {
    use geometry::chair::PartShape;
    let leg = chair.parts.iter().find(|p| p.name == "leg_front_left")?;
    let back = chair.parts.iter().find(|p| p.name == "backrest")?;
    let PartShape::Cuboid { half_extents: hb } = back.shape else { return None };
    // leg: point on its axis at z = 0.25
    let a_W = (leg.X_WP.rotation * Vector3::z()).normalize();
    let c = leg.X_WP.translation.vector;
    let p_leg = c + a_W * ((0.25 - c.z) / a_W.z);
    let z_leg = (-Vector3::x() + a_W * a_W.x).normalize();
    let y_leg = a_W.cross(&z_leg).normalize();
    let X_leg = frame(p_leg, y_leg, z_leg);
    // backrest: top corner on -y, 3 cm in from the edge, pads 1.5 cm below the top
    let R = back.X_WP.rotation;
    let p_back = back.X_WP * Point3::new(0.0, -hb.y + 0.03, hb.z - 0.015);
    let X_back = frame(p_back.coords, R * Vector3::x(), -(R * Vector3::z()));
    Some([X_leg, X_back])
}

fn frame(p: Vector3<f64>, y: Vector3<f64>, z: Vector3<f64>) -> Isometry3<f64> {
    let x = y.cross(&z);
    let rot = nalgebra::UnitQuaternion::from_basis_unchecked(&[x, y, z]);
    Isometry3::from_parts(nalgebra::Translation3::from(p), rot)
}

/// Hand-placed grasps for the arms: gripper 0 (arm a) on the front-left leg as in
/// [`backrest_and_leg_grasps`]; gripper 1 (arm b) on the top of the -y back post
/// (the backrest's corner), approached horizontally along +y and closing across
/// the post `from_top` metres below its top — the grasp from above is out of the
/// UR10's reach from (-1, -1).
pub fn back_post_and_leg_grasps(chair: &geometry::chair::Chair, from_top: f64) -> Option<[Isometry3<f64>; 2]> {
    use geometry::chair::PartShape;
    let [leg, _] = backrest_and_leg_grasps(chair)?;
    let post = chair.parts.iter().find(|p| p.name == "back_post_right")?;
    let PartShape::Cuboid { half_extents: h } = post.shape else { return None };
    let axis = (post.X_WP.rotation * Vector3::z()).normalize();
    let p = post.X_WP * Point3::new(0.0, 0.0, h.z - from_top.clamp(0.02, 2.0 * h.z));
    let z = (Vector3::y() - axis * axis.y).normalize();
    let y = axis.cross(&z).normalize();
    Some([leg, frame(p.coords, y, z)])
}
