//! Armchair: four legs, a wide seat, a backrest plate on posts, and armrests on
//! front posts.
//!
//! Ranges: seat 0.50-0.58 wide, 0.45-0.52 deep, top 0.42-0.47 m; backrest as
//! dining (top 0.80-1.00 m); armrests 0.18-0.25 m above the seat, 50-80 mm wide,
//! 20-30 mm thick, overhanging the front posts by 20-50 mm.

use super::builder::Builder;
use super::dining::{draw_plate_back, BackParams};
use super::four_legs::{draw_seat_and_legs, FourLegParams};
use nalgebra::{Point3, Vector3};

pub(crate) fn build(b: &mut Builder) {
    let mut p = FourLegParams::draw(b);
    p.seat_w = b.u(0.50, 0.58);
    p.seat_d = b.u(0.45, 0.52);
    p.seat_h = b.u(0.42, 0.47);
    p.leg = b.u(0.035, 0.05);
    let legs = draw_seat_and_legs(b, &p);
    let mut back = BackParams::draw(b, &p);
    back.overall = b.u(0.80, 1.00);
    let x_back = draw_plate_back(b, &p, &legs, &back);

    let arm_h = b.u(0.18, 0.25);
    let arm_w = b.u(0.05, 0.08);
    let arm_t = b.u(0.02, 0.03);
    let overhang = b.u(0.02, 0.05);
    let post = b.u(0.03, 0.04);
    let x_front = legs.tops[0].x;
    let z_arm = p.seat_h + arm_h;
    // The back posts lean back: meet them where they are at armrest height.
    let x_rear = x_back - arm_h * back.tilt.tan() - back.post / 2.0;
    for (side, y) in [("left", legs.tops[0].y), ("right", -legs.tops[0].y)] {
        b.block(
            format!("arm_post_{side}"),
            Point3::new(x_front, y, p.seat_h + arm_h / 2.0),
            Vector3::new(post / 2.0, post / 2.0, arm_h / 2.0 + 0.002),
        );
        let x1 = x_front + post / 2.0 + overhang;
        b.block(
            format!("armrest_{side}"),
            Point3::new((x_rear + x1) / 2.0, y, z_arm + arm_t / 2.0),
            Vector3::new((x1 - x_rear) / 2.0, arm_w / 2.0, arm_t / 2.0),
        );
    }
}
