//! Property tests of the stream over thousands of random trajectories: limits never
//! exceeded, consecutive setpoints continuous, the stream ends exactly at the goal,
//! watchdog and abort brake within the limits and then hold.

use proptest::prelude::*;
use stream_core::{Event, Limits, StopReason, StreamState, Streamer, Trajectory};

const J: usize = 6;
const K: usize = 16;
const S: usize = 5;

#[derive(Debug, Clone)]
struct Case {
    limits: Limits<J>,
    rate: f64,
    /// (knots, hold seconds): a move if knots.len() ≥ 2, else a hold.
    segments: Vec<(Vec<[f64; J]>, f64)>,
}

fn case() -> impl Strategy<Value = Case> {
    let limits = (prop::array::uniform6(0.5f64..4.0), prop::array::uniform6(0.5f64..8.0))
        .prop_map(|(v, a)| Limits { lower: [-3.0; J], upper: [3.0; J], velocity: v, acceleration: a });
    let knot = prop::array::uniform6(-0.6f64..0.6);
    let seg = (prop::collection::vec(knot, 0..K), 0.0f64..0.3);
    (limits, prop::sample::select(vec![50.0, 125.0, 250.0, 500.0]), prop::array::uniform6(-1.5f64..1.5), prop::collection::vec(seg, 1..S))
        .prop_map(|(limits, rate, start, segs)| {
            // Knots as a random walk from `start` so paths are smooth-ish, like IK
            // waypoints, but also with sharp turns.
            let mut cur = start;
            let mut segments = Vec::new();
            for (steps, hold) in segs {
                if steps.is_empty() {
                    segments.push((vec![], hold));
                    continue;
                }
                let mut knots = vec![cur];
                for d in steps {
                    for j in 0..J {
                        cur[j] = (cur[j] + d[j]).clamp(-2.5, 2.5);
                    }
                    knots.push(cur);
                }
                segments.push((knots, hold));
            }
            Case { limits, rate, segments }
        })
}

fn build(c: &Case) -> Option<Trajectory<J, K, S>> {
    let mut t = Trajectory::<J, K, S>::new(c.limits, c.rate).ok()?;
    for (i, (knots, hold)) in c.segments.iter().enumerate() {
        let ev = if i % 2 == 0 { Event::GripperClose(0b11) } else { Event::None };
        if knots.len() >= 2 {
            // A spline that overshoots the position limits is refused; the case goes on without it.
            if t.push_move(knots, ev).is_err() {
                return None;
            }
        } else if t.count > 0 {
            t.push_hold(*hold, ev).ok()?;
        }
    }
    (t.count > 0).then_some(t)
}

fn check_limits(l: &Limits<J>, q: &[f64; J], qd: &[f64; J], qdd: &[f64; J]) -> Result<(), TestCaseError> {
    for j in 0..J {
        prop_assert!(q[j] >= l.lower[j] && q[j] <= l.upper[j], "position {} of joint {j}", q[j]);
        prop_assert!(qd[j].abs() <= l.velocity[j], "velocity {} > {} joint {j}", qd[j], l.velocity[j]);
        prop_assert!(qdd[j].abs() <= l.acceleration[j], "acceleration {} > {} joint {j}", qdd[j], l.acceleration[j]);
    }
    Ok(())
}

