//! Safe, RAII wrapper over the C shim: one [`World`] owns every Bullet object.
//!
//! Handles ([`ShapeId`], [`ObjectId`], [`MultiBodyId`], [`MotorId`]) carry the serial
//! number of the world that made them, so a handle from another world is rejected
//! here, and the shim range-checks every index again: no call can touch freed or
//! foreign memory. Arguments are checked for finiteness before they cross.
//!
//! Multibodies are described URDF-style ([`MultiBodySpec`]: links with a parent, a
//! joint origin, an axis, an inertial frame and collision pieces) and converted to
//! Featherstone's centre-of-mass parametrisation the way Bullet's own URDF importer
//! does (`URDF2Bullet.cpp`): offsetInA = I_P⁻¹·X_PC, offsetInB = I_C⁻¹.
#![allow(non_snake_case)]

use super::ffi;
use nalgebra::{Isometry3, Point3, Translation3, Unit, UnitQuaternion, Vector3};
use std::os::raw::c_int;
use std::sync::atomic::{AtomicU64, Ordering};

/// Errors of the physics layer.
#[derive(Debug, thiserror::Error, Clone, PartialEq)]
pub enum PhysicsError {
    #[error("Bullet was built with {0}-byte btScalar, the shim needs double precision (8)")]
    WrongPrecision(i32),
    #[error("could not create a Bullet world (out of memory)")]
    WorldCreation,
    #[error("{0}: handle belongs to another world")]
    ForeignHandle(&'static str),
    #[error("{call}: invalid argument: {detail}")]
    BadArgument { call: &'static str, detail: String },
    #[error("{call}: the shim returned error {code} ({})", code_name(*.code))]
    Shim { call: &'static str, code: i32 },
}

fn code_name(code: i32) -> &'static str {
    match code {
        ffi::CL_ERR_BAD_WORLD => "bad world",
        ffi::CL_ERR_BAD_HANDLE => "bad handle",
        ffi::CL_ERR_BAD_ARGUMENT => "bad argument",
        ffi::CL_ERR_STATE => "wrong state",
        ffi::CL_ERR_ALLOC => "out of memory",
        _ => "unknown",
    }
}

fn check(call: &'static str, rc: c_int) -> Result<c_int, PhysicsError> {
    if rc < 0 {
        Err(PhysicsError::Shim { call, code: rc })
    } else {
        Ok(rc)
    }
}

fn bad(call: &'static str, detail: impl Into<String>) -> PhysicsError {
    PhysicsError::BadArgument { call, detail: detail.into() }
}

fn finite_iso(X: &Isometry3<f64>) -> bool {
    X.translation.vector.iter().all(|v| v.is_finite()) && X.rotation.coords.iter().all(|v| v.is_finite())
}

fn pose7(X: &Isometry3<f64>) -> [f64; 7] {
    let t = X.translation.vector;
    let q = X.rotation.coords; // (i, j, k, w)
    [t.x, t.y, t.z, q.x, q.y, q.z, q.w]
}

fn iso_from7(p: &[f64; 7]) -> Isometry3<f64> {
    let q = UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(p[6], p[3], p[4], p[5]));
    Isometry3::from_parts(Translation3::new(p[0], p[1], p[2]), q)
}

static NEXT_WORLD: AtomicU64 = AtomicU64::new(1);

/// A collision shape owned by a world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct ShapeId {
    world: u64,
    id: c_int,
}

/// A collision object: a rigid body or one link collider of a multibody.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ObjectId {
    world: u64,
    id: c_int,
}

/// A multibody (articulated body) of a world.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MultiBodyId {
    world: u64,
    id: c_int,
    n_links: c_int,
}

/// A joint motor (velocity/position target with an impulse limit).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub struct MotorId {
    world: u64,
    id: c_int,
}

/// A convex piece of a collider.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    Box { half_extents: Vector3<f64> },
    /// Axis along the piece's z.
    CylinderZ { radius: f64, half_height: f64 },
    /// Convex hull of the points (at least 4, not all coplanar).
    ConvexHull { points: Vec<Point3<f64>> },
}

