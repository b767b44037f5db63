//! The fixed-rate setpoint stream with watchdog and abort.
//!
//! Each call of [`Streamer::next_setpoint`] produces the setpoint of the next
//! period: `seq` counts from 0, `t = seq · dt` (computed, never accumulated, so
//! there is no drift). Stopping (watchdog or abort) never jumps: the path
//! parameter brakes at the active segment's acceleration `a` — the same bound the
//! time law was built with, so every joint stays inside its limits — and then
//! holds where it stopped.

use crate::trajectory::{Event, Segment, Trajectory};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    /// No joint state arrived for longer than the watchdog period.
    Watchdog,
    /// An abort was requested.
    Abort,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StreamState {
    /// Following the trajectory.
    Running,
    /// Braking along the path.
    Stopping(StopReason),
    /// Stopped before the goal; holding position.
    Holding(StopReason),
    /// At the goal (the last setpoint equals the goal exactly); holding it.
    Done,
}

/// One setpoint for every joint.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Setpoint<const J: usize> {
    pub seq: u64,
    pub t: f64,
    pub q: [f64; J],
    pub qd: [f64; J],
    pub qdd: [f64; J],
    pub segment: usize,
    /// The segment's event, reported once on its first setpoint.
    pub event: Event,
    pub state: StreamState,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct Brake {
    segment: usize,
    t0: f64,
    s0: f64,
    v0: f64,
    a: f64,
}

/// Streams a trajectory. Holds it by value: no allocation, no references.
#[derive(Debug, Clone)]
pub struct Streamer<const J: usize, const K: usize, const S: usize> {
    traj: Trajectory<J, K, S>,
    seq: u64,
    state: StreamState,
    watchdog_ticks: u64,
    last_joint_state_seq: u64,
    brake: Option<Brake>,
    event_sent: usize,
}

impl<const J: usize, const K: usize, const S: usize> Streamer<J, K, S> {
    /// `watchdog_ticks`: periods without joint state after which the stream stops.
    /// The trajectory must have at least one segment.
    pub fn new(traj: Trajectory<J, K, S>, watchdog_ticks: u64) -> Option<Self> {
        if traj.count == 0 {
            return None;
        }
        Some(Streamer { traj, seq: 0, state: StreamState::Running, watchdog_ticks, last_joint_state_seq: 0, brake: None, event_sent: 0 })
    }

    pub fn trajectory(&self) -> &Trajectory<J, K, S> {
        &self.traj
    }
    pub fn state(&self) -> StreamState {
        self.state
    }
    pub fn seq(&self) -> u64 {
        self.seq
    }

    /// A joint-state message arrived (before the next setpoint).
    pub fn joint_state_received(&mut self) {
        self.last_joint_state_seq = self.seq;
    }

    /// Stop at once: brake along the path and hold.
    pub fn abort(&mut self) {
        self.begin_stop(StopReason::Abort);
    }

    fn begin_stop(&mut self, reason: StopReason) {
        if self.state != StreamState::Running {
            return;
        }
        let k = self.seq;
        let i = self.traj.segment_at(k);
        let seg = &self.traj.segments[i];
        let (s0, v0, _) = seg.profile.at_tick(k.saturating_sub(seg.start));
        self.brake = Some(Brake { segment: i, t0: k as f64 * self.traj.dt, s0, v0, a: seg.profile.a });
        self.state = StreamState::Stopping(reason);
    }

    /// The next setpoint.
    pub fn next_setpoint(&mut self) -> Setpoint<J> {
        let k = self.seq;
        if self.state == StreamState::Running && k.saturating_sub(self.last_joint_state_seq) > self.watchdog_ticks {
            self.begin_stop(StopReason::Watchdog);
        }
        let t = k as f64 * self.traj.dt;
        let mut sp = Setpoint { seq: k, t, q: [0.0; J], qd: [0.0; J], qdd: [0.0; J], segment: 0, event: Event::None, state: self.state };
        match (self.state, self.brake) {
            (StreamState::Running | StreamState::Done, _) => {
                let i = self.traj.segment_at(k);
                let seg: &Segment<J, K> = &self.traj.segments[i];
                sp.segment = i;
                if k >= self.traj.total_ticks() {
                    sp.q = *seg.last();
                    self.state = StreamState::Done;
                } else {
                    seg.sample(k - seg.start, &mut sp.q, &mut sp.qd, &mut sp.qdd);
                }
                if k == self.traj.total_ticks() {
                    self.state = StreamState::Done;
                }
                if self.event_sent <= i && k == seg.start {
                    sp.event = seg.event;
                    self.event_sent = i + 1;
                }
            }
            (StreamState::Stopping(reason) | StreamState::Holding(reason), Some(b)) => {
                let seg = &self.traj.segments[b.segment];
                sp.segment = b.segment;
                let tau = t - b.t0;
                let t_stop = if b.a > 0.0 { b.v0 / b.a } else { 0.0 };
                if tau < t_stop {
                    let s = b.s0 + b.v0 * tau - 0.5 * b.a * tau * tau;
                    seg.sample_at(if s > 1.0 { 1.0 } else { s }, b.v0 - b.a * tau, -b.a, &mut sp.q, &mut sp.qd, &mut sp.qdd);
                } else {
                    let s = b.s0 + 0.5 * b.v0 * t_stop;
                    let mut scratch = [0.0; J];
                    let mut scratch2 = [0.0; J];
                    seg.sample_at(if s > 1.0 { 1.0 } else { s }, 0.0, 0.0, &mut sp.q, &mut scratch, &mut scratch2);
                    self.state = StreamState::Holding(reason);
                }
            }
            (_, None) => unreachable_hold(&mut sp, &self.traj),
        }
        sp.state = self.state;
        self.seq += 1;
        sp
    }
}

/// Stopping without a brake record cannot happen (begin_stop sets both); hold at
/// the goal as the safe answer rather than panicking.
fn unreachable_hold<const J: usize, const K: usize, const S: usize>(sp: &mut Setpoint<J>, traj: &Trajectory<J, K, S>) {
    if let Some(g) = traj.goal() {
        sp.q = *g;
    }
}
