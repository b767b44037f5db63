//! Arched chair: four legs and a backrest bent into an arc (in plan, wrapping
//! around the sitter) whose top edge is itself arched, built from thin cuboid
//! segments — the shape the paper's single-template method failed on.
//!
//! Ranges: four-leg base as dining; arc radius 0.26-0.45 m (smaller = more bent),
//! 15-21 segments 15-25 mm thick; band from 0.10-0.20 m above the seat to an edge
//! height rising to the middle (arch rise 0.06-0.16 m), top 0.78-1.05 m; tilt 0-10°.

use super::builder::{frame_z_along, tilt_about_y, Builder};
use super::four_legs::{draw_seat_and_legs, FourLegParams};
use nalgebra::{Point3, Vector3};

pub(crate) fn build(b: &mut Builder) {
    let p = FourLegParams::draw(b);
    let legs = draw_seat_and_legs(b, &p);
    let radius = b.u(0.26, 0.45);
    let n = b.int(15, 21);
    let thick = b.u(0.015, 0.025);
    let band_lo = p.seat_h + b.u(0.10, 0.20);
    let overall = b.u(0.78, 1.05);
    let rise = b.u(0.06, 0.16).min(overall - band_lo - 0.1);
    let tilt = b.deg(0.0, 10.0);
    let top_mid = p.seat_h + (overall - p.seat_h) / tilt.cos();
    let top_edge = top_mid - rise;

    let x_back = legs.tops[2].x;
    let y_post = legs.tops[2].y;
    let post = p.leg.min(0.04);
    // Arc through both posts, bulging back: centre at +x of the posts.
    let half_angle = (y_post / radius).clamp(-1.0, 1.0).asin();
    let x_centre = x_back + radius * half_angle.cos();
    let start = b.parts.len();
    for (name, y) in [("back_post_left", y_post), ("back_post_right", -y_post)] {
        b.beam(
            name,
            Point3::new(x_back, y, p.seat_h - 0.002),
            Point3::new(x_back, y, top_edge - 0.01),
            post / 2.0,
            post / 2.0,
            Vector3::x(),
        );
    }
    let step = 2.0 * half_angle / n as f64;
    // Segment width: chord plus a little, so neighbours overlap on the inside.
    let seg_w = 2.0 * radius * (step / 2.0).sin() + thick * step.abs() + 0.002;
    for i in 0..n {
        let a = -half_angle + step * (i as f64 + 0.5);
        let u = a / half_angle; // -1 .. 1 across the band
        let top = top_edge + rise * (1.0 - u * u);
        // Segment centre on the arc (outer face flush with the radius).
        let c = Point3::new(x_centre - (radius - thick / 2.0) * a.cos(), (radius - thick / 2.0) * a.sin(), (band_lo + top) / 2.0);
        let inward = Vector3::new(a.cos(), -a.sin(), 0.0);
        let rot = frame_z_along(Vector3::z(), inward);
        b.cuboid(format!("back_segment_{i}"), c, Vector3::new(thick / 2.0, seg_w / 2.0, (top - band_lo) / 2.0), rot);
    }
    b.transform_since(start, &tilt_about_y(Point3::new(x_back, 0.0, p.seat_h), -tilt));
}
