//! Raw declarations of the C shim (`sim/shim/chairlift_bullet.h`). Only
//! `bullet.rs` calls these; everything else uses the safe [`super::bullet::World`].
#![allow(dead_code)]

use std::os::raw::c_int;

pub const CL_OK: c_int = 0;
pub const CL_ERR_BAD_WORLD: c_int = -1;
pub const CL_ERR_BAD_HANDLE: c_int = -2;
pub const CL_ERR_BAD_ARGUMENT: c_int = -3;
pub const CL_ERR_STATE: c_int = -4;
pub const CL_ERR_ALLOC: c_int = -5;

pub const CL_JOINT_FIXED: c_int = 0;
pub const CL_JOINT_REVOLUTE: c_int = 1;
pub const CL_JOINT_PRISMATIC: c_int = 2;

pub const CL_CONTACT_STRIDE: usize = 11;

#[repr(C)]
pub struct ClWorld {
    _private: [u8; 0],
}

extern "C" {
    pub fn cl_scalar_size() -> c_int;
    pub fn cl_world_new() -> *mut ClWorld;
    pub fn cl_world_free(w: *mut ClWorld);
    pub fn cl_world_set_gravity(w: *mut ClWorld, gx: f64, gy: f64, gz: f64) -> c_int;
    pub fn cl_world_set_solver_iterations(w: *mut ClWorld, iterations: c_int) -> c_int;
    pub fn cl_world_step(w: *mut ClWorld, dt: f64, n_steps: c_int) -> c_int;

    pub fn cl_shape_box(w: *mut ClWorld, hx: f64, hy: f64, hz: f64, margin: f64) -> c_int;
    pub fn cl_shape_cylinder_z(w: *mut ClWorld, radius: f64, half_height: f64, margin: f64) -> c_int;
    pub fn cl_shape_convex_hull(w: *mut ClWorld, xyz: *const f64, n_points: c_int, margin: f64) -> c_int;
    pub fn cl_shape_plane(w: *mut ClWorld, nx: f64, ny: f64, nz: f64, offset: f64) -> c_int;
    pub fn cl_shape_compound(w: *mut ClWorld, children: *const c_int, poses: *const f64, n: c_int) -> c_int;

    pub fn cl_rigid_new(w: *mut ClWorld, shape: c_int, mass: f64, inertia3: *const f64, pose7: *const f64) -> c_int;
    pub fn cl_rigid_pose(w: *mut ClWorld, object: c_int, pose7: *mut f64) -> c_int;
    pub fn cl_rigid_velocity(w: *mut ClWorld, object: c_int, lin3: *mut f64, ang3: *mut f64) -> c_int;

    pub fn cl_mb_new(
        w: *mut ClWorld,
        n_links: c_int,
        base_mass: f64,
        base_inertia3: *const f64,
        fixed_base: c_int,
        base_pose7: *const f64,
    ) -> c_int;
    pub fn cl_mb_setup_link(
        w: *mut ClWorld,
        mb: c_int,
        link: c_int,
        joint_kind: c_int,
        mass: f64,
        inertia3: *const f64,
        parent: c_int,
        rot_parent_to_this4: *const f64,
        axis3: *const f64,
        parent_com_to_pivot3: *const f64,
        pivot_to_com3: *const f64,
    ) -> c_int;
    pub fn cl_mb_add_collider(w: *mut ClWorld, mb: c_int, link: c_int, shape: c_int) -> c_int;
    pub fn cl_mb_finalize(w: *mut ClWorld, mb: c_int) -> c_int;
    pub fn cl_mb_set_joint_position(w: *mut ClWorld, mb: c_int, link: c_int, q: f64) -> c_int;
    pub fn cl_mb_joint_state(w: *mut ClWorld, mb: c_int, link: c_int, q: *mut f64, qd: *mut f64) -> c_int;
    pub fn cl_mb_link_pose(w: *mut ClWorld, mb: c_int, link: c_int, pose7: *mut f64) -> c_int;
    pub fn cl_mb_set_damping(w: *mut ClWorld, mb: c_int, linear: f64, angular: f64) -> c_int;
    pub fn cl_mb_add_motor(w: *mut ClWorld, mb: c_int, link: c_int, max_impulse: f64) -> c_int;
    pub fn cl_motor_set(
        w: *mut ClWorld,
        motor: c_int,
        position: f64,
        kp: f64,
        velocity: f64,
        kd: f64,
        max_impulse: f64,
    ) -> c_int;
    pub fn cl_motor_applied_impulse(w: *mut ClWorld, motor: c_int, impulse: *mut f64) -> c_int;
    pub fn cl_mb_add_joint_limit(w: *mut ClWorld, mb: c_int, link: c_int, lower: f64, upper: f64) -> c_int;
    pub fn cl_object_set_friction(w: *mut ClWorld, object: c_int, friction: f64) -> c_int;
    pub fn cl_object_set_spinning_friction(w: *mut ClWorld, object: c_int, torsion_length: f64) -> c_int;
    pub fn cl_contacts(w: *mut ClWorld, a: c_int, b: c_int, out: *mut f64, max_points: c_int) -> c_int;
}
