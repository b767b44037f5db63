//! A serial arm read from a URDF file (urdf-rs): the joint chain from the root link
//! to a chosen tip link, its forward kinematics, and its collision solids.
//!
//! Links that hang off the chain through fixed joints (a gripper's palm and pads)
//! move rigidly with their chain ancestor and contribute their collision solids.
//! Off-chain movable joints are evaluated at zero (documented simplification: the
//! bundled gripper models its pads at the open position with fixed joints).

use nalgebra::{Isometry3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;
use std::path::Path;

#[derive(Debug, thiserror::Error)]
pub enum ChainError {
    #[error("URDF {source_name}: cannot parse: {message}")]
    Parse { source_name: String, message: String },
    #[error("URDF {0}: no link named {1:?}")]
    NoSuchLink(String, String),
    #[error("URDF {0}: not a tree with one root link (roots: {1:?})")]
    NotATree(String, Vec<String>),
    #[error("URDF {0}: joint {1:?} of type {2} is not supported in a serial chain")]
    UnsupportedJoint(String, String, String),
    #[error("URDF {0}: joint {1:?} has a zero-length axis")]
    ZeroAxis(String, String),
    #[error("URDF {0}: collision geometry of link {1:?} is {2}; only box, cylinder, sphere and capsule are supported")]
    UnsupportedGeometry(String, String, String),
    #[error("expected {expected} joint values, got {got}")]
    WrongDof { expected: usize, got: usize },
}

/// Motion of a chain joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointMotion {
    Fixed,
    Revolute { axis: Unit<Vector3<f64>> },
    Prismatic { axis: Unit<Vector3<f64>> },
}

/// One joint on the chain: `X_parent,child = origin * motion(q)`.
#[derive(Debug, Clone, PartialEq)]
pub struct ChainJoint {
    pub name: String,
    pub child_link: String,
    pub origin: Isometry3<f64>,
    pub motion: JointMotion,
    pub lower: f64,
    pub upper: f64,
    pub velocity: f64,
}

/// A simple collision solid (URDF convention: cylinder and capsule along local z).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Solid {
    Cuboid { half_extents: Vector3<f64> },
    Cylinder { radius: f64, half_height: f64 },
    Sphere { radius: f64 },
    Capsule { radius: f64, half_height: f64 },
}

/// A collision solid attached to chain link `chain_link` (0 = root) at `X_LS`.
#[derive(Debug, Clone, PartialEq)]
pub struct AttachedSolid {
    pub link: String,
    pub chain_link: usize,
    pub X_LS: Isometry3<f64>,
    pub solid: Solid,
}

/// The serial chain root → tip.
#[derive(Debug, Clone, PartialEq)]
pub struct SerialChain {
    pub robot_name: String,
    pub root_link: String,
    pub tip_link: String,
    pub joints: Vec<ChainJoint>,
    pub solids: Vec<AttachedSolid>,
}

fn pose_to_iso(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), nalgebra's from_euler_angles order.
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, pi, ya))
}

impl SerialChain {
    pub fn from_urdf_file(path: &Path, tip: &str) -> Result<SerialChain, ChainError> {
        let text = std::fs::read_to_string(path)
            .map_err(|e| ChainError::Parse { source_name: path.display().to_string(), message: e.to_string() })?;
        Self::from_urdf_str(&text, tip, &path.display().to_string())
    }

