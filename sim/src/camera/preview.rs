//! Colourised depth pictures for people (the PNG next to the 16-bit frames).

use perception::depth::DepthFrame;

/// Turbo-like colour map, t in [0, 1] (near = red, far = blue).
pub fn colour(t: f64) -> [u8; 3] {
    // piecewise-linear through red, yellow, green, cyan, blue
    const STOPS: [[f64; 3]; 5] = [
        [0.85, 0.10, 0.10],
        [0.95, 0.80, 0.15],
        [0.25, 0.75, 0.30],
        [0.15, 0.65, 0.85],
        [0.20, 0.20, 0.65],
    ];
    let t = t.clamp(0.0, 1.0) * (STOPS.len() - 1) as f64;
    let i = (t.floor() as usize).min(STOPS.len() - 2);
    let f = t - i as f64;
    let c = |k: usize| ((STOPS[i][k] * (1.0 - f) + STOPS[i + 1][k] * f) * 255.0).round() as u8;
    [c(0), c(1), c(2)]
}

/// The frames side by side, depth colour-mapped over [near, far] m, no return black.
pub fn side_by_side(frames: &[&DepthFrame], near: f64, far: f64) -> image::RgbImage {
    let w: u32 = frames.iter().map(|f| f.width).sum::<u32>() + 8 * (frames.len() as u32).saturating_sub(1);
    let h = frames.iter().map(|f| f.height).max().unwrap_or(0);
    let mut img = image::RgbImage::from_pixel(w, h, image::Rgb([255, 255, 255]));
    let mut x0 = 0;
    for f in frames {
        for v in 0..f.height {
            for u in 0..f.width {
                let px = match f.depth_m(u, v) {
                    Some(z) => colour((z - near) / (far - near)),
                    None => [0, 0, 0],
                };
                img.put_pixel(x0 + u, v, image::Rgb(px));
            }
        }
        x0 += f.width + 8;
    }
    img
}
