//! What the episode monitor sees on the bus: the subscriptions that turn other
//! processes' messages into [`MonitorEvent`]s (heartbeats, perception's and
//! grasping's stage statuses, the controller's grasp and lift-off checks, the
//! chair cloud, the grasp set, the selected grasp). Shared by `chairlift-sim run --episode` and the one-process episode
//! (`sim::episode::memq`), so both follow an episode from the same evidence;
//! [`robot_events`] does the same for what the simulated robot itself reports.

use std::sync::{Arc, Mutex};

use lcmtypes::channels::{self, channel};
use lcmtypes::transport::{BusError, Lcm};
use lcmtypes::{DualGrasp, DualGraspSet, EpisodeStatus, Heartbeat, PointCloud};

use super::episode_monitor::{AttemptOutcome, MonitorEvent, Stage};
use super::robot::{RobotEvent, RobotNode, RobotNodeError};
use crate::physics::cell::GripperAction;

/// Events collected by the subscriptions, to be drained after each bus round.
pub type Seen = Arc<Mutex<Vec<MonitorEvent>>>;

/// Subscribes on `lcm`; statuses carrying `own_episode_id` (the monitor's own)
/// are not events.
pub fn watch(lcm: &mut Lcm, prefix: &str, own_episode_id: Option<&str>) -> Result<Seen, BusError> {
    let seen: Seen = Arc::default();
    let push = |seen: &Seen, e: MonitorEvent| seen.lock().unwrap_or_else(|p| p.into_inner()).push(e);
    let s = Arc::clone(&seen);
    lcm.subscribe::<Heartbeat, _>(&channel(prefix, channels::HEARTBEAT), move |_, m| push(&s, MonitorEvent::Heartbeat { process: m.process }))?;
    let s = Arc::clone(&seen);
    let own = own_episode_id.map(str::to_string);
    lcm.subscribe::<EpisodeStatus, _>(&channel(prefix, channels::EPISODE_STATUS), move |_, m| {
        let ok = m.outcome != EpisodeStatus::OUTCOME_FAILURE;
        if own.as_deref() != Some(m.episode_id.as_str()) {
            match m.stage {
                EpisodeStatus::STAGE_SEGMENT => push(&s, MonitorEvent::SegmentStatus { ok, reason: m.reason }),
                EpisodeStatus::STAGE_DETECT => push(&s, MonitorEvent::DetectStatus { ok, reason: m.reason }),
                // the controller's closed-loop checks (control::attempt)
                EpisodeStatus::STAGE_GRASP | EpisodeStatus::STAGE_LIFT if m.episode_id == control::bus::process::ATTEMPT_STATUS_ID => {
                    let stage = if m.stage == EpisodeStatus::STAGE_GRASP { Stage::Grasp } else { Stage::Lift };
                    let outcome = match m.outcome {
                        EpisodeStatus::OUTCOME_SUCCESS => AttemptOutcome::Passed,
                        EpisodeStatus::OUTCOME_RUNNING => AttemptOutcome::Retry,
                        _ => AttemptOutcome::GaveUp,
                    };
                    push(&s, MonitorEvent::Attempt { stage, outcome, reason: m.reason })
                }
                _ => {}
            }
        }
    })?;
    let s = Arc::clone(&seen);
    lcm.subscribe::<PointCloud, _>(&channel(prefix, channels::CLOUD_CHAIR), move |_, m| push(&s, MonitorEvent::Cloud { points: m.points.len() }))?;
    let s = Arc::clone(&seen);
    lcm.subscribe::<DualGraspSet, _>(&channel(prefix, channels::GRASPS), move |_, m| {
        push(&s, MonitorEvent::Grasps { template: m.template_name.clone(), count: m.grasps.len() })
    })?;
    let s = Arc::clone(&seen);
    lcm.subscribe::<DualGrasp, _>(&channel(prefix, channels::GRASP_SELECTED), move |_, m| push(&s, MonitorEvent::GraspSelected { q: m.q }))?;
    Ok(seen)
}

/// Drains what arrived since the last call.
pub fn take(seen: &Seen) -> Vec<MonitorEvent> {
    std::mem::take(&mut *seen.lock().unwrap_or_else(|p| p.into_inner()))
}

/// The robot's events since the last call and its current observation, as
/// monitor events.
pub fn robot_events(robot: &mut RobotNode) -> Result<Vec<MonitorEvent>, RobotNodeError> {
    let mut events: Vec<MonitorEvent> = robot
        .take_events()
        .into_iter()
        .map(|e| match e {
            RobotEvent::Advanced { sim_time, stationary, hold, .. } => MonitorEvent::Advanced { sim_time, stationary, hold },
            RobotEvent::Gripper { arm, action } => MonitorEvent::GripperCommand { arm, close: matches!(action, GripperAction::Close { .. }) },
        })
        .collect();
    let o = robot.observe()?;
    events.push(MonitorEvent::Robot {
        sim_time: o.sim_time,
        object_detected: o.grippers.map(|g| g.object_detected),
        // fully closed without an object (not `!moving`: the pads jitter at their limit)
        closed_empty: o.grippers.map(|g| g.width < 2e-3 && !g.object_detected),
        chair_rise: o.chair_rise,
        max_joint_speed: o.joints.iter().flat_map(|j| j.velocity).fold(0.0f64, |m, v| m.max(v.abs())),
    });
    Ok(events)
}
