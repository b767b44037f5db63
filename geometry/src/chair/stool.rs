//! Stool: round or square seat on three or four splayed legs, optional
//! stretchers, no backrest. Its overall height is its seat height.
//!
//! Ranges: seat top 0.42-0.50 m; round seat radius 0.15-0.20 m or square 0.30-0.38
//! m, 30-45 mm thick; legs 24-40 mm, splay 4-12°, tops at 55-75 % of the seat's
//! half size; stretchers (60 %) 0.15-0.25 m high.

use super::builder::Builder;
use nalgebra::{Point3, Vector3};
use std::f64::consts::PI;

pub(crate) fn build(b: &mut Builder) {
    let seat_h = b.u(0.42, 0.50);
    let seat_t = b.u(0.03, 0.045);
    let round = b.chance(0.5);
    let half = if round { b.u(0.15, 0.20) } else { b.u(0.15, 0.19) };
    let n = if b.chance(0.5) { 3 } else { 4 };
    let leg = b.u(0.024, 0.04);
    let round_legs = b.chance(0.6);
    let splay = b.deg(4.0, 12.0);
    let r_top = half * b.u(0.55, 0.75);
    let phase = if n == 4 { PI / 4.0 } else { 0.0 };
    b.seat_height = seat_h;
    let zc = seat_h - seat_t / 2.0;
    if round {
        b.rod("seat", Point3::new(0.0, 0.0, zc - seat_t / 2.0), Point3::new(0.0, 0.0, zc + seat_t / 2.0), half);
    } else {
        b.block("seat", Point3::new(0.0, 0.0, zc), Vector3::new(half, half, seat_t / 2.0));
    }
    let under = seat_h - seat_t;
    let mut tops = Vec::new();
    let mut feet = Vec::new();
    for i in 0..n {
        let a = phase + 2.0 * PI * i as f64 / n as f64;
        let dir = Vector3::new(a.cos(), a.sin(), 0.0);
        let top = Point3::new(0.0, 0.0, under) + dir * r_top;
        let foot = Point3::new(0.0, 0.0, 0.0) + dir * (r_top + under * splay.tan());
        let axis = (top - foot).normalize();
        let top_in = top + axis * (leg / 2.0 * splay.tan() + 0.002);
        if round_legs {
            b.rod(format!("leg_{i}"), foot, top_in, leg / 2.0);
        } else {
            b.beam(format!("leg_{i}"), foot, top_in, leg / 2.0, leg / 2.0, dir);
        }
        tops.push(top);
        feet.push(foot);
    }
    if b.chance(0.6) {
        let z = b.u(0.15, 0.25);
        let bar = leg * 0.35;
        let at = |i: usize| feet[i] + (tops[i] - feet[i]) * (z / under);
        for i in 0..n {
            let (p, q) = (at(i), at((i + 1) % n));
            let d = (q - p).normalize();
            b.rod(format!("stretcher_{i}"), p + d * (0.3 * leg), q - d * (0.3 * leg), bar);
        }
    }
}