/// Mass, centre of mass and principal inertia of a body or link.
#[derive(Debug, Clone, PartialEq)]
pub struct Inertial {
    pub mass: f64,
    /// Principal-axes frame at the centre of mass, in the body/link frame.
    pub X_LI: Isometry3<f64>,
    /// Diagonal inertia about the axes of `X_LI` (kg m²).
    pub inertia_diag: Vector3<f64>,
}

impl Inertial {
    /// A point-like mass at the link origin with a small isotropic inertia.
    pub fn small(mass: f64) -> Self {
        let i = (mass * 0.02 * 0.02).max(1e-6);
        Inertial { mass, X_LI: Isometry3::identity(), inertia_diag: Vector3::new(i, i, i) }
    }
}

/// Kind of the joint connecting a link to its parent.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum JointKind {
    Fixed,
    /// Rotation about the axis (in the link frame), right-handed, radians.
    Revolute { axis: Unit<Vector3<f64>> },
    /// Translation along the axis (in the link frame), metres.
    Prismatic { axis: Unit<Vector3<f64>> },
}

/// One link of a multibody, URDF style.
#[derive(Debug, Clone)]
pub struct LinkSpec {
    pub name: String,
    /// Parent link index (`None` = the base). Parents come before children.
    pub parent: Option<usize>,
    /// Pose of this link's frame in the parent link frame at joint position 0.
    pub X_PL: Isometry3<f64>,
    pub joint: JointKind,
    pub inertial: Inertial,
    /// Convex pieces with their poses in the link frame (may be empty).
    pub collision: Vec<(Shape, Isometry3<f64>)>,
}

/// A multibody description.
#[derive(Debug, Clone)]
pub struct MultiBodySpec {
    /// Pose of the base link frame in W.
    pub X_WB: Isometry3<f64>,
    pub fixed_base: bool,
    pub base_inertial: Inertial,
    pub base_collision: Vec<(Shape, Isometry3<f64>)>,
    pub links: Vec<LinkSpec>,
}

/// What a built multibody remembers to translate COM frames back to link frames.
#[derive(Debug, Clone)]
pub struct MultiBody {
    pub id: MultiBodyId,
    pub names: Vec<String>,
    /// Collider object of the base and of each link (None without collision).
    pub base_object: Option<ObjectId>,
    pub link_objects: Vec<Option<ObjectId>>,
    base_X_LI: Isometry3<f64>,
    link_X_LI: Vec<Isometry3<f64>>,
}

impl MultiBody {
    pub fn n_links(&self) -> usize {
        self.link_X_LI.len()
    }
    pub fn link_index(&self, name: &str) -> Option<usize> {
        self.names.iter().position(|n| n == name)
    }
}

/// One contact point between two objects.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Contact {
    /// Point on the first object of the query, in W.
    pub p_WA: Point3<f64>,
    /// Point on the second object, in W.
    pub p_WB: Point3<f64>,
    /// Unit normal from the second object toward the first, in W.
    pub n_W: Vector3<f64>,
    /// Normal impulse applied during the last step (N s).
    pub impulse: f64,
    /// Signed distance (m), negative when overlapping.
    pub distance: f64,
}

/// A Bullet multibody dynamics world. Owns every shape, body and constraint;
/// dropping it frees them all.
pub struct World {
    ptr: std::ptr::NonNull<ffi::ClWorld>,
    serial: u64,
    contact_buf: Vec<f64>,
    margin: f64,
}

impl Drop for World {
    fn drop(&mut self) {
        // SAFETY: ptr came from cl_world_new and is freed exactly once here.
        unsafe { ffi::cl_world_free(self.ptr.as_ptr()) }
    }
}