#[test]
fn most_random_cases_build_so_the_properties_are_not_vacuous() {
    use proptest::strategy::ValueTree;
    let mut runner = proptest::test_runner::TestRunner::deterministic();
    let strat = case();
    let mut built = 0;
    let mut moving = 0;
    for _ in 0..500 {
        let c = strat.new_tree(&mut runner).unwrap().current();
        if let Some(t) = build(&c) {
            built += 1;
            if t.segments().iter().any(|s| s.profile.v > 0.0) {
                moving += 1;
            }
        }
    }
    assert!(built > 400 && moving > 350, "built {built}, moving {moving} of 500");
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(2000))]

    #[test]
    fn limits_continuity_and_exact_goal(c in case()) {
        let Some(traj) = build(&c) else { return Ok(()) };
        let goal = *traj.goal().unwrap();
        let total = traj.total_ticks();
        let dt = traj.dt;
        let l = traj.limits;
        let mut st = Streamer::new(traj.clone(), u64::MAX).unwrap();
        let mut prev: Option<stream_core::Setpoint<J>> = None;
        let mut events = 0;
        for k in 0..=total {
            st.joint_state_received();
            let sp = st.next_setpoint();
            prop_assert_eq!(sp.seq, k);
            prop_assert_eq!(sp.t, k as f64 * dt);
            check_limits(&l, &sp.q, &sp.qd, &sp.qdd)?;
            if sp.event != Event::None { events += 1; }
            if let Some(p) = prev {
                for j in 0..J {
                    prop_assert!((sp.q[j] - p.q[j]).abs() <= l.velocity[j] * dt * (1.0 + 1e-9) + 1e-12, "position jump joint {j}");
                    prop_assert!((sp.qd[j] - p.qd[j]).abs() <= l.acceleration[j] * dt * (1.0 + 1e-9) + 1e-12, "velocity jump joint {j}");
                }
            }
            // Every segment boundary lands exactly on its knot.
            for seg in traj.segments() {
                if k == seg.end() && k < total {
                    prop_assert_eq!(&sp.q, seg.last());
                }
            }
            prev = Some(sp);
        }
        let last = prev.unwrap();
        prop_assert_eq!(last.q, goal, "ends exactly at the goal");
        prop_assert_eq!(last.qd, [0.0; J]);
        prop_assert_eq!(last.state, StreamState::Done);
        let expected_events = traj.segments().iter().filter(|s| s.event != Event::None).count();
        prop_assert_eq!(events, expected_events);
        // After the end it keeps holding the goal.
        let after = st.next_setpoint();
        prop_assert_eq!(after.q, goal);
        // Deterministic: a second run is bit-identical.
        let mut a = Streamer::new(traj.clone(), u64::MAX).unwrap();
        let mut b = Streamer::new(traj, u64::MAX).unwrap();
        for _ in 0..=total.min(200) {
            prop_assert_eq!(a.next_setpoint(), b.next_setpoint());
        }
    }

}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(1000))]
    #[test]
    fn watchdog_and_abort_brake_within_limits_then_hold(c in case(), frac in 0.0f64..1.0, abort in any::<bool>(), wd in 1u64..30) {
        let Some(traj) = build(&c) else { return Ok(()) };
        let total = traj.total_ticks();
        let dt = traj.dt;
        let l = traj.limits;
        let cut = (frac * total as f64) as u64;
        let mut st = Streamer::new(traj, wd).unwrap();
        let mut prev: Option<stream_core::Setpoint<J>> = None;
        let mut held: Option<[f64; J]> = None;
        for k in 0..total + 2 * wd + 2000 {
            if k < cut || abort { st.joint_state_received(); }
            if abort && k == cut { st.abort(); }
            let sp = st.next_setpoint();
            check_limits(&l, &sp.q, &sp.qd, &sp.qdd)?;
            if let Some(p) = prev {
                for j in 0..J {
                    prop_assert!((sp.q[j] - p.q[j]).abs() <= l.velocity[j] * dt * (1.0 + 1e-9) + 1e-12);
                    prop_assert!((sp.qd[j] - p.qd[j]).abs() <= l.acceleration[j] * dt * (1.0 + 1e-9) + 1e-12);
                }
            }
            if let StreamState::Holding(r) = sp.state {
                prop_assert_eq!(r, if abort { StopReason::Abort } else { StopReason::Watchdog });
                prop_assert_eq!(sp.qd, [0.0; J]);
                if let Some(h) = held { prop_assert_eq!(h, sp.q, "holds still"); }
                held = Some(sp.q);
            }
            if sp.state == StreamState::Done { break; }
            prev = Some(sp);
        }
        // Either it stopped (held) or the cut came after the end of the stream.
        let stop_tick = if abort { cut } else { cut + wd + 1 };
        if stop_tick < total {
            prop_assert!(held.is_some(), "stream must stop and hold");
        }
    }
}