    /// Parse URDF text; `source_name` names the input in errors.
    pub fn from_urdf_str(text: &str, tip: &str, source_name: &str) -> Result<SerialChain, ChainError> {
        let robot = urdf_rs::read_from_string(text)
            .map_err(|e| ChainError::Parse { source_name: source_name.to_string(), message: e.to_string() })?;
        let src = source_name.to_string();
        let links: HashMap<&str, &urdf_rs::Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
        if !links.contains_key(tip) {
            return Err(ChainError::NoSuchLink(src, tip.to_string()));
        }
        let parent_joint: HashMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
        let roots: Vec<String> = robot.links.iter().filter(|l| !parent_joint.contains_key(l.name.as_str())).map(|l| l.name.clone()).collect();
        if roots.len() != 1 {
            return Err(ChainError::NotATree(src, roots));
        }
        // Walk tip → root.
        let mut path_joints = Vec::new();
        let mut cur = tip;
        let mut guard = 0;
        while let Some(j) = parent_joint.get(cur) {
            path_joints.push(*j);
            cur = j.parent.link.as_str();
            guard += 1;
            if guard > robot.joints.len() {
                return Err(ChainError::NotATree(src, roots));
            }
        }
        path_joints.reverse();
        let mut joints = Vec::new();
        for j in &path_joints {
            let axis = || {
                let a = Vector3::from(j.axis.xyz.0);
                Unit::try_new(a, 1e-12).ok_or_else(|| ChainError::ZeroAxis(src.clone(), j.name.clone()))
            };
            let (motion, lower, upper) = match j.joint_type {
                urdf_rs::JointType::Fixed => (JointMotion::Fixed, 0.0, 0.0),
                urdf_rs::JointType::Revolute => (JointMotion::Revolute { axis: axis()? }, j.limit.lower, j.limit.upper),
                urdf_rs::JointType::Continuous => (JointMotion::Revolute { axis: axis()? }, f64::NEG_INFINITY, f64::INFINITY),
                urdf_rs::JointType::Prismatic => (JointMotion::Prismatic { axis: axis()? }, j.limit.lower, j.limit.upper),
                ref other => return Err(ChainError::UnsupportedJoint(src, j.name.clone(), format!("{other:?}"))),
            };
            joints.push(ChainJoint {
                name: j.name.clone(),
                child_link: j.child.link.clone(),
                origin: pose_to_iso(&j.origin),
                motion,
                lower,
                upper,
                velocity: j.limit.velocity,
            });
        }
        let root_link = roots[0].clone();
        let mut chain_links: Vec<&str> = vec![root_link.as_str()];
        chain_links.extend(joints.iter().map(|j| j.child_link.as_str()));
        // Collision solids: chain links, plus links fixed (transitively) to them.
        let mut solids = Vec::new();
        for (ci, name) in chain_links.iter().enumerate() {
            let mut stack: Vec<(&str, Isometry3<f64>)> = vec![(name, Isometry3::identity())];
            while let Some((lname, X_CL)) = stack.pop() {
                let link = links[lname];
                for c in &link.collision {
                    let solid = match &c.geometry {
                        urdf_rs::Geometry::Box { size } => Solid::Cuboid { half_extents: Vector3::from(size.0) * 0.5 },
                        urdf_rs::Geometry::Cylinder { radius, length } => Solid::Cylinder { radius: *radius, half_height: length * 0.5 },
                        urdf_rs::Geometry::Sphere { radius } => Solid::Sphere { radius: *radius },
                        urdf_rs::Geometry::Capsule { radius, length } => Solid::Capsule { radius: *radius, half_height: length * 0.5 },
                        urdf_rs::Geometry::Mesh { filename, .. } => {
                            return Err(ChainError::UnsupportedGeometry(src, lname.to_string(), format!("mesh {filename}")))
                        }
                    };
                    solids.push(AttachedSolid { link: lname.to_string(), chain_link: ci, X_LS: X_CL * pose_to_iso(&c.origin), solid });
                }
                for j in robot.joints.iter().filter(|j| j.parent.link == lname) {
                    let on_chain = chain_links.contains(&j.child.link.as_str());
                    if !on_chain {
                        stack.push((j.child.link.as_str(), X_CL * pose_to_iso(&j.origin)));
                    }
                }
            }
        }
        Ok(SerialChain { robot_name: robot.name.clone(), root_link, tip_link: tip.to_string(), joints, solids })
    }