impl World {
    /// A world with gravity (0, 0, -9.81), 50 solver iterations, collision margin 1 mm.
    pub fn new() -> Result<World, PhysicsError> {
        // SAFETY: no arguments; returns the compiled sizeof(btScalar).
        let size = unsafe { ffi::cl_scalar_size() };
        if size != 8 {
            return Err(PhysicsError::WrongPrecision(size));
        }
        // SAFETY: returns null on failure, checked below.
        let raw = unsafe { ffi::cl_world_new() };
        let ptr = std::ptr::NonNull::new(raw).ok_or(PhysicsError::WorldCreation)?;
        Ok(World { ptr, serial: NEXT_WORLD.fetch_add(1, Ordering::Relaxed), contact_buf: Vec::new(), margin: 0.001 })
    }

    fn w(&self) -> *mut ffi::ClWorld {
        self.ptr.as_ptr()
    }

    fn own(&self, serial: u64, what: &'static str) -> Result<(), PhysicsError> {
        if serial == self.serial {
            Ok(())
        } else {
            Err(PhysicsError::ForeignHandle(what))
        }
    }

    /// Collision margin used for new shapes (m). Boxes and cylinders keep their
    /// extents; convex hulls are shrunk by it so the surface stays where given.
    pub fn set_margin(&mut self, margin: f64) -> Result<(), PhysicsError> {
        if !(margin.is_finite() && margin >= 0.0 && margin < 0.05) {
            return Err(bad("set_margin", format!("margin {margin} outside [0, 0.05)")));
        }
        self.margin = margin;
        Ok(())
    }

    pub fn set_gravity(&mut self, g: Vector3<f64>) -> Result<(), PhysicsError> {
        // SAFETY: valid world pointer; scalars by value.
        check("set_gravity", unsafe { ffi::cl_world_set_gravity(self.w(), g.x, g.y, g.z) })?;
        Ok(())
    }

    pub fn set_solver_iterations(&mut self, n: u32) -> Result<(), PhysicsError> {
        let n = c_int::try_from(n).map_err(|_| bad("set_solver_iterations", "too many"))?;
        // SAFETY: valid world pointer.
        check("set_solver_iterations", unsafe { ffi::cl_world_set_solver_iterations(self.w(), n) })?;
        Ok(())
    }

    /// Advance `n` fixed steps of `dt` seconds.
    pub fn step(&mut self, dt: f64, n: u32) -> Result<(), PhysicsError> {
        let n = c_int::try_from(n).map_err(|_| bad("step", "too many steps"))?;
        // SAFETY: valid world pointer; the shim validates dt.
        check("step", unsafe { ffi::cl_world_step(self.w(), dt, n) })?;
        Ok(())
    }

    /// A convex shape.
    pub fn add_shape(&mut self, shape: &Shape) -> Result<ShapeId, PhysicsError> {
        let m = self.margin;
        // SAFETY (all branches): valid world pointer; the hull buffer outlives the call
        // and holds 3 * n doubles.
        let id = match shape {
            Shape::Box { half_extents: h } => {
                check("shape box", unsafe { ffi::cl_shape_box(self.w(), h.x, h.y, h.z, m.min(h.min() * 0.5)) })?
            }
            Shape::CylinderZ { radius, half_height } => check("shape cylinder", unsafe {
                ffi::cl_shape_cylinder_z(self.w(), *radius, *half_height, m.min(radius.min(*half_height) * 0.5))
            })?,
            Shape::ConvexHull { points } => {
                if points.len() < 4 {
                    return Err(bad("shape convex hull", format!("{} points, need at least 4", points.len())));
                }
                let c = points.iter().fold(Vector3::zeros(), |a, p| a + p.coords) / points.len() as f64;
                let mut xyz = Vec::with_capacity(points.len() * 3);
                for p in points {
                    // shrink toward the centroid by the margin so the rounded hull matches
                    let d = p.coords - c;
                    let n = d.norm();
                    let q = if n > 2.0 * m { p.coords - d / n * m } else { p.coords };
                    xyz.extend_from_slice(&[q.x, q.y, q.z]);
                }
                let n = c_int::try_from(points.len()).map_err(|_| bad("shape convex hull", "too many points"))?;
                check("shape convex hull", unsafe { ffi::cl_shape_convex_hull(self.w(), xyz.as_ptr(), n, m) })?
            }
        };
        Ok(ShapeId { world: self.serial, id })
    }

