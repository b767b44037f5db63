//! Ladder-back chair: four legs (square or round) joined by stretchers, back
//! posts, and either horizontal slats (ladder) or vertical spindles between rails.
//!
//! Ranges: four-leg base as dining but splay 0-3°; side and back stretchers
//! 0.10-0.20 m high, front stretcher 0.15-0.25 m; backrest top 0.85-1.05 m, tilted
//! 0-8°; 3-5 slats 40-70 mm high and 15-20 mm thick, or 3-6 spindles.

use super::builder::{tilt_about_y, Builder};
use super::four_legs::{draw_seat_and_legs, stretcher, FourLegParams};
use nalgebra::{Point3, Vector3};

pub(crate) fn build(b: &mut Builder) {
    let mut p = FourLegParams::draw(b);
    p.round_legs = b.chance(0.5);
    p.splay = b.deg(0.0, 3.0);
    let legs = draw_seat_and_legs(b, &p);

    let z_side = b.u(0.10, 0.20);
    let z_front = b.u(0.15, 0.25);
    let bar = p.leg * b.u(0.28, 0.38);
    let r = p.round_legs;
    stretcher(b, "stretcher_left", &legs, 0, 2, z_side, p.leg, bar, r);
    stretcher(b, "stretcher_right", &legs, 1, 3, z_side, p.leg, bar, r);
    stretcher(b, "stretcher_front", &legs, 0, 1, z_front, p.leg, bar, r);
    stretcher(b, "stretcher_back", &legs, 2, 3, z_side, p.leg, bar, r);

    let overall = b.u(0.85, 1.05);
    let tilt = b.deg(0.0, 8.0);
    let height = (overall - p.seat_h) / tilt.cos();
    let x_back = legs.tops[2].x;
    let y_post = legs.tops[2].y;
    let start = b.parts.len();
    for (name, y) in [("back_post_left", y_post), ("back_post_right", -y_post)] {
        let (a, c) = (Point3::new(x_back, y, p.seat_h - 0.002), Point3::new(x_back, y, p.seat_h + height));
        if r {
            b.rod(name, a, c, p.leg / 2.0);
        } else {
            b.beam(name, a, c, p.leg / 2.0, p.leg / 2.0, Vector3::x());
        }
    }
    let half_w = y_post - 0.3 * p.leg;
    let thick = b.u(0.015, 0.02);
    let z_lo = p.seat_h + b.u(0.12, 0.18);
    let z_hi = p.seat_h + height - 0.02;
    if b.chance(0.6) {
        let n = b.int(3, 5);
        let slat_h = b.u(0.04, 0.07).min((z_hi - z_lo) / (n as f64 * 1.5));
        for i in 0..n {
            let zc = z_hi - slat_h / 2.0 - (z_hi - z_lo - slat_h) * i as f64 / (n - 1) as f64;
            b.block(
                format!("slat_{i}"),
                Point3::new(x_back, 0.0, zc),
                Vector3::new(thick / 2.0, half_w, slat_h / 2.0),
            );
        }
    } else {
        let rail_h = b.u(0.04, 0.06);
        let n = b.int(3, 6);
        let spindle_r = b.u(0.008, 0.012);
        b.block("top_rail", Point3::new(x_back, 0.0, z_hi - rail_h / 2.0), Vector3::new(thick / 2.0, half_w, rail_h / 2.0));
        b.block("bottom_rail", Point3::new(x_back, 0.0, z_lo + rail_h / 2.0), Vector3::new(thick / 2.0, half_w, rail_h / 2.0));
        for i in 0..n {
            let y = -half_w + 2.0 * half_w * (i as f64 + 1.0) / (n as f64 + 1.0);
            b.rod(
                format!("spindle_{i}"),
                Point3::new(x_back, y, z_lo + rail_h - 0.002),
                Point3::new(x_back, y, z_hi - rail_h + 0.002),
                spindle_r,
            );
        }
    }
    b.transform_since(start, &tilt_about_y(Point3::new(x_back, 0.0, p.seat_h), -tilt));
}