    /// Number of movable joints.
    pub fn dof(&self) -> usize {
        self.joints.iter().filter(|j| j.motion != JointMotion::Fixed).count()
    }

    pub fn movable_joints(&self) -> impl Iterator<Item = &ChainJoint> {
        self.joints.iter().filter(|j| j.motion != JointMotion::Fixed)
    }

    /// Poses of all chain links in the root frame (index 0 = root link).
    pub fn link_poses(&self, q: &[f64]) -> Result<Vec<Isometry3<f64>>, ChainError> {
        if q.len() != self.dof() {
            return Err(ChainError::WrongDof { expected: self.dof(), got: q.len() });
        }
        let mut out = Vec::with_capacity(self.joints.len() + 1);
        let mut x = Isometry3::identity();
        out.push(x);
        let mut k = 0;
        for j in &self.joints {
            x *= j.origin;
            match j.motion {
                JointMotion::Fixed => {}
                JointMotion::Revolute { axis } => {
                    x *= UnitQuaternion::from_axis_angle(&axis, q[k]);
                    k += 1;
                }
                JointMotion::Prismatic { axis } => {
                    x *= Translation3::from(axis.into_inner() * q[k]);
                    k += 1;
                }
            }
            out.push(x);
        }
        Ok(out)
    }

    /// `X_RT`: the tip link in the root link.
    pub fn fk(&self, q: &[f64]) -> Result<Isometry3<f64>, ChainError> {
        Ok(*self.link_poses(q)?.last().expect("root is always present"))
    }

    /// Pose of the named chain link in the root frame.
    pub fn link_pose(&self, q: &[f64], link: &str) -> Result<Option<Isometry3<f64>>, ChainError> {
        let poses = self.link_poses(q)?;
        if link == self.root_link {
            return Ok(Some(poses[0]));
        }
        Ok(self.joints.iter().position(|j| j.child_link == link).map(|i| poses[i + 1]))
    }

    /// Every collision solid's pose in the root frame, with its link name.
    pub fn solid_poses(&self, q: &[f64]) -> Result<Vec<(&AttachedSolid, Isometry3<f64>)>, ChainError> {
        let poses = self.link_poses(q)?;
        Ok(self.solids.iter().map(|s| (s, poses[s.chain_link] * s.X_LS)).collect())
    }
}

/// The bundled UR10 + Robotiq 2F-140 description.
pub const UR10_2F140_URDF: &str = include_str!("../../urdf/ur10_2f140.urdf");

/// The bundled UR10 chain from `base_link` to `tip` (`flange` or `tcp`).
pub fn ur10_chain(tip: &str) -> Result<SerialChain, ChainError> {
    SerialChain::from_urdf_str(UR10_2F140_URDF, tip, "urdf/ur10_2f140.urdf")
}

#[cfg(test)]
mod tests {
    use super::super::dh::{pose_error, UR10, UR5};
    use super::super::limits::UR10_LIMITS;
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn ur10_urdf_fk_equals_dh() {
        let chain = ur10_chain("flange").unwrap();
        assert_eq!(chain.dof(), 6);
        let tcp = ur10_chain("tcp").unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for _ in 0..500 {
            let q: [f64; 6] = std::array::from_fn(|i| rng.random_range(UR10_LIMITS.lower[i]..UR10_LIMITS.upper[i]));
            let (dp, da) = pose_error(&chain.fk(&q).unwrap(), &UR10.fk(&q));
            assert!(dp < 1e-12 && da < 1e-12, "{dp} {da}");
            // TCP = flange + 0.20 m along flange z, same orientation.
            let x_tcp = tcp.fk(&q).unwrap();
            let expect = UR10.fk(&q) * Isometry3::translation(0.0, 0.0, 0.20);
            let (dp, da) = pose_error(&x_tcp, &expect);
            assert!(dp < 1e-12 && da < 1e-12);
        }
        // Limits and velocities read from the file.
        let j: Vec<_> = chain.movable_joints().collect();
        assert!((j[2].upper - std::f64::consts::PI).abs() < 1e-12);
        assert!((j[0].velocity - UR10_LIMITS.velocity[0]).abs() < 1e-12);
        // Gripper solids come along with the flange link: palm + two pads.
        assert!(chain.solids.iter().any(|s| s.link == "left_pad"));
        assert!(chain.solids.iter().any(|s| s.link == "gripper_palm"));
    }

