//! The LCM side of `chairlift-control run`: a thin layer that decodes messages,
//! calls the pure planner and the stream core, and encodes messages.
//!
//! * [`translate`]: pure message ↔ library conversions (tested without a bus).
//! * [`process`]: [`process::ControlNode`], one tick per `step` (so every node of
//!   an episode can be stepped in one process over `memq://`), and `run`, the
//!   loop of `chairlift-control run` on top of it; `--clock wall` (a fixed rate,
//!   watchdog on joint states) or `--clock robot` (one setpoint per received pair
//!   of joint states, following the robot's or the simulator's lockstep clock).
//!
//! Channels (lcmtypes::channels, with the channel prefix): in `GRASPS`
//! (dual_grasp_set_t, ranked), `JOINT_STATE_A/B` (watchdog feed and plan start),
//! `EPISODE_STATUS` (outcome ABORTED = abort); out `GRASP_SELECTED`,
//! `JOINT_SETPOINT_A/B` (fixed rate or per joint-state pair), `GRIPPER_COMMAND_A/B`
//! (on events), `HEARTBEAT` (process `chairlift-control`, about 1 Hz).

pub mod process;
pub mod translate;
