//! A serial arm read from a URDF file (urdf-rs) as the pieces of a Bullet
//! multibody: one body per movable joint, with joint origins, axes, limits,
//! efforts, inertials and collision solids taken from the file.
//!
//! Steps:
//! 1. [`parse_urdf`]: parse the text, find the one root link and walk the joint path
//!    root → `tip` (the flange).
//! 2. [`fold_fixed_joints`]: fixed joints on the path are folded into the preceding
//!    movable link, so body i's frame is the URDF frame of the child link of movable
//!    joint i and `X_PL` is the product of every origin since the previous movable
//!    link; `X_LT` is the tip in the last movable link.
//! 3. [`gather_body`]: each body takes the `<collision>` solids and `<inertial>`s of
//!    its own link and of every link hanging on it by fixed joints, except the
//!    tip's descendants (the gripper, which [`super::gripper`] models with moving
//!    pads) and subtrees behind off-path movable joints.
//!
//! A URDF without `<inertial>` elements (mass 0) leaves `inertial = None`: the
//! caller decides the masses (see [`solids_inertial`], which spreads a mass over the
//! collision solids by volume). Cylinders and boxes become Bullet shapes; spheres,
//! capsules and meshes are refused with an error naming the link.
#![allow(non_snake_case)]

use super::bullet::{Inertial, Shape};
use super::chair_body::principal_frame;
use nalgebra::{Isometry3, Matrix3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use std::collections::HashMap;

/// Errors reading an arm from a URDF.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum UrdfArmError {
    #[error("URDF {source_name}: cannot parse: {message}")]
    Parse { source_name: String, message: String },
    #[error("URDF {0}: no link named {1:?}")]
    NoSuchLink(String, String),
    #[error("URDF {0}: not a tree with one root link (roots: {1:?})")]
    NotATree(String, Vec<String>),
    #[error("URDF {0}: joint {1:?} of type {2} cannot be simulated as an arm joint")]
    UnsupportedJoint(String, String, String),
    #[error("URDF {0}: joint {1:?} has a zero-length axis")]
    ZeroAxis(String, String),
    #[error("URDF {0}: joint {1:?} has an invalid limit ({2})")]
    BadLimit(String, String, String),
    #[error("URDF {0}: link {1:?}: {2}")]
    BadLink(String, String, String),
    #[error("URDF {0}: collision geometry of link {1:?} is {2}; only box and cylinder are simulated")]
    UnsupportedGeometry(String, String, String),
}

/// Motion of an arm joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ArmJointKind {
    Revolute,
    Prismatic,
}

/// One movable link of the arm and the joint that moves it.
#[derive(Debug, Clone)]
pub struct ArmBody {
    pub joint_name: String,
    /// URDF name of the link (the child of the joint).
    pub link_name: String,
    pub kind: ArmJointKind,
    /// Joint frame (= link frame at q = 0) in the parent body's frame.
    pub X_PL: Isometry3<f64>,
    /// Joint axis in the link frame.
    pub axis: Unit<Vector3<f64>>,
    pub lower: f64,
    pub upper: f64,
    /// URDF `<limit effort>` (N m or N).
    pub effort: f64,
    /// URDF `<limit velocity>` (rad/s or m/s).
    pub velocity: f64,
    /// Merged `<inertial>` of the body's links; None when the URDF gives no mass.
    pub inertial: Option<Inertial>,
    /// Collision solids in the link frame.
    pub collision: Vec<(Shape, Isometry3<f64>)>,
}

/// The arm: a fixed base and its movable links in chain order.
#[derive(Debug, Clone)]
pub struct UrdfArm {
    pub robot_name: String,
    pub base_link: String,
    pub tip_link: String,
    pub base_inertial: Option<Inertial>,
    pub base_collision: Vec<(Shape, Isometry3<f64>)>,
    pub bodies: Vec<ArmBody>,
    /// Pose of the tip link in the last body's frame (the base's if no body).
    pub X_LT: Isometry3<f64>,
}

fn pose_to_iso(p: &urdf_rs::Pose) -> Isometry3<f64> {
    let [x, y, z] = p.xyz.0;
    let [r, pi, ya] = p.rpy.0;
    // URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll), which is nalgebra's from_euler_angles.
    Isometry3::from_parts(Translation3::new(x, y, z), UnitQuaternion::from_euler_angles(r, pi, ya))
}