    /// The static plane n·x = offset.
    pub fn add_plane_shape(&mut self, n: Vector3<f64>, offset: f64) -> Result<ShapeId, PhysicsError> {
        // SAFETY: valid world pointer.
        let id = check("shape plane", unsafe { ffi::cl_shape_plane(self.w(), n.x, n.y, n.z, offset) })?;
        Ok(ShapeId { world: self.serial, id })
    }

    /// A compound of convex pieces, each with its pose in the compound frame.
    pub fn add_compound(&mut self, pieces: &[(Shape, Isometry3<f64>)]) -> Result<ShapeId, PhysicsError> {
        if pieces.is_empty() {
            return Err(bad("compound", "no pieces"));
        }
        let mut ids = Vec::with_capacity(pieces.len());
        let mut poses = Vec::with_capacity(pieces.len() * 7);
        for (shape, X) in pieces {
            if !finite_iso(X) {
                return Err(bad("compound", "non-finite piece pose"));
            }
            ids.push(self.add_shape(shape)?.id);
            poses.extend_from_slice(&pose7(X));
        }
        let n = c_int::try_from(ids.len()).map_err(|_| bad("compound", "too many pieces"))?;
        // SAFETY: ids holds n ints and poses 7 n doubles, alive for the call.
        let id = check("compound", unsafe { ffi::cl_shape_compound(self.w(), ids.as_ptr(), poses.as_ptr(), n) })?;
        Ok(ShapeId { world: self.serial, id })
    }

    /// A rigid body whose frame is its principal COM frame, at pose `X_WI`.
    /// `mass == 0` makes it static.
    pub fn add_rigid_body(
        &mut self,
        shape: ShapeId,
        mass: f64,
        inertia_diag: Vector3<f64>,
        X_WI: &Isometry3<f64>,
    ) -> Result<ObjectId, PhysicsError> {
        self.own(shape.world, "rigid body shape")?;
        if !finite_iso(X_WI) {
            return Err(bad("rigid body", "non-finite pose"));
        }
        let inertia = [inertia_diag.x, inertia_diag.y, inertia_diag.z];
        let p = pose7(X_WI);
        // SAFETY: arrays of 3 and 7 doubles alive for the call.
        let id = check("rigid body", unsafe { ffi::cl_rigid_new(self.w(), shape.id, mass, inertia.as_ptr(), p.as_ptr()) })?;
        Ok(ObjectId { world: self.serial, id })
    }

    /// Pose of a rigid body's COM frame in W.
    pub fn rigid_pose(&self, body: ObjectId) -> Result<Isometry3<f64>, PhysicsError> {
        self.own(body.world, "rigid pose")?;
        let mut p = [0.0; 7];
        // SAFETY: p holds 7 doubles.
        check("rigid pose", unsafe { ffi::cl_rigid_pose(self.w(), body.id, p.as_mut_ptr()) })?;
        Ok(iso_from7(&p))
    }

    /// Linear and angular velocity of a rigid body in W.
    pub fn rigid_velocity(&self, body: ObjectId) -> Result<(Vector3<f64>, Vector3<f64>), PhysicsError> {
        self.own(body.world, "rigid velocity")?;
        let mut v = [0.0; 3];
        let mut w = [0.0; 3];
        // SAFETY: two arrays of 3 doubles.
        check("rigid velocity", unsafe { ffi::cl_rigid_velocity(self.w(), body.id, v.as_mut_ptr(), w.as_mut_ptr()) })?;
        Ok((Vector3::from(v), Vector3::from(w)))
    }

    pub fn set_friction(&mut self, object: ObjectId, mu: f64) -> Result<(), PhysicsError> {
        self.own(object.world, "set friction")?;
        // SAFETY: valid world pointer; index checked by the shim.
        check("set friction", unsafe { ffi::cl_object_set_friction(self.w(), object.id, mu) })?;
        Ok(())
    }

