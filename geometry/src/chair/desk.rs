//! Office (desk) chair: five-star base on casters, gas column, cushion seat,
//! backrest on an L-shaped bar, optional armrests.
//!
//! Ranges: star arms 0.28-0.34 m long; caster wheels 22-30 mm radius; column
//! 22-30 mm radius; seat 0.46-0.52 wide, 0.44-0.50 deep, 60-90 mm thick, top
//! 0.43-0.50 m; backrest 0.40-0.48 wide, 50-70 mm thick, tilted 5-15°, top
//! 0.90-1.10 m; arms (60 %) 0.20-0.25 m above the seat.

use super::builder::{tilt_about_y, Builder};
use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;

pub(crate) fn build(b: &mut Builder) {
    let arm_len = b.u(0.28, 0.34);
    let wheel_r = b.u(0.022, 0.03);
    let wheel_hw = b.u(0.010, 0.014);
    let star_t = b.u(0.025, 0.035);
    let star_w = b.u(0.035, 0.05);
    let col_r = b.u(0.022, 0.03);
    let seat_w = b.u(0.46, 0.52);
    let seat_d = b.u(0.44, 0.50);
    let seat_t = b.u(0.06, 0.09);
    let seat_h = b.u(0.43, 0.50);
    let phase = b.deg(0.0, 72.0);
    b.seat_height = seat_h;

    // Five-star base: wheels on the floor, stems, arms sloping up to the hub.
    let stem_h = b.u(0.015, 0.025);
    let z_tip = 2.0 * wheel_r + stem_h + star_t / 2.0;
    let z_hub = z_tip + b.u(0.01, 0.03);
    let hub_r = b.u(0.04, 0.055);
    for i in 0..5 {
        let a = phase + 2.0 * PI * i as f64 / 5.0;
        let dir = Vector3::new(a.cos(), a.sin(), 0.0);
        let tangent = Vector3::new(-a.sin(), a.cos(), 0.0);
        let tip = Point3::new(0.0, 0.0, z_tip) + dir * arm_len;
        b.beam(format!("star_arm_{i}"), Point3::new(0.0, 0.0, z_hub), tip, star_t / 2.0, star_w / 2.0, Vector3::z());
        let wheel_c = Point3::new(tip.x, tip.y, wheel_r);
        b.rod(format!("caster_{i}"), wheel_c - tangent * wheel_hw, wheel_c + tangent * wheel_hw, wheel_r);
        b.rod(
            format!("caster_stem_{i}"),
            Point3::new(tip.x, tip.y, 2.0 * wheel_r - 0.003),
            Point3::new(tip.x, tip.y, z_tip),
            0.008,
        );
    }
    b.rod("hub", Point3::new(0.0, 0.0, z_hub - star_t * 0.7), Point3::new(0.0, 0.0, z_hub + star_t * 0.7), hub_r);
    let z_under = seat_h - seat_t;
    let mech_t = b.u(0.03, 0.05);
    let z_col_top = z_under - mech_t;
    let sleeve_top = z_hub + (z_col_top - z_hub) * b.u(0.45, 0.6);
    b.rod("column_sleeve", Point3::new(0.0, 0.0, z_hub), Point3::new(0.0, 0.0, sleeve_top), col_r * 1.35);
    b.rod("column", Point3::new(0.0, 0.0, sleeve_top - 0.01), Point3::new(0.0, 0.0, z_col_top + 0.002), col_r);
    b.block("mechanism", Point3::new(0.0, 0.0, z_col_top + mech_t / 2.0), Vector3::new(0.11, 0.09, mech_t / 2.0));

    // Seat cushion centred over the column (slightly forward of it).
    let x_seat = b.u(0.0, 0.03);
    b.block("seat", Point3::new(x_seat, 0.0, seat_h - seat_t / 2.0), Vector3::new(seat_d / 2.0, seat_w / 2.0, seat_t / 2.0));

    // Backrest on an L-bar from under the seat.
    let overall = b.u(0.90, 1.10);
    let tilt = b.deg(5.0, 15.0);
    let back_w = b.u(0.40, 0.48).min(seat_w);
    let back_t = b.u(0.05, 0.07);
    let back_gap = b.u(0.12, 0.20);
    let bar_w = b.u(0.05, 0.07);
    let bar_t = b.u(0.012, 0.02);
    let x_seat_back = x_seat - seat_d / 2.0;
    let x_bar = x_seat_back - b.u(0.03, 0.06);
    let z_bar = z_under - bar_t / 2.0 - 0.005;
    b.block(
        "back_bar_lower",
        Point3::new((x_bar + 0.05) / 2.0, 0.0, z_bar),
        Vector3::new((0.05 - x_bar) / 2.0 + bar_t / 2.0, bar_w / 2.0, bar_t / 2.0),
    );
    let start = b.parts.len();
    let height = (overall - z_bar) / tilt.cos();
    b.block(
        "back_bar_upright",
        Point3::new(x_bar, 0.0, z_bar + (seat_h + back_gap + 0.1 - z_bar) / 2.0),
        Vector3::new(bar_t / 2.0, bar_w / 2.0, (seat_h + back_gap + 0.1 - z_bar) / 2.0),
    );
    let z_back0 = seat_h + back_gap;
    let z_back1 = z_bar + height;
    b.block(
        "backrest",
        Point3::new(x_bar + bar_t / 2.0 + back_t / 2.0 - 0.002, 0.0, (z_back0 + z_back1) / 2.0),
        Vector3::new(back_t / 2.0, back_w / 2.0, (z_back1 - z_back0) / 2.0),
    );
    b.transform_since(start, &tilt_about_y(Point3::new(x_bar, 0.0, z_bar), -tilt));

    if b.chance(0.6) {
        let arm_h = b.u(0.20, 0.25);
        let pad_l = b.u(0.22, 0.28);
        let pad_w = b.u(0.05, 0.08);
        let y = seat_w / 2.0 + b.u(0.01, 0.03);
        for (side, s) in [("left", 1.0), ("right", -1.0)] {
            // A strap from under the seat to the side, then a post up to the pad.
            b.block(
                format!("arm_strap_{side}"),
                Point3::new(x_seat - 0.03, s * (y + 0.0) / 2.0, z_under - 0.008),
                Vector3::new(0.025, y / 2.0 + 0.012, 0.008),
            );
            b.block(
                format!("arm_post_{side}"),
                Point3::new(x_seat - 0.03, s * y, z_under + (arm_h + seat_t) / 2.0 - 0.008),
                Vector3::new(0.025, 0.012, (arm_h + seat_t) / 2.0 + 0.008),
            );
            b.block(
                format!("armrest_{side}"),
                Point3::new(x_seat - 0.03, s * y, seat_h + arm_h + 0.0125),
                Vector3::new(pad_l / 2.0, pad_w / 2.0, 0.0125),
            );
        }
    }
}