/// Parse URDF text and build the arm from its root link to `tip`; `source_name`
/// names the input in errors.
pub fn parse_urdf(text: &str, tip: &str, source_name: &str) -> Result<UrdfArm, UrdfArmError> {
    let src = source_name.to_string();
    let robot = urdf_rs::read_from_string(text)
        .map_err(|e| UrdfArmError::Parse { source_name: src.clone(), message: e.to_string() })?;
    let links: HashMap<&str, &urdf_rs::Link> = robot.links.iter().map(|l| (l.name.as_str(), l)).collect();
    if !links.contains_key(tip) {
        return Err(UrdfArmError::NoSuchLink(src, tip.to_string()));
    }
    for j in &robot.joints {
        for l in [&j.parent.link, &j.child.link] {
            if !links.contains_key(l.as_str()) {
                return Err(UrdfArmError::NoSuchLink(src, l.clone()));
            }
        }
    }
    let parent_joint: HashMap<&str, &urdf_rs::Joint> = robot.joints.iter().map(|j| (j.child.link.as_str(), j)).collect();
    let roots: Vec<String> =
        robot.links.iter().filter(|l| !parent_joint.contains_key(l.name.as_str())).map(|l| l.name.clone()).collect();
    if roots.len() != 1 || parent_joint.len() != robot.joints.len() {
        return Err(UrdfArmError::NotATree(src, roots));
    }
    // path tip -> root
    let mut path: Vec<&urdf_rs::Joint> = Vec::new();
    let mut cur = tip;
    while let Some(j) = parent_joint.get(cur) {
        path.push(j);
        cur = j.parent.link.as_str();
        if path.len() > robot.joints.len() {
            return Err(UrdfArmError::NotATree(src, roots));
        }
    }
    path.reverse();
    let base_link = roots[0].clone();
    let folded = fold_fixed_joints(&path, &src)?;
    let ctx = Ctx { src: &src, links: &links, joints: &robot.joints, tip };
    let (base_inertial, base_collision) = gather_body(&ctx, &base_link)?;
    let mut bodies = Vec::with_capacity(folded.movable.len());
    for m in folded.movable {
        let (inertial, collision) = gather_body(&ctx, &m.joint.child.link)?;
        let l = &m.joint.limit;
        if !(l.effort.is_finite() && l.effort > 0.0) {
            return Err(UrdfArmError::BadLimit(src, m.joint.name.clone(), format!("effort {}", l.effort)));
        }
        if !(l.velocity.is_finite() && l.velocity > 0.0) {
            return Err(UrdfArmError::BadLimit(src, m.joint.name.clone(), format!("velocity {}", l.velocity)));
        }
        let (lower, upper) = if m.continuous { (f64::NEG_INFINITY, f64::INFINITY) } else { (l.lower, l.upper) };
        if !m.continuous && !(lower.is_finite() && upper.is_finite() && lower <= upper) {
            return Err(UrdfArmError::BadLimit(src, m.joint.name.clone(), format!("lower {lower}, upper {upper}")));
        }
        bodies.push(ArmBody {
            joint_name: m.joint.name.clone(),
            link_name: m.joint.child.link.clone(),
            kind: m.kind,
            X_PL: m.X_PL,
            axis: m.axis,
            lower,
            upper,
            effort: l.effort,
            velocity: l.velocity,
            inertial,
            collision,
        });
    }
    Ok(UrdfArm {
        robot_name: robot.name.clone(),
        base_link,
        tip_link: tip.to_string(),
        base_inertial,
        base_collision,
        bodies,
        X_LT: folded.X_LT,
    })
}

struct Movable<'a> {
    joint: &'a urdf_rs::Joint,
    kind: ArmJointKind,
    continuous: bool,
    X_PL: Isometry3<f64>,
    axis: Unit<Vector3<f64>>,
}

struct Folded<'a> {
    movable: Vec<Movable<'a>>,
    X_LT: Isometry3<f64>,
}

/// Step 2: movable joints of the path with the fixed origins before each folded in.
fn fold_fixed_joints<'a>(path: &[&'a urdf_rs::Joint], src: &str) -> Result<Folded<'a>, UrdfArmError> {
    let mut movable = Vec::new();
    let mut pending = Isometry3::identity();
    for j in path {
        let origin = pose_to_iso(&j.origin);
        let (kind, continuous) = match j.joint_type {
            urdf_rs::JointType::Fixed => {
                pending *= origin;
                continue;
            }
            urdf_rs::JointType::Revolute => (ArmJointKind::Revolute, false),
            urdf_rs::JointType::Continuous => (ArmJointKind::Revolute, true),
            urdf_rs::JointType::Prismatic => (ArmJointKind::Prismatic, false),
            ref other => return Err(UrdfArmError::UnsupportedJoint(src.to_string(), j.name.clone(), format!("{other:?}"))),
        };
        let axis = Unit::try_new(Vector3::from(j.axis.xyz.0), 1e-12)
            .ok_or_else(|| UrdfArmError::ZeroAxis(src.to_string(), j.name.clone()))?;
        movable.push(Movable { joint: j, kind, continuous, X_PL: pending * origin, axis });
        pending = Isometry3::identity();
    }
    Ok(Folded { movable, X_LT: pending })
}

