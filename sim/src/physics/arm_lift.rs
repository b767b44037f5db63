//! The scripted lift driven by the two UR10 arms (URDF multibodies, `ur10.rs`)
//! instead of gantry mounts: the grasps are assigned to arm a (gripper 0) and b
//! (gripper 1), the arms start at the analytic IK solution (control crate) of the
//! open grasp nearest the cell's home whose lift path keeps the arm links off the
//! floor, the chair and the other arm (the arms collide in Bullet, see `ur10.rs`),
//! and the TCPs' rise along +z is streamed as joint setpoints (IK every 10 ms,
//! nearest solution to the previous) to joint motors limited to the UR10's efforts.
#![allow(non_snake_case)]

use super::bullet::{PhysicsError, Shape};
use super::chair_body::ChairBody;
use super::lift::{floor_and_chair, LiftConfig, LiftOutcome};
use super::ur10;
use super::verdict::{judge, Record, Sample};
use control::cell::{home, ArmId};
use control::collision::{ChairObstacle, Scene};
use control::kinematics::{solve_ik, Joints, UR10, UR10_LIMITS};
use control::reach::check::candidate_solutions;
use nalgebra::{Isometry3, Point3};
use std::time::Instant;

/// IK of TCP pose `X_WG` for the arm at `X_WB`, nearest to `q_ref`.
pub fn ik_nearest(X_WB: &Isometry3<f64>, X_WG: &Isometry3<f64>, tcp_offset: f64, q_ref: &Joints) -> Option<Joints> {
    let X_BF = X_WB.inverse() * X_WG * Isometry3::translation(0.0, 0.0, -tcp_offset);
    let r = solve_ik(&UR10, &X_BF, &UR10_LIMITS);
    r.solutions
        .iter()
        .filter_map(|q| UR10_LIMITS.nearest_equivalent(q, q_ref))
        .min_by(|a, b| dist(a, q_ref).total_cmp(&dist(b, q_ref)))
}

/// Largest joint change between two 10 ms waypoints of a lift path (rad): 3× the
/// UR10's top speed (pi rad/s) over 10 ms is 0.094 rad.
const MAX_JOINT_STEP: f64 = 0.1;

