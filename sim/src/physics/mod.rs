//! Bullet physics of the lift.
//!
//! - `ffi` / [`bullet`]: the C++ shim (`sim/shim/`) over `btMultiBodyDynamicsWorld`
//!   and its safe RAII wrapper [`World`]. Mechanism only: shapes, rigid bodies,
//!   multibodies, motors, limits, friction, contacts, stepping.
//! - [`mass`]: volume, centre of mass and inertia of a chair mesh without
//!   trusting its winding (closed parts solid, nearly closed ones filled, open
//!   ones shells), used by [`chair_body`].
//!
//! Precision: Debian's libbullet-dev installs both a single-precision build
//! (`bullet.pc`, `libBulletDynamics.so`, symbols like `setDamping(float, float)`)
//! and a double-precision one (`bullet-float64.pc`, `libBulletDynamics-float64.so`,
//! `setDamping(double, double)`, Cflags `-DBT_USE_DOUBLE_PRECISION`). `build.rs`
//! uses `bullet-float64`; the shim asserts `sizeof(btScalar) == 8` at compile time
//! and [`World::new`] checks it again at run time.

mod ffi;
pub mod bullet;

pub use bullet::{
    Contact, Inertial, JointKind, LinkSpec, MotorId, MultiBody, MultiBodyId, MultiBodySpec, ObjectId, PhysicsError,
    Shape, ShapeId, World,
};
pub mod gripper;
pub mod mount;
pub mod ur10;
pub mod urdf_arm;
pub mod chair_body;
pub mod mass;
pub mod decompose;
pub mod fidelity;
pub mod verdict;
pub mod lift;
pub mod arm_lift;
pub mod cell;
