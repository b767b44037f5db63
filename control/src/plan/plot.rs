//! A picture of a dual-arm plan: joint positions (top) and joint speeds as a
//! fraction of their limits (bottom) over time, segment boundaries in grey.
//! Arm a solid colours, arm b the same colours darker.

use super::dual_plan::DualTrajectory;
use crate::kinematics::UR10_LIMITS;
use image::{Rgb, RgbImage};
use std::path::Path;

const W: u32 = 1200;
const H: u32 = 700;
const COLORS: [[u8; 3]; 6] = [[230, 25, 75], [60, 180, 75], [0, 130, 200], [245, 130, 48], [145, 30, 180], [70, 200, 200]];

fn line(img: &mut RgbImage, x0: f64, y0: f64, x1: f64, y1: f64, c: Rgb<u8>) {
    let n = ((x1 - x0).abs().max((y1 - y0).abs()).ceil() as usize).max(1);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
        if x >= 0.0 && y >= 0.0 && (x as u32) < W && (y as u32) < H {
            img.put_pixel(x as u32, y as u32, c);
        }
    }
}

/// Render the streamed setpoints of `t` to a PNG at `path` (written to a temporary
/// file first, then renamed, so no half-written picture is left behind).
pub fn write_plan_png(t: &DualTrajectory, path: &Path) -> Result<(), String> {
    let mut img = RgbImage::from_pixel(W, H, Rgb([255, 255, 255]));
    let total = t.total_ticks().max(1);
    let (top, mid, bottom) = (20.0, H as f64 / 2.0, H as f64 - 20.0);
    let x_of = |k: u64| 40.0 + (W as f64 - 60.0) * k as f64 / total as f64;
    // Position range over the whole plan.
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut samples = Vec::with_capacity(total as usize + 1);
    let mut s = stream_core::Streamer::new(t.clone(), u64::MAX).ok_or("empty plan")?;
    for _ in 0..=total {
        let sp = s.next_setpoint();
        for v in sp.q {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        samples.push(sp);
    }
    let span = (hi - lo).max(1e-6);
    let y_pos = |v: f64| mid - 10.0 - (mid - 10.0 - top) * (v - lo) / span;
    let y_spd = |f: f64| bottom - (bottom - mid - 10.0) * f.min(1.0);
    let grey = Rgb([190, 190, 190]);
    for seg in t.segments() {
        line(&mut img, x_of(seg.start), top, x_of(seg.start), bottom, grey);
    }
    line(&mut img, 40.0, y_spd(1.0), W as f64 - 20.0, y_spd(1.0), grey);
    line(&mut img, 40.0, y_spd(0.0), W as f64 - 20.0, y_spd(0.0), grey);
    for j in 0..12 {
        let base = COLORS[j % 6];
        let c = if j < 6 { Rgb(base) } else { Rgb([base[0] / 2, base[1] / 2, base[2] / 2]) };
        for w in samples.windows(2) {
            let (a, b) = (&w[0], &w[1]);
            line(&mut img, x_of(a.seq), y_pos(a.q[j]), x_of(b.seq), y_pos(b.q[j]), c);
            let lim = UR10_LIMITS.velocity[j % 6];
            line(&mut img, x_of(a.seq), y_spd(a.qd[j].abs() / lim), x_of(b.seq), y_spd(b.qd[j].abs() / lim), c);
        }
    }
    let tmp = path.with_extension("png.tmp");
    img.save_with_format(&tmp, image::ImageFormat::Png).map_err(|e| format!("{}: {e}", tmp.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(())
}