    /// Torsional friction about the contact normal (Bullet's spinning friction):
    /// per contact point a torque limit of `torsion_length` × its normal force.
    /// Bullet multiplies the values of the two objects of a pair.
    pub fn set_spinning_friction(&mut self, object: ObjectId, torsion_length: f64) -> Result<(), PhysicsError> {
        self.own(object.world, "set spinning friction")?;
        // SAFETY: valid world pointer; index checked by the shim.
        check("set spinning friction", unsafe { ffi::cl_object_set_spinning_friction(self.w(), object.id, torsion_length) })?;
        Ok(())
    }

    /// Build a multibody from its URDF-style description.
    pub fn add_multibody(&mut self, spec: &MultiBodySpec) -> Result<MultiBody, PhysicsError> {
        const CALL: &str = "multibody";
        let n = spec.links.len();
        let n_links = c_int::try_from(n).map_err(|_| bad(CALL, "too many links"))?;
        if !finite_iso(&spec.X_WB) {
            return Err(bad(CALL, "non-finite base pose"));
        }
        for (i, l) in spec.links.iter().enumerate() {
            if let Some(p) = l.parent {
                if p >= i {
                    return Err(bad(CALL, format!("link {} '{}' has parent {p} not before it", i, l.name)));
                }
            }
            if !finite_iso(&l.X_PL) || !finite_iso(&l.inertial.X_LI) {
                return Err(bad(CALL, format!("link '{}' has a non-finite pose", l.name)));
            }
        }
        let bi = &spec.base_inertial;
        let base_pose = pose7(&(spec.X_WB * bi.X_LI));
        let base_inertia = [bi.inertia_diag.x, bi.inertia_diag.y, bi.inertia_diag.z];
        // SAFETY: arrays alive for the call.
        let mb = check(CALL, unsafe {
            ffi::cl_mb_new(self.w(), n_links, bi.mass, base_inertia.as_ptr(), spec.fixed_base as c_int, base_pose.as_ptr())
        })?;
        let inertial_of = |i: Option<usize>| match i {
            None => &spec.base_inertial,
            Some(i) => &spec.links[i].inertial,
        };
        for (i, l) in spec.links.iter().enumerate() {
            let I_P = inertial_of(l.parent).X_LI;
            let I_C = l.inertial.X_LI;
            let offset_in_a = I_P.inverse() * l.X_PL;
            let offset_in_b = I_C.inverse();
            let rot = offset_in_b.rotation * offset_in_a.inverse().rotation;
            let (kind, axis) = match l.joint {
                JointKind::Fixed => (ffi::CL_JOINT_FIXED, Vector3::z()),
                JointKind::Revolute { axis } => (ffi::CL_JOINT_REVOLUTE, offset_in_b.rotation * axis.into_inner()),
                JointKind::Prismatic { axis } => (ffi::CL_JOINT_PRISMATIC, offset_in_b.rotation * axis.into_inner()),
            };
            let inertia = [l.inertial.inertia_diag.x, l.inertial.inertia_diag.y, l.inertial.inertia_diag.z];
            let q = rot.coords;
            let rot4 = [q.x, q.y, q.z, q.w];
            let axis3 = [axis.x, axis.y, axis.z];
            let pc = offset_in_a.translation.vector;
            let pc3 = [pc.x, pc.y, pc.z];
            let tc = -offset_in_b.translation.vector;
            let tc3 = [tc.x, tc.y, tc.z];
            let parent = l.parent.map(|p| p as c_int).unwrap_or(-1);
            // SAFETY: all arrays alive for the call and of the sizes the shim reads.
            check(CALL, unsafe {
                ffi::cl_mb_setup_link(
                    self.w(),
                    mb,
                    i as c_int,
                    kind,
                    l.inertial.mass,
                    inertia.as_ptr(),
                    parent,
                    rot4.as_ptr(),
                    axis3.as_ptr(),
                    pc3.as_ptr(),
                    tc3.as_ptr(),
                )
            })
            .map_err(|e| match e {
                PhysicsError::Shim { code, .. } if code == ffi::CL_ERR_BAD_ARGUMENT => {
                    bad(CALL, format!("link '{}': mass, inertia or axis invalid", l.name))
                }
                e => e,
            })?;
        }
        let add_collider = |world: &mut World, link: c_int, X_LI: &Isometry3<f64>, pieces: &[(Shape, Isometry3<f64>)]| {
            if pieces.is_empty() {
                return Ok(None);
            }
            let local: Vec<(Shape, Isometry3<f64>)> = pieces.iter().map(|(s, X_LS)| (s.clone(), X_LI.inverse() * X_LS)).collect();
            let shape = world.add_compound(&local)?;
            // SAFETY: valid world pointer; indices checked by the shim.
            let id = check(CALL, unsafe { ffi::cl_mb_add_collider(world.w(), mb, link, shape.id) })?;
            Ok::<_, PhysicsError>(Some(ObjectId { world: world.serial, id }))
        };
        let base_object = add_collider(self, -1, &spec.base_inertial.X_LI, &spec.base_collision)?;
        let mut link_objects = Vec::with_capacity(n);
        for (i, l) in spec.links.iter().enumerate() {
            link_objects.push(add_collider(self, i as c_int, &l.inertial.X_LI, &l.collision)?);
        }
        // SAFETY: valid world pointer and multibody index from cl_mb_new.
        check(CALL, unsafe { ffi::cl_mb_finalize(self.w(), mb) })?;
        Ok(MultiBody {
            id: MultiBodyId { world: self.serial, id: mb, n_links },
            names: spec.links.iter().map(|l| l.name.clone()).collect(),
            base_object,
            link_objects,
            base_X_LI: spec.base_inertial.X_LI,
            link_X_LI: spec.links.iter().map(|l| l.inertial.X_LI).collect(),
        })
    }