struct Ctx<'a> {
    src: &'a str,
    links: &'a HashMap<&'a str, &'a urdf_rs::Link>,
    joints: &'a [urdf_rs::Joint],
    tip: &'a str,
}

/// Step 3: inertial and collision solids of the body rooted at `link`.
fn gather_body(ctx: &Ctx, link: &str) -> Result<(Option<Inertial>, Vec<(Shape, Isometry3<f64>)>), UrdfArmError> {
    let mut collision = Vec::new();
    let mut masses: Vec<(f64, Point3<f64>, Matrix3<f64>)> = Vec::new();
    let mut stack: Vec<(&str, Isometry3<f64>)> = vec![(link, Isometry3::identity())];
    while let Some((name, X_BL)) = stack.pop() {
        let l = ctx.links[name];
        for c in &l.collision {
            let shape = match &c.geometry {
                urdf_rs::Geometry::Box { size } => {
                    let h = Vector3::from(size.0) * 0.5;
                    if !(h.iter().all(|v| v.is_finite() && *v > 0.0)) {
                        return Err(UrdfArmError::BadLink(ctx.src.into(), name.into(), format!("box size {:?}", size.0)));
                    }
                    Shape::Box { half_extents: h }
                }
                urdf_rs::Geometry::Cylinder { radius, length } => {
                    if !(radius.is_finite() && *radius > 0.0 && length.is_finite() && *length > 0.0) {
                        return Err(UrdfArmError::BadLink(
                            ctx.src.into(),
                            name.into(),
                            format!("cylinder radius {radius} length {length}"),
                        ));
                    }
                    Shape::CylinderZ { radius: *radius, half_height: length * 0.5 }
                }
                other => {
                    let what = match other {
                        urdf_rs::Geometry::Sphere { .. } => "a sphere".to_string(),
                        urdf_rs::Geometry::Capsule { .. } => "a capsule".to_string(),
                        urdf_rs::Geometry::Mesh { filename, .. } => format!("mesh {filename}"),
                        _ => "unknown".to_string(),
                    };
                    return Err(UrdfArmError::UnsupportedGeometry(ctx.src.into(), name.into(), what));
                }
            };
            collision.push((shape, X_BL * pose_to_iso(&c.origin)));
        }
        let inr = &l.inertial;
        if inr.mass.value != 0.0 {
            let m = inr.mass.value;
            if !(m.is_finite() && m > 0.0) {
                return Err(UrdfArmError::BadLink(ctx.src.into(), name.into(), format!("mass {m}")));
            }
            let i = &inr.inertia;
            let I = Matrix3::new(i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz);
            if !I.iter().all(|v| v.is_finite()) {
                return Err(UrdfArmError::BadLink(ctx.src.into(), name.into(), "non-finite inertia".into()));
            }
            let X = X_BL * pose_to_iso(&inr.origin);
            let R = X.rotation.to_rotation_matrix();
            masses.push((m, Point3::from(X.translation.vector), R.matrix() * I * R.matrix().transpose()));
        }
        if name == ctx.tip {
            continue; // the tip's descendants (the gripper) are modelled elsewhere
        }
        for j in ctx.joints.iter().filter(|j| j.parent.link == name) {
            if matches!(j.joint_type, urdf_rs::JointType::Fixed) {
                stack.push((j.child.link.as_str(), X_BL * pose_to_iso(&j.origin)));
            }
        }
    }
    Ok((combine_inertials(&masses), collision))
}

/// Masses with centres and inertia tensors (about their centres, body axes)
/// combined into one principal-axes inertial; None when there is no mass.
fn combine_inertials(parts: &[(f64, Point3<f64>, Matrix3<f64>)]) -> Option<Inertial> {
    let mass: f64 = parts.iter().map(|p| p.0).sum();
    if parts.is_empty() || mass <= 0.0 {
        return None;
    }
    let com = Point3::from(parts.iter().fold(Vector3::zeros(), |a, p| a + p.1.coords * p.0) / mass);
    let mut I = Matrix3::zeros();
    for (m, c, Ic) in parts {
        let d = c - com;
        I += Ic + (Matrix3::identity() * d.norm_squared() - d * d.transpose()) * *m;
    }
    let (X_LI, inertia_diag) = principal_frame(com, &I);
    Some(Inertial { mass, X_LI, inertia_diag })
}