/// The joint paths of both arms through the lift (a waypoint every 10 ms): for
/// each arm, control's IK candidates of its grasp (nearest the cell's home first)
/// are tracked along the rise (nearest solution to the previous waypoint); a path
/// that flips branch (a joint jumps by more than [`MAX_JOINT_STEP`]) or
/// whose arm links touch the floor, or the chair before the rise starts (it rises
/// with the TCPs after), in control's collision model (the URDF solids the
/// simulated arms collide with) is dropped, and the first pair
/// of surviving paths that keep the arms apart wins.
fn plan_lift(
    chair: &ChairBody,
    grasps: &[Isometry3<f64>; 2],
    tcp_offset: f64,
    n_way: usize,
    rise: &dyn Fn(f64) -> f64,
) -> Result<Vec<Vec<Joints>>, PhysicsError> {
    let obstacle = ChairObstacle::from_mesh(&chair_hulls(chair)).map_err(|e| PhysicsError::BadArgument { call: "arm lift", detail: e.to_string() })?;
    let scene = Scene::ur10_cell(Some(obstacle));
    // once the TCPs rise the chair rises with them: from then on only the floor
    let lifting = Scene::ur10_cell(None);
    let bases = [ur10::base_pose('a').expect("arm a"), ur10::base_pose('b').expect("arm b")];
    let mut feasible: Vec<Vec<Vec<Joints>>> = Vec::new();
    for g in 0..2 {
        let arm = [ArmId::A, ArmId::B][g];
        let (_, starts) = candidate_solutions(arm, &grasps[g], &home(arm));
        if starts.is_empty() {
            return Err(PhysicsError::BadArgument { call: "arm lift", detail: format!("grasp {g} is out of reach of arm {}", arm.name()) });
        }
        let mut ok = Vec::new();
        let mut why: Vec<String> = Vec::new();
        'cand: for q0 in starts {
            let mut q = q0;
            let mut plan = Vec::with_capacity(n_way);
            for i in 0..n_way {
                let X = Isometry3::translation(0.0, 0.0, rise(i as f64 * 0.01)) * grasps[g];
                match ik_nearest(&bases[g], &X, tcp_offset, &q) {
                    // a jump between 10 ms waypoints is a branch flip (a singularity crossed)
                    Some(next) if (0..6).any(|j| (next[j] - q[j]).abs() > MAX_JOINT_STEP) => {
                        why.push(format!("lift path flips IK branch at t = {:.2} s", i as f64 * 0.01));
                        continue 'cand;
                    }
                    Some(next) => q = next,
                    None => {
                        why.push(format!("lift path leaves its reach at t = {:.2} s", i as f64 * 0.01));
                        continue 'cand;
                    }
                }
                if i % 5 == 0 || i + 1 == n_way {
                    let world = if rise(i as f64 * 0.01) > 0.0 { &lifting } else { &scene };
                    if let Some(c) = world.check_static(g, &q) {
                        why.push(format!("{} hits the {:?} at t = {:.2} s", c.link, c.with, i as f64 * 0.01));
                        continue 'cand;
                    }
                }
                plan.push(q);
            }
            ok.push(plan);
        }
        if ok.is_empty() {
            return Err(PhysicsError::BadArgument {
                call: "arm lift",
                detail: format!("no IK solution of grasp {g} lifts collision-free with arm {}: {}", arm.name(), why.join("; ")),
            });
        }
        feasible.push(ok);
    }
    for pa in &feasible[0] {
        for pb in &feasible[1] {
            if (0..n_way).step_by(5).chain([n_way - 1]).all(|i| scene.check_arms(&pa[i], &pb[i]).is_none()) {
                return Ok(vec![pa.clone(), pb.clone()]);
            }
        }
    }
    Err(PhysicsError::BadArgument { call: "arm lift", detail: "every pair of collision-free lift paths makes the arms collide".into() })
}

/// The chair's convex pieces in W (standing as generated) as one triangle mesh of
/// their hulls, for control's collision check.
fn chair_hulls(chair: &ChairBody) -> geometry::TriMesh {
    let mut mesh = geometry::TriMesh { vertices: Vec::new(), triangles: Vec::new() };
    for (shape, X_IP) in &chair.pieces {
        let local: Vec<Point3<f64>> = match shape {
            Shape::Box { half_extents: h } => (0..8)
                .map(|k| Point3::new(if k & 1 == 0 { -h.x } else { h.x }, if k & 2 == 0 { -h.y } else { h.y }, if k & 4 == 0 { -h.z } else { h.z }))
                .collect(),
            Shape::CylinderZ { radius, half_height } => (0..48)
                .map(|k| {
                    let a = (k % 24) as f64 * std::f64::consts::TAU / 24.0;
                    Point3::new(radius * a.cos(), radius * a.sin(), if k < 24 { -half_height } else { *half_height })
                })
                .collect(),
            Shape::ConvexHull { points } => points.clone(),
        };
        let X_WP = chair.X_WI * X_IP;
        let pts: Vec<Point3<f64>> = local.iter().map(|p| X_WP * p).collect();
        let (v, t) = parry3d_f64::transformation::convex_hull(&pts);
        let base = mesh.vertices.len() as u32;
        mesh.vertices.extend(v);
        mesh.triangles.extend(t.iter().map(|t| [t[0] + base, t[1] + base, t[2] + base]));
    }
    mesh
}

