//! `--png` pictures: the chair with its best dual grasps as blue cylinders along
//! each TCP's approach axis z (like the paper's Fig. 6) next to a bar chart of
//! the sampling outcomes (like its Fig. 7: accepted green, rejected by
//! constraints orange, by collision red, by the closing simulation grey).

use std::path::Path;

use image::{Rgb, RgbImage};
use nalgebra::{Isometry3, Point3};

use crate::database::Template;

/// Cylinder mesh of `radius` from `a` to `b` (12 sides, capped).
pub fn cylinder_mesh(a: Point3<f64>, b: Point3<f64>, radius: f64) -> geometry::TriMesh {
    geometry::chair::cylinder_between(a, b, radius, 12)
}

/// Blue cylinder along the approach axis of a TCP, ending at the TCP.
fn grasp_marker(X_WG: &Isometry3<f64>) -> geometry::TriMesh {
    let tip = X_WG * Point3::origin();
    let back = X_WG * Point3::new(0.0, 0.0, -0.15);
    cylinder_mesh(back, tip, 0.008)
}

fn fill_rect(img: &mut RgbImage, x0: u32, y0: u32, x1: u32, y1: u32, c: [u8; 3]) {
    for y in y0.min(img.height())..y1.min(img.height()) {
        for x in x0.min(img.width())..x1.min(img.width()) {
            img.put_pixel(x, y, Rgb(c));
        }
    }
}

/// A detection drawn like a template ([`render_template_png`]): the
/// reconstruction (the template mesh warped onto the observed chair, without
/// its absent parts) with `grasps`, under `name`.
pub fn render_detection_png(template: &Template, r: &crate::detect::DetectResult, name: String, grasps: Vec<crate::synthesis::DualGrasp>, best: usize, path: &Path) -> Result<(), String> {
    let shown = Template {
        name,
        mesh: crate::database::StoredMesh { vertices: r.reconstruction.vertices.clone(), triangles: r.reconstruction.triangles.clone() },
        grasps,
        ..template.clone()
    };
    render_template_png(&shown, best, path)
}

/// Draw the picture of a template; `best` grasps are drawn (all if fewer).
pub fn render_template_png(template: &Template, best: usize, path: &Path) -> Result<(), String> {
    let chair = geometry::TriMesh { vertices: template.mesh.vertices.clone(), triangles: template.mesh.triangles.clone() };
    let markers: Vec<geometry::TriMesh> =
        template.grasps.iter().take(best).flat_map(|g| g.arms.iter().map(|a| grasp_marker(&a.X_WG))).collect();
    let mut layers = vec![geometry::render::Layer { mesh: &chair, colour: [205, 190, 170] }];
    for (k, m) in markers.iter().enumerate() {
        // the best dual grasp darkest
        let c = if k < 2 { [20, 40, 200] } else { [70, 120, 235] };
        layers.push(geometry::render::Layer { mesh: m, colour: c });
    }
    let opts = geometry::render::RenderOptions { width: 480, height: 480, ..Default::default() };
    let scene = geometry::render::render(&layers, &opts).map_err(|e| format!("{}: {e}", path.display()))?;
    let chart_w = 240;
    let mut img = RgbImage::from_pixel(scene.width() + chart_w, scene.height(), Rgb(opts.background));
    image::imageops::replace(&mut img, &scene, 0, 0);
    // bar chart, bars scaled to the number of samples
    let c = &template.counts;
    let bars = [
        (c.accepted, [60, 170, 80]),
        (c.rejected_constraints, [240, 150, 40]),
        (c.rejected_collision, [210, 50, 50]),
        (c.rejected_simulation, [150, 150, 150]),
    ];
    let (top, bottom) = (40u32, scene.height() - 40);
    let total = c.samples.max(1) as f64;
    let x0 = scene.width() + 20;
    fill_rect(&mut img, x0 - 4, bottom, x0 + 4 * 50, bottom + 2, [40, 40, 40]);
    for (k, (n, colour)) in bars.iter().enumerate() {
        let h = ((bottom - top) as f64 * *n as f64 / total).round() as u32;
        let x = x0 + k as u32 * 50;
        fill_rect(&mut img, x, bottom - h, x + 36, bottom, *colour);
    }
    let tmp = path.with_file_name(format!(".{}.tmp-{}.png", path.file_name().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default(), std::process::id()));
    img.save_with_format(&tmp, image::ImageFormat::Png).map_err(|e| format!("{}: cannot write the PNG: {e}", path.display()))?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("{}: cannot write the PNG: {e}", path.display())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cylinder_is_closed_and_has_the_right_volume() {
        let m = cylinder_mesh(Point3::origin(), Point3::new(0.0, 0.0, 2.0), 1.0);
        // 12-gon prism: area of the polygon * height = 12 * sin(30°) / 2 * 2 = 6
        let vol: f64 = m
            .triangles
            .iter()
            .map(|t| {
                let [a, b, c] = t.map(|i| m.vertices[i as usize].coords);
                a.dot(&b.cross(&c)) / 6.0
            })
            .sum();
        assert!((vol.abs() - 6.0).abs() < 1e-9, "volume {vol}");
    }
}