/// `mass` spread uniformly (by volume) over box and cylinder solids: centre of
/// mass, principal frame and inertia. With no solids, a point-like mass at the
/// link origin ([`Inertial::small`]).
pub fn solids_inertial(mass: f64, solids: &[(Shape, Isometry3<f64>)]) -> Inertial {
    let vols: Vec<(f64, Vector3<f64>)> = solids
        .iter()
        .filter_map(|(s, _)| match s {
            Shape::Box { half_extents: h } => {
                let v = 8.0 * h.x * h.y * h.z;
                let (x, y, z) = (2.0 * h.x, 2.0 * h.y, 2.0 * h.z);
                Some((v, Vector3::new(y * y + z * z, x * x + z * z, x * x + y * y) / 12.0))
            }
            Shape::CylinderZ { radius: r, half_height: hh } => {
                let len = 2.0 * hh;
                let v = std::f64::consts::PI * r * r * len;
                let t = (3.0 * r * r + len * len) / 12.0;
                Some((v, Vector3::new(t, t, r * r / 2.0)))
            }
            Shape::ConvexHull { .. } => None,
        })
        .collect();
    let total: f64 = vols.iter().map(|v| v.0).sum();
    if !(total > 0.0) || vols.len() != solids.len() {
        return Inertial::small(mass);
    }
    let parts: Vec<(f64, Point3<f64>, Matrix3<f64>)> = solids
        .iter()
        .zip(&vols)
        .map(|((_, X), (v, unit))| {
            let m = mass * v / total;
            let R = X.rotation.to_rotation_matrix();
            let I = R.matrix() * Matrix3::from_diagonal(&(unit * m)) * R.matrix().transpose();
            (m, Point3::from(X.translation.vector), I)
        })
        .collect();
    combine_inertials(&parts).unwrap_or_else(|| Inertial::small(mass))
}

#[cfg(test)]
mod tests {
    use super::*;

    const TWO_LINK: &str = r#"<robot name="two">
      <link name="base"><collision><origin xyz="0 0 0.05"/><geometry><box size="0.2 0.2 0.1"/></geometry></collision></link>
      <link name="a">
        <inertial><origin xyz="0.1 0 0"/><mass value="2"/><inertia ixx="0.01" ixy="0" ixz="0" iyy="0.02" iyz="0" izz="0.03"/></inertial>
        <collision><origin xyz="0.1 0 0" rpy="0 1.5707963267948966 0"/><geometry><cylinder radius="0.02" length="0.2"/></geometry></collision>
      </link>
      <link name="a_cap"><inertial><mass value="1"/><inertia ixx="0.001" ixy="0" ixz="0" iyy="0.001" iyz="0" izz="0.001"/></inertial></link>
      <link name="b"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
      <link name="tip"/>
      <link name="tool"><collision><geometry><box size="0.1 0.1 0.1"/></geometry></collision></link>
      <joint name="j1" type="revolute"><parent link="base"/><child link="a"/><origin xyz="0 0 0.1"/><axis xyz="0 0 1"/>
        <limit lower="-3" upper="3" effort="40" velocity="2"/></joint>
      <joint name="cap" type="fixed"><parent link="a"/><child link="a_cap"/><origin xyz="0.2 0 0"/></joint>
      <joint name="j2" type="prismatic"><parent link="a_cap"/><child link="b"/><origin xyz="0.05 0 0" rpy="1.5707963267948966 0 0"/><axis xyz="1 0 0"/>
        <limit lower="0" upper="0.1" effort="100" velocity="0.5"/></joint>
      <joint name="t" type="fixed"><parent link="b"/><child link="tip"/><origin xyz="0 0 0.3"/></joint>
      <joint name="tool_j" type="fixed"><parent link="tip"/><child link="tool"/><origin xyz="0 0 0.1"/></joint>
    </robot>"#;