    #[test]
    fn open_pads_are_136_mm_apart_around_the_tcp() {
        let chain = ur10_chain("tcp").unwrap();
        let q = [0.1, -1.0, 1.0, 0.2, 0.3, 0.4];
        let x_tcp = chain.fk(&q).unwrap();
        let pads: Vec<_> = chain.solid_poses(&q).unwrap().into_iter().filter(|(s, _)| s.link.ends_with("_pad")).collect();
        assert_eq!(pads.len(), 2);
        let c0 = x_tcp.inverse() * nalgebra::Point3::from(pads[0].1.translation.vector);
        let c1 = x_tcp.inverse() * nalgebra::Point3::from(pads[1].1.translation.vector);
        // Pad centres on the TCP y axis (closing direction), inner faces 0.136 apart.
        assert!(c0.x.abs() < 1e-12 && c0.z.abs() < 1e-12 && c1.x.abs() < 1e-12 && c1.z.abs() < 1e-12);
        assert!(((c0.y - c1.y).abs() - (0.136 + 0.0075)).abs() < 1e-12);
    }

    #[test]
    fn a_different_arm_in_ros_style_loads_and_is_the_ur5_dh_chain() {
        let text = include_str!("../../urdf/ur5_ros_style.urdf");
        let chain = SerialChain::from_urdf_str(text, "ee_link", "ur5_ros_style.urdf").unwrap();
        assert_eq!(chain.dof(), 6);
        assert_eq!(chain.root_link, "world");
        assert_eq!(chain.solids.len(), 7);
        let j: Vec<_> = chain.movable_joints().collect();
        assert!(j[5].upper.is_infinite()); // continuous
        // Same kinematic chain as the UR5 DH model up to constant base and tool
        // transforms A, B: X_urdf(q) = A X_dh(q) B. Fix A, B at q0, check elsewhere.
        let q0 = [0.0; 6];
        let x0 = chain.fk(&q0).unwrap();
        let d0 = UR5.fk(&q0);
        // The ROS base_link is the DH base turned by π about z.
        let a = Isometry3::rotation(Vector3::z() * std::f64::consts::PI);
        let b = d0.inverse() * a.inverse() * x0;
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        for _ in 0..300 {
            let q: [f64; 6] = std::array::from_fn(|_| rng.random_range(-3.0..3.0));
            let (dp, da) = pose_error(&chain.fk(&q).unwrap(), &(a * UR5.fk(&q) * b));
            assert!(dp < 1e-9 && da < 1e-9, "{dp} {da}");
        }
        assert_eq!(chain.fk(&[0.0; 5]).unwrap_err().to_string(), "expected 6 joint values, got 5");
    }

    #[test]
    fn broken_descriptions_give_clear_errors() {
        let e = SerialChain::from_urdf_str("<robot name='x'><link name='a'/>", "a", "bad.urdf").unwrap_err();
        assert!(e.to_string().starts_with("URDF bad.urdf: cannot parse"), "{e}");
        let e = ur10_chain("no_such").unwrap_err();
        assert!(e.to_string().contains("no link named \"no_such\""));
        let two_roots = "<robot name='x'><link name='a'/><link name='b'/></robot>";
        assert!(matches!(SerialChain::from_urdf_str(two_roots, "a", "t").unwrap_err(), ChainError::NotATree(..)));
    }
}