    fn link_arg(&self, mb: MultiBodyId, link: usize, call: &'static str) -> Result<c_int, PhysicsError> {
        self.own(mb.world, call)?;
        let l = c_int::try_from(link).map_err(|_| bad(call, "link index"))?;
        if l >= mb.n_links {
            return Err(bad(call, format!("link {link} of a multibody with {} links", mb.n_links)));
        }
        Ok(l)
    }

    /// Teleport a joint to `q` with zero velocity.
    pub fn set_joint_position(&mut self, mb: MultiBodyId, link: usize, q: f64) -> Result<(), PhysicsError> {
        let l = self.link_arg(mb, link, "set joint position")?;
        // SAFETY: valid world pointer; indices checked.
        check("set joint position", unsafe { ffi::cl_mb_set_joint_position(self.w(), mb.id, l, q) })?;
        Ok(())
    }

    /// Joint position and velocity (0, 0 for a fixed joint).
    pub fn joint_state(&self, mb: MultiBodyId, link: usize) -> Result<(f64, f64), PhysicsError> {
        let l = self.link_arg(mb, link, "joint state")?;
        let (mut q, mut qd) = (0.0, 0.0);
        // SAFETY: two valid out pointers.
        check("joint state", unsafe { ffi::cl_mb_joint_state(self.w(), mb.id, l, &mut q, &mut qd) })?;
        Ok((q, qd))
    }

    /// Pose of a link's own frame (the URDF link frame, not its COM frame) in W.
    pub fn link_pose(&self, body: &MultiBody, link: Option<usize>) -> Result<Isometry3<f64>, PhysicsError> {
        let (l, X_LI) = match link {
            None => {
                self.own(body.id.world, "link pose")?;
                (-1, body.base_X_LI)
            }
            Some(i) => (self.link_arg(body.id, i, "link pose")?, body.link_X_LI[i]),
        };
        let mut p = [0.0; 7];
        // SAFETY: p holds 7 doubles.
        check("link pose", unsafe { ffi::cl_mb_link_pose(self.w(), body.id.id, l, p.as_mut_ptr()) })?;
        Ok(iso_from7(&p) * X_LI.inverse())
    }