    #[test]
    fn fixed_joints_fold_into_the_movable_link_before_them() {
        let arm = parse_urdf(TWO_LINK, "tip", "two.urdf").unwrap();
        assert_eq!(arm.bodies.len(), 2);
        let (a, b) = (&arm.bodies[0], &arm.bodies[1]);
        assert_eq!((a.kind, b.kind), (ArmJointKind::Revolute, ArmJointKind::Prismatic));
        assert!((a.X_PL.translation.vector - Vector3::new(0.0, 0.0, 0.1)).norm() < 1e-15);
        // j2's origin follows the folded fixed joint "cap": (0.2 + 0.05, 0, 0)
        assert!((b.X_PL.translation.vector - Vector3::new(0.25, 0.0, 0.0)).norm() < 1e-15);
        assert!((b.X_PL.rotation.angle() - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        assert!((arm.X_LT.translation.vector - Vector3::new(0.0, 0.0, 0.3)).norm() < 1e-15);
        assert_eq!((a.effort, b.effort, b.lower, b.upper), (40.0, 100.0, 0.0, 0.1));
        // "a" merges its own 2 kg at x 0.1 with the cap's 1 kg at x 0.2
        let ia = a.inertial.as_ref().unwrap();
        assert!((ia.mass - 3.0).abs() < 1e-12);
        assert!((ia.X_LI.translation.vector - Vector3::new(0.4 / 3.0, 0.0, 0.0)).norm() < 1e-12);
        // parallel axis: about z, 0.03 + 0.001 + 2 (1/30)^2 + 1 (2/30)^2
        let izz = 0.031 + 2.0 / 900.0 + 4.0 / 900.0;
        let I_z = ia.inertia_diag.iter().copied().fold(0.0, f64::max);
        assert!((I_z - izz).abs() < 1e-12, "{:?} vs {izz}", ia.inertia_diag);
        // b has no inertial, and the tool behind the tip is not part of it
        assert!(b.inertial.is_none());
        assert_eq!(b.collision.len(), 1);
        assert_eq!(arm.base_collision.len(), 1);
    }

    #[test]
    fn solids_inertial_of_a_cylinder_is_the_textbook_one() {
        let solids = vec![(Shape::CylinderZ { radius: 0.05, half_height: 0.2 }, Isometry3::translation(0.0, 0.0, 0.2))];
        let i = solids_inertial(3.0, &solids);
        assert!((i.X_LI.translation.vector - Vector3::new(0.0, 0.0, 0.2)).norm() < 1e-12);
        let mut d: Vec<f64> = i.inertia_diag.iter().copied().collect();
        d.sort_by(f64::total_cmp);
        let (axial, trans) = (3.0 * 0.05f64.powi(2) / 2.0, 3.0 * (3.0 * 0.05f64.powi(2) + 0.16) / 12.0);
        assert!((d[0] - axial).abs() < 1e-12 && (d[1] - trans).abs() < 1e-12 && (d[2] - trans).abs() < 1e-12, "{d:?}");
        // two equal boxes side by side: half the mass each, centre between them
        let b = Shape::Box { half_extents: Vector3::new(0.1, 0.1, 0.1) };
        let two = solids_inertial(2.0, &[(b.clone(), Isometry3::translation(-0.5, 0.0, 0.0)), (b, Isometry3::translation(0.5, 0.0, 0.0))]);
        assert!(two.X_LI.translation.vector.norm() < 1e-12);
        let max = two.inertia_diag.iter().copied().fold(0.0, f64::max);
        assert!((max - (2.0 * 0.08 / 12.0 + 2.0 * 0.25)).abs() < 1e-12, "{:?}", two.inertia_diag);
    }

    #[test]
    fn broken_urdfs_are_errors_naming_the_problem() {
        let e = parse_urdf("<robot name='x'><link name='a'/>", "a", "bad.urdf").unwrap_err();
        assert!(e.to_string().starts_with("URDF bad.urdf: cannot parse"), "{e}");
        let e = parse_urdf(TWO_LINK, "nowhere", "two.urdf").unwrap_err();
        assert_eq!(e, UrdfArmError::NoSuchLink("two.urdf".into(), "nowhere".into()));
        let no_effort = TWO_LINK.replace("effort=\"40\"", "effort=\"0\"");
        assert!(matches!(parse_urdf(&no_effort, "tip", "t").unwrap_err(), UrdfArmError::BadLimit(..)));
        let mesh = TWO_LINK.replace("<box size=\"0.1 0.1 0.1\"/></geometry></collision></link>\n      <link name=\"tip\"/>", "<mesh filename=\"b.stl\"/></geometry></collision></link>\n      <link name=\"tip\"/>");
        let e = parse_urdf(&mesh, "tip", "t").unwrap_err();
        assert!(matches!(e, UrdfArmError::UnsupportedGeometry(_, ref l, _) if l == "b"), "{e}");
        let zero_axis = TWO_LINK.replace("<axis xyz=\"1 0 0\"/>", "<axis xyz=\"0 0 0\"/>");
        assert!(matches!(parse_urdf(&zero_axis, "tip", "t").unwrap_err(), UrdfArmError::ZeroAxis(..)));
    }
}
