//! Coordinate normalisation before CPD.
//!
//! CPD's beta (kernel width) and lambda (smoothness) are lengths and weights in
//! the coordinates it runs on. The reference implementations (Myronenko's MATLAB
//! `cpd_normalize`, gadomski's C++ `cpd::Normalization`) centre each cloud on its
//! own centroid and divide by a root-mean-square radius, so that beta = 3 means
//! three cloud radii (nearly affine) rather than three metres (rigid on a chair).
//!
//! - [`Normalization::None`]: run in the input units (metres here).
//! - [`Normalization::Joint`]: one similarity for both clouds (the target's
//!   centroid and RMS radius): the template's offset against the target is kept,
//!   only the units change. Chairlift's default: the template and the observed
//!   chair are both in the world frame standing on z = 0, so their relative
//!   placement is information, while a partial view (no seat underside, no
//!   backrest rear) shifts the target centroid in a way that says nothing
//!   about where the template should go.
//! - [`Normalization::Separate`]: the reference C++ behaviour (`linked = true`):
//!   each cloud on its own centroid, both divided by the larger of the two RMS
//!   radii.

use serde::Serialize;

#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Normalization {
    None,
    Joint,
    Separate,
}

impl std::str::FromStr for Normalization {
    type Err = String;
    fn from_str(s: &str) -> Result<Self, String> {
        match s {
            "none" => Ok(Normalization::None),
            "joint" => Ok(Normalization::Joint),
            "separate" => Ok(Normalization::Separate),
            _ => Err(format!("unknown normalisation {s:?} (expected none, joint or separate)")),
        }
    }
}

/// The similarity `p_norm = (p - mean) / scale` applied to each cloud.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Similarity {
    pub mean: [f64; 3],
    pub scale: f64,
}

impl Similarity {
    pub const IDENTITY: Similarity = Similarity { mean: [0.0; 3], scale: 1.0 };

    pub fn apply(&self, p: &[f64; 3]) -> [f64; 3] {
        [(p[0] - self.mean[0]) / self.scale, (p[1] - self.mean[1]) / self.scale, (p[2] - self.mean[2]) / self.scale]
    }

    pub fn invert(&self, p: &[f64; 3]) -> [f64; 3] {
        [p[0] * self.scale + self.mean[0], p[1] * self.scale + self.mean[1], p[2] * self.scale + self.mean[2]]
    }
}

pub fn centroid(points: &[[f64; 3]]) -> [f64; 3] {
    let mut c = [0.0; 3];
    for p in points {
        for d in 0..3 {
            c[d] += p[d];
        }
    }
    let n = points.len().max(1) as f64;
    [c[0] / n, c[1] / n, c[2] / n]
}

pub fn rms_radius(points: &[[f64; 3]], about: &[f64; 3]) -> f64 {
    let s: f64 = points
        .iter()
        .map(|p| (p[0] - about[0]).powi(2) + (p[1] - about[1]).powi(2) + (p[2] - about[2]).powi(2))
        .sum();
    (s / points.len().max(1) as f64).sqrt()
}

/// The similarities for (template, target) under `mode`. A degenerate cloud
/// (all points equal) gets scale 1 rather than a division by zero.
pub fn normalisation(mode: Normalization, template: &[[f64; 3]], target: &[[f64; 3]]) -> (Similarity, Similarity) {
    let safe = |s: f64| if s > 1e-12 && s.is_finite() { s } else { 1.0 };
    match mode {
        Normalization::None => (Similarity::IDENTITY, Similarity::IDENTITY),
        Normalization::Joint => {
            let mean = centroid(target);
            let s = Similarity { mean, scale: safe(rms_radius(target, &mean)) };
            (s, s)
        }
        Normalization::Separate => {
            let (my, mx) = (centroid(template), centroid(target));
            let scale = safe(rms_radius(template, &my).max(rms_radius(target, &mx)));
            (Similarity { mean: my, scale }, Similarity { mean: mx, scale })
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn round_trip_and_unit_radius() {
        let y = vec![[1.0, 2.0, 3.0], [2.0, 2.0, 3.0], [1.0, 4.0, 3.0]];
        let x = vec![[0.0, 0.0, 0.0], [3.0, 0.0, 0.0], [0.0, 3.0, 1.0], [1.0, 1.0, 5.0]];
        for mode in [Normalization::None, Normalization::Joint, Normalization::Separate] {
            let (sy, sx) = normalisation(mode, &y, &x);
            for p in &x {
                let q = sx.invert(&sx.apply(p));
                assert!((q[0] - p[0]).abs() + (q[1] - p[1]).abs() + (q[2] - p[2]).abs() < 1e-12);
            }
            let xn: Vec<_> = x.iter().map(|p| sx.apply(p)).collect();
            let yn: Vec<_> = y.iter().map(|p| sy.apply(p)).collect();
            match mode {
                Normalization::None => assert_eq!(xn, x),
                Normalization::Joint => {
                    assert!((rms_radius(&xn, &centroid(&xn)) - 1.0).abs() < 1e-12);
                    assert_eq!(sy, sx);
                }
                Normalization::Separate => {
                    let r = rms_radius(&xn, &[0.0; 3]).max(rms_radius(&yn, &[0.0; 3]));
                    assert!((r - 1.0).abs() < 1e-12);
                    assert!(centroid(&yn).iter().all(|c| c.abs() < 1e-12));
                }
            }
        }
    }
}
