//! A picture of what the pipeline did: the voxelised points seen from each
//! camera, coloured by their fate (outlier, ground, unclustered, other cluster,
//! object), splatted with a z-buffer.

use nalgebra::Point3;

use super::{PointFate, Segmentation, View};

pub fn fate_colour(f: PointFate) -> [u8; 3] {
    match f {
        PointFate::Outlier => [220, 30, 30],
        PointFate::Ground => [185, 185, 185],
        PointFate::Unclustered => [245, 160, 20],
        PointFate::OtherCluster => [40, 90, 220],
        PointFate::Object => [30, 170, 60],
    }
}

/// One panel per view, side by side, each at the view's own intrinsics.
pub fn fate_picture(seg: &Segmentation, views: &[View]) -> image::RgbImage {
    let gap = 8;
    let w: u32 = views.iter().map(|v| v.intrinsics.width).sum::<u32>() + gap * (views.len() as u32).saturating_sub(1);
    let h = views.iter().map(|v| v.intrinsics.height).max().unwrap_or(1);
    let mut img = image::RgbImage::from_pixel(w.max(1), h, image::Rgb([255, 255, 255]));
    let mut x0 = 0;
    for view in views {
        let intr = &view.intrinsics;
        let (vw, vh) = (intr.width as i64, intr.height as i64);
        let X_CW = view.X_WC.inverse();
        let mut zbuf = vec![f64::INFINITY; (vw * vh) as usize];
        // Background black where the camera had no point at all.
        for v in 0..vh {
            for u in 0..vw {
                img.put_pixel(x0 + u as u32, v as u32, image::Rgb([25, 25, 25]));
            }
        }
        // Splat radius: a voxel's footprint at that depth, at least one pixel.
        let voxel = seg.voxel_size;
        for (p, &fate) in seg.voxelised.iter().zip(&seg.fate) {
            let p_C: Point3<f64> = X_CW * p;
            if p_C.z <= 0.05 {
                continue;
            }
            let (u, v) = intr.project(&p_C);
            let r = ((intr.fx * voxel / p_C.z) * 0.5).ceil().max(1.0) as i64;
            let (u, v) = (u.round() as i64, v.round() as i64);
            for dv in -r..=r {
                for du in -r..=r {
                    let (uu, vv) = (u + du, v + dv);
                    if uu < 0 || vv < 0 || uu >= vw || vv >= vh {
                        continue;
                    }
                    let i = (vv * vw + uu) as usize;
                    if p_C.z < zbuf[i] {
                        zbuf[i] = p_C.z;
                        img.put_pixel(x0 + uu as u32, vv as u32, image::Rgb(fate_colour(fate)));
                    }
                }
            }
        }
        x0 += intr.width + gap;
    }
    img
}
