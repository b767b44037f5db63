//! Closed-loop execution with retries: the decisions, once, for every driver.
//!
//! After the fingers close, both grippers must report an object and a width
//! consistent with the part's thickness on the reconstruction (the transferred
//! grasp's contacts give the expected opening). At a lift-off height of a few
//! centimetres both must still hold and both measured TCPs must have risen
//! (forward kinematics of the joint encoders). A failed check opens the
//! grippers (setting the chair down first if it was lifted), backs out along
//! the approach, and the next ranked grasp is planned from where the arms are,
//! up to `max_attempts` executed grasps.
//!
//! * [`checks`]: the two checks as pure functions of gripper and joint readings
//!   (what a real UR10 + 2F-140 cell reports: widths, object detected, joint
//!   angles), and [`checks::AttemptEnd`], why
//!   an attempt ended (expected failure is data).
//! * [`phases`]: a plan cut into trajectories from rest to rest (reach,
//!   lift-off, lift, release, set down) on the plan's own checked knots.
//! * [`machine`]: [`Attempts`], the state machine that says what to stream next.
//!
//! Why here (decision): the controller decides, and it is the one process that
//! sees gripper and joint states and streams the arms; `chairlift-control run`
//! (`scripts/launch.sh`, `--bus memq`) drives [`Attempts`] from bus messages,
//! the in-process episode (`sim::episode::execute`) from the Bullet cell's
//! readings. Neither driver decides anything itself, so the three paths make
//! the same decisions on the same readings. Nothing here sees the true chair.
//!
//! Where the next grasp comes from is the driver's: the in-process episode
//! with `relook` (its default) looks again after a failed attempt and plans
//! from the new detection ([`AttemptRecord::look`] says which); the controller
//! node has no fresh look yet and plans the next grasp of the one set it got
//! (the same as the episode with `relook` off).

pub mod checks;
pub mod machine;
pub mod phases;

pub use checks::{check_grasp, check_liftoff, expected_width, AttemptEnd, CheckParams, GripperObs, Observation};
pub use machine::{AttemptRecord, Attempts, Step, TrueMotion};
pub use phases::Phase;
