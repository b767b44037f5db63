//! A whole episode in one process over `memq://`: the simulator's depth
//! publisher, `PerceptionNode`, `GraspingNode`, `ControlNode` (robot clock: one
//! setpoint per pair of joint states) and the simulated robot `RobotNode`
//! (lockstep with the setpoint stream) are stepped round-robin on one bus, and
//! the simulator's `EpisodeMonitor` follows the episode from what is on the bus
//! (wait → sense → segment → detect → plan → approach → grasp → lift → hold),
//! as `chairlift-sim run --episode` does with separate processes.
//!
//! - An unseen procedural dining chair (dining:3) with a one-template database
//!   (dining:0, built here with an evaluation budget) is lifted: every stage
//!   passes and the simulator's verdict says lifted (chair's lowest point
//!   ≥ 0.1 m above the floor through the hold, tilt < 30°).
//! - Two runs with the same seed give identical joint-state streams (every
//!   `joint_state_t` of both arms, bit for bit, over the simulated time both
//!   covered). The robot also reports while idle on the wall clock (125 Hz, as
//!   real hardware); those reports repeat the last state unchanged (same utime,
//!   same values) and are dropped before comparing, which is the only wall-clock
//!   dependence left.

use geometry::chair::ChairKind;
use grasping::database::Template;
use lcmtypes::JointState;
use sim::episode::memq::{run_memq_episode, MemqEpisode};
use sim::episode::{ChairSource, WorldChair};

/// dining:0 with cell-aware hypotheses and a small evaluation budget.
fn template() -> Template {
    tests::cell_template(ChairKind::Dining, 0)
}

fn run_episode(templates: &[Template], chair: &str, seed: u64, prefix: &str) -> MemqEpisode {
    let chair = WorldChair::load(&ChairSource::Procedural(chair.parse().unwrap()), 6.0).unwrap();
    run_memq_episode(&chair, templates, seed, prefix, |l| eprintln!("{l}")).unwrap()
}

#[test]
fn one_process_episode_lifts_a_dining_chair_and_repeats_exactly() {
    let templates = vec![template()];
    let a = run_episode(&templates, "dining:3", 7, "BUSEP1_");
    eprintln!(
        "run 1: {}; {:.2} s simulated in {:.2} s wall, {} setpoint pairs, {} / {} joint states",
        a.verdict,
        a.sim_seconds,
        a.wall_seconds,
        a.setpoints,
        a.states[0].len(),
        a.states[1].len()
    );
    assert!(a.reached_done, "episode did not get through hold:\n{}", a.lines.join("\n"));
    assert!(a.lifted, "{}\n{}", a.verdict, a.lines.join("\n"));

    let b = run_episode(&templates, "dining:3", 7, "BUSEP2_");
    eprintln!("run 2: {}; {:.2} s simulated, {} setpoint pairs", b.verdict, b.sim_seconds, b.setpoints);
    assert!(b.lifted, "{}", b.verdict);
    for arm in 0..2 {
        let (x, y) = (&a.states[arm], &b.states[arm]);
        // the span both runs simulated (the end of the hold is seen per round, so
        // one run may have simulated a period or two more)
        let end = x.last().unwrap().utime.min(y.last().unwrap().utime);
        let x: Vec<&JointState> = x.iter().filter(|m| m.utime <= end).collect();
        let y: Vec<&JointState> = y.iter().filter(|m| m.utime <= end).collect();
        assert!(x.len() > 1000, "a whole episode of states: {}", x.len());
        assert_eq!(x.len(), y.len(), "arm {arm}: as many states");
        for (k, (p, q)) in x.iter().zip(&y).enumerate() {
            assert_eq!(p, q, "arm {arm}: state {k} differs");
        }
    }
}