fn dist(a: &Joints, b: &Joints) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Run the lift with the arms. Errors if a grasp or the lift path is out of reach.
pub fn arm_lift(chair: &ChairBody, grasps: [Isometry3<f64>; 2], cfg: &LiftConfig) -> Result<LiftOutcome, PhysicsError> {
    let dt = cfg.dt;
    let t_close = cfg.settle_s;
    let t_lift = t_close + cfg.close_s;
    let t_hold = t_lift + cfg.lift_s;
    let t_end = t_hold + cfg.hold_s;
    let n_steps = (t_end / dt).round() as u64;
    let rise = |t: f64| {
        let s = ((t - t_lift) / cfg.lift_s).clamp(0.0, 1.0);
        cfg.lift_height * (10.0 * s.powi(3) - 15.0 * s.powi(4) + 6.0 * s.powi(5))
    };
    // joint setpoints every 10 ms
    let bases = [ur10::base_pose('a').expect("arm a"), ur10::base_pose('b').expect("arm b")];
    let n_way = (t_end / 0.01).ceil() as usize + 2;
    let plans = plan_lift(chair, &grasps, cfg.gripper.hand.tcp_offset, n_way, &rise)?;

    let (mut world, body) = floor_and_chair(chair, cfg)?;
    let mut arms = Vec::new();
    for g in 0..2 {
        let (spec, links) = ur10::ur10_with_gripper(bases[g], &cfg.gripper);
        let mb = world.add_multibody(&spec)?;
        for o in mb.link_objects.iter().flatten() {
            world.set_friction(*o, cfg.mu)?;
        }
        cfg.gripper.set_pad_friction(&mut world, &mb, &links.gripper)?;
        let mut joints = Vec::new();
        for j in 0..6 {
            world.set_joint_position(mb.id, links.joints[j], plans[g][0][j])?;
            joints.push(world.add_motor(mb.id, links.joints[j], ur10::EFFORT[j] * dt)?);
        }
        let f = cfg.gripper.max_force * dt;
        let mut pads = Vec::new();
        for &p in &links.gripper.pads {
            world.add_joint_limit(mb.id, p, 0.0, cfg.gripper.stroke())?;
            let m = world.add_motor(mb.id, p, f)?;
            world.set_motor(m, 0.0, 0.5, 0.0, 1.0, f)?;
            pads.push(m);
        }
        let pad_objects = [mb.link_objects[links.gripper.pads[0]].expect("pad"), mb.link_objects[links.gripper.pads[1]].expect("pad")];
        arms.push((mb, links, joints, pads, pad_objects));
    }

    let mut record = Record { samples: Vec::with_capacity((n_steps / 10) as usize + 1), t_grasped: t_lift };
    let wall = Instant::now();
    for k in 0..n_steps {
        let t = (k + 1) as f64 * dt;
        let w = t / 0.01;
        let i = (w.floor() as usize).min(n_way - 2);
        let f = (w - i as f64).clamp(0.0, 1.0);
        for (g, (_, _, joints, pads, _)) in arms.iter().enumerate() {
            for j in 0..6 {
                let (a, b) = (plans[g][i][j], plans[g][i + 1][j]);
                world.set_motor(joints[j], a + (b - a) * f, 0.2, (b - a) / 0.01, 1.0, ur10::EFFORT[j] * dt)?;
            }
            if k == (t_close / dt).round() as u64 {
                for &m in pads {
                    world.set_motor(m, 0.0, 0.0, cfg.gripper.closing_speed, 1.0, cfg.gripper.max_force * dt)?;
                }
            }
        }
        world.step(dt, 1)?;
        if k % 10 == 9 || k + 1 == n_steps {
            let X_WC = world.rigid_pose(body)?;
            let mut p_W_pad = [[Point3::origin(); 2]; 2];
            let mut pad_force = [[0.0; 2]; 2];
            for (g, (mb, links, _, _, objs)) in arms.iter().enumerate() {
                for j in 0..2 {
                    p_W_pad[g][j] = Point3::from(world.link_pose(mb, Some(links.gripper.pads[j]))?.translation.vector);
                    let c = world.contacts(body, objs[j])?;
                    pad_force[g][j] = c.iter().filter(|c| c.distance < 1e-3).map(|c| c.impulse).sum::<f64>() / dt;
                }
            }
            record.samples.push(Sample { t, lowest_z: chair.lowest_z(&X_WC), X_WC, p_W_pad, pad_force });
        }
    }
    let wall_seconds = wall.elapsed().as_secs_f64();
    let verdict = judge(&record, &cfg.verdict);
    Ok(LiftOutcome { verdict, record, steps: n_steps, sim_seconds: n_steps as f64 * dt, wall_seconds })
}
