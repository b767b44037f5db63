//! The four-legged base shared by dining, ladder, armchair and arched chairs:
//! a seat plate on four (optionally splayed) legs.

use super::builder::Builder;
use nalgebra::{Point3, Vector3};

pub(crate) struct FourLegParams {
    /// Seat plate: width (y), depth (x), thickness, height of its top.
    pub seat_w: f64,
    pub seat_d: f64,
    pub seat_t: f64,
    pub seat_h: f64,
    /// Leg cross-section (side of the square, or diameter when round).
    pub leg: f64,
    pub round_legs: bool,
    /// Outward splay of each leg from vertical (rad), and inset of the leg tops
    /// from the seat edge (m).
    pub splay: f64,
    pub inset: f64,
}

impl FourLegParams {
    /// The ranges common to four-legged chairs.
    pub fn draw(b: &mut Builder) -> FourLegParams {
        FourLegParams {
            seat_w: b.u(0.40, 0.48),
            seat_d: b.u(0.38, 0.46),
            seat_t: b.u(0.02, 0.04),
            seat_h: b.u(0.43, 0.48),
            leg: b.u(0.03, 0.045),
            round_legs: false,
            splay: b.deg(0.0, 5.0),
            inset: b.u(0.0, 0.02),
        }
    }
}

/// Where the legs ended up: order front-left, front-right, back-left, back-right
/// (front = +x, left = +y). `tops` are on the seat's underside, `feet` on z = 0.
pub(crate) struct LegLayout {
    pub tops: [Point3<f64>; 4],
    pub feet: [Point3<f64>; 4],
}

impl LegLayout {
    /// Point on leg `i`'s axis at height `z`.
    pub fn at(&self, i: usize, z: f64) -> Point3<f64> {
        let (t, f) = (self.tops[i], self.feet[i]);
        f + (t - f) * ((z - f.z) / (t.z - f.z))
    }
}

pub(crate) fn draw_seat_and_legs(b: &mut Builder, p: &FourLegParams) -> LegLayout {
    b.seat_height = p.seat_h;
    b.block(
        "seat",
        Point3::new(0.0, 0.0, p.seat_h - p.seat_t / 2.0),
        Vector3::new(p.seat_d / 2.0, p.seat_w / 2.0, p.seat_t / 2.0),
    );
    let under = p.seat_h - p.seat_t;
    let hx = p.seat_d / 2.0 - p.inset - p.leg / 2.0;
    let hy = p.seat_w / 2.0 - p.inset - p.leg / 2.0;
    let spread = under * p.splay.tan() / std::f64::consts::SQRT_2;
    let signs = [(1.0, 1.0), (1.0, -1.0), (-1.0, 1.0), (-1.0, -1.0)];
    let names = ["leg_front_left", "leg_front_right", "leg_back_left", "leg_back_right"];
    let tops = signs.map(|(sx, sy)| Point3::new(sx * hx, sy * hy, under));
    let feet = signs.map(|(sx, sy)| Point3::new(sx * (hx + spread), sy * (hy + spread), 0.0));
    for i in 0..4 {
        // Run the leg a little into the seat so its tilted end leaves no gap.
        let axis = (tops[i] - feet[i]).normalize();
        let top = tops[i] + axis * (p.leg / 2.0 * p.splay.tan() + 0.002);
        if p.round_legs {
            b.rod(names[i], feet[i], top, p.leg / 2.0);
        } else {
            b.beam(names[i], feet[i], top, p.leg / 2.0, p.leg / 2.0, Vector3::x());
        }
    }
    LegLayout { tops, feet }
}

/// A bar between two leg axes at heights `z`, shortened so it ends at the legs'
/// surfaces (overlapping them slightly).
#[allow(clippy::too_many_arguments)]
pub(crate) fn stretcher(b: &mut Builder, name: &str, legs: &LegLayout, i: usize, j: usize, z: f64, leg: f64, half: f64, round: bool) {
    let (a, c) = (legs.at(i, z), legs.at(j, z));
    let d = (c - a).normalize();
    let (a, c) = (a + d * (0.3 * leg), c - d * (0.3 * leg));
    if round {
        b.rod(name, a, c, half);
    } else {
        b.beam(name, a, c, half, half, Vector3::z());
    }
}
