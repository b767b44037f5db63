//! Dining chair (the paper's template): four legs, a flat seat and a solid
//! backrest plate held by two back posts.
//!
//! Ranges: seat 0.40-0.48 wide, 0.38-0.46 deep, 0.02-0.04 thick, top 0.43-0.48 m
//! high; legs 30-45 mm square, splay 0-5°; backrest top 0.80-1.02 m, tilted back
//! 2-12°, plate 18-30 mm thick starting 0-12 cm above the seat.

use super::builder::{tilt_about_y, Builder};
use super::four_legs::{draw_seat_and_legs, FourLegParams, LegLayout};
use nalgebra::{Point3, Vector3};

pub(crate) fn build(b: &mut Builder) {
    let p = FourLegParams::draw(b);
    let legs = draw_seat_and_legs(b, &p);
    let back = BackParams::draw(b, &p);
    draw_plate_back(b, &p, &legs, &back);
}

pub(crate) struct BackParams {
    pub overall: f64,
    pub tilt: f64,
    pub gap: f64,
    pub plate_t: f64,
    pub post: f64,
}

impl BackParams {
    pub fn draw(b: &mut Builder, p: &FourLegParams) -> BackParams {
        BackParams {
            overall: b.u(0.80, 1.02),
            tilt: b.deg(2.0, 12.0),
            gap: b.u(0.0, 0.12),
            plate_t: b.u(0.018, 0.03),
            post: p.leg.min(0.04),
        }
    }
}

/// Two back posts rising from the back legs and a plate between them, tilted back
/// about the seat's back edge. Returns the x of the posts at seat height.
pub(crate) fn draw_plate_back(b: &mut Builder, p: &FourLegParams, legs: &LegLayout, back: &BackParams) -> f64 {
    let x_back = legs.tops[2].x;
    let y_post = legs.tops[2].y;
    let height = (back.overall - p.seat_h) / back.tilt.cos();
    let start = b.parts.len();
    for (name, y) in [("back_post_left", y_post), ("back_post_right", -y_post)] {
        b.beam(
            name,
            Point3::new(x_back, y, p.seat_h - 0.002),
            Point3::new(x_back, y, p.seat_h + height),
            back.post / 2.0,
            back.post / 2.0,
            Vector3::x(),
        );
    }
    let z0 = p.seat_h + back.gap;
    let z1 = p.seat_h + height - 0.01;
    let half_w = y_post - back.post / 2.0 + 0.002;
    b.block(
        "backrest",
        Point3::new(x_back, 0.0, (z0 + z1) / 2.0),
        Vector3::new(back.plate_t / 2.0, half_w, (z1 - z0) / 2.0),
    );
    b.transform_since(start, &tilt_about_y(Point3::new(x_back, 0.0, p.seat_h), -back.tilt));
    x_back
}