    pub fn set_multibody_damping(&mut self, mb: MultiBodyId, linear: f64, angular: f64) -> Result<(), PhysicsError> {
        self.own(mb.world, "multibody damping")?;
        // SAFETY: valid world pointer.
        check("multibody damping", unsafe { ffi::cl_mb_set_damping(self.w(), mb.id, linear, angular) })?;
        Ok(())
    }

    /// A motor on a revolute or prismatic joint. `max_impulse` = effort limit × dt.
    pub fn add_motor(&mut self, mb: MultiBodyId, link: usize, max_impulse: f64) -> Result<MotorId, PhysicsError> {
        let l = self.link_arg(mb, link, "add motor")?;
        // SAFETY: valid world pointer; indices checked.
        let id = check("add motor", unsafe { ffi::cl_mb_add_motor(self.w(), mb.id, l, max_impulse) })?;
        Ok(MotorId { world: self.serial, id })
    }

    /// Motor targets. Bullet solves, per step, for an impulse (|.| ≤ `max_impulse`)
    /// making the joint velocity kp·(q* - q)/dt + kd·(v* - v) + v.
    pub fn set_motor(
        &mut self,
        motor: MotorId,
        position: f64,
        kp: f64,
        velocity: f64,
        kd: f64,
        max_impulse: f64,
    ) -> Result<(), PhysicsError> {
        self.own(motor.world, "set motor")?;
        // SAFETY: valid world pointer; values checked by the shim.
        check("set motor", unsafe { ffi::cl_motor_set(self.w(), motor.id, position, kp, velocity, kd, max_impulse) })?;
        Ok(())
    }

    /// Impulse the motor applied during the last step (N s or N m s).
    pub fn motor_impulse(&self, motor: MotorId) -> Result<f64, PhysicsError> {
        self.own(motor.world, "motor impulse")?;
        let mut v = 0.0;
        // SAFETY: valid out pointer.
        check("motor impulse", unsafe { ffi::cl_motor_applied_impulse(self.w(), motor.id, &mut v) })?;
        Ok(v)
    }

    pub fn add_joint_limit(&mut self, mb: MultiBodyId, link: usize, lower: f64, upper: f64) -> Result<(), PhysicsError> {
        let l = self.link_arg(mb, link, "joint limit")?;
        // SAFETY: valid world pointer; indices checked.
        check("joint limit", unsafe { ffi::cl_mb_add_joint_limit(self.w(), mb.id, l, lower, upper) })?;
        Ok(())
    }

    /// Contact points between `a` and `b` after the last step.
    pub fn contacts(&mut self, a: ObjectId, b: ObjectId) -> Result<Vec<Contact>, PhysicsError> {
        self.own(a.world, "contacts")?;
        self.own(b.world, "contacts")?;
        loop {
            let cap = self.contact_buf.len() / ffi::CL_CONTACT_STRIDE;
            let buf = self.contact_buf.as_mut_ptr();
            // SAFETY: buf holds cap * stride doubles (or is dangling with cap 0, not written).
            let n = check("contacts", unsafe { ffi::cl_contacts(self.ptr.as_ptr(), a.id, b.id, buf, cap as c_int) })? as usize;
            if n > cap {
                self.contact_buf.resize(n * ffi::CL_CONTACT_STRIDE, 0.0);
                continue;
            }
            return Ok(self.contact_buf[..n * ffi::CL_CONTACT_STRIDE]
                .chunks_exact(ffi::CL_CONTACT_STRIDE)
                .map(|c| Contact {
                    p_WA: Point3::new(c[0], c[1], c[2]),
                    p_WB: Point3::new(c[3], c[4], c[5]),
                    n_W: Vector3::new(c[6], c[7], c[8]),
                    impulse: c[9],
                    distance: c[10],
                })
                .collect());
        }
    }
}
