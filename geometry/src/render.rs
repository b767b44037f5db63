//! Pictures of meshes: a small z-buffer rasteriser with Lambert shading from a key
//! and a fill light, a soft floor shadow and dark outlines at depth and crease
//! edges, rendered at 2× and box-filtered down. Used for the README pictures of
//! the chairs and for `--png` outputs.
//!
//! The camera is a perspective camera on a sphere around the mesh's bounding box
//! centre, given by azimuth (from +x toward +y) and elevation; the image is
//! fitted to the projected bounding box.

use crate::TriMesh;
use image::{Rgb, RgbImage};
use nalgebra::{Point3, Vector3};
use std::path::Path;

#[derive(Debug, Clone)]
pub struct RenderOptions {
    pub width: u32,
    pub height: u32,
    /// Camera azimuth and elevation (degrees); the default is a 3/4 view from the
    /// front right and above.
    pub azimuth_deg: f64,
    pub elevation_deg: f64,
    pub background: [u8; 3],
    /// Draw the floor shadow (for meshes standing on z = 0).
    pub floor_shadow: bool,
}

impl Default for RenderOptions {
    fn default() -> Self {
        RenderOptions {
            width: 400,
            height: 400,
            azimuth_deg: -38.0,
            elevation_deg: 24.0,
            background: [246, 246, 242],
            floor_shadow: true,
        }
    }
}

#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    #[error("{name}: nothing to draw (mesh without triangles)")]
    Empty { name: String },
    #[error("{name}: image size {width}x{height} must be 16..=8192 pixels a side")]
    Size { name: String, width: u32, height: u32 },
    #[error("{name}: cannot write the PNG: {message}")]
    Write { name: String, message: String },
}

/// One coloured mesh of a scene.
pub struct Layer<'a> {
    pub mesh: &'a TriMesh,
    pub colour: [u8; 3],
}

struct Camera {
    eye: Point3<f64>,
    right: Vector3<f64>,
    up: Vector3<f64>,
    fwd: Vector3<f64>,
    focal: f64,
    cx: f64,
    cy: f64,
}

impl Camera {
    /// Screen position (pixels) and depth along the view direction.
    fn project(&self, p: &Point3<f64>) -> (f64, f64, f64) {
        let d = p - self.eye;
        let z = d.dot(&self.fwd);
        let x = d.dot(&self.right) / z;
        let y = d.dot(&self.up) / z;
        (self.cx + self.focal * x, self.cy - self.focal * y, z)
    }
}

/// Renders the layers to an RGB image.
pub fn render(layers: &[Layer], opts: &RenderOptions) -> Result<RgbImage, RenderError> {
    let name = "<render>".to_string();
    if !(16..=8192).contains(&opts.width) || !(16..=8192).contains(&opts.height) {
        return Err(RenderError::Size { name, width: opts.width, height: opts.height });
    }
    let all: Vec<Point3<f64>> = layers.iter().flat_map(|l| l.mesh.vertices.iter().copied()).collect();
    if layers.iter().all(|l| l.mesh.triangles.is_empty()) {
        return Err(RenderError::Empty { name });
    }
    let ss = 2u32;
    let (w, h) = (opts.width * ss, opts.height * ss);
    let (lo, hi) = crate::mesh::aabb_of(&all);
    let radius = ((hi - lo).norm() / 2.0).max(1e-9);
    let light = light_dir();
    let cam = fit_camera(&lo, &hi, opts, w, h, &light);
    let eye = cam.eye;
    let n_px = (w * h) as usize;
    let mut depth = vec![f64::INFINITY; n_px];
    let mut colour = vec![[0f64; 3]; n_px];
    let mut normal_buf = vec![Vector3::zeros(); n_px];
    let mut shadow = vec![false; n_px];

    if opts.floor_shadow {
        for l in layers {
            for t in 0..l.mesh.triangles.len() {
                let tri = l.mesh.triangle(t).map(|p| cam.project(&shadow_point(&p, &light, lo.z)));
                raster(&tri, w, h, |i, _| shadow[i] = true);
            }
        }
    }
    let fill = Vector3::new(-0.6, -0.5, 0.3).normalize();
    for l in layers {
        let base = l.colour.map(|c| (c as f64 / 255.0).powf(2.2));
        for t in 0..l.mesh.triangles.len() {
            let corners = l.mesh.triangle(t);
            let cross = l.mesh.face_cross(t);
            if cross.norm() == 0.0 {
                continue;
            }
            let mut n = cross.normalize();
            // Two-sided: face the camera (winding is not trusted).
            if n.dot(&(eye - corners[0])) < 0.0 {
                n = -n;
            }
            let shade = 0.18 + 0.72 * n.dot(&light).max(0.0) + 0.22 * n.dot(&fill).max(0.0);
            let rgb = base.map(|c| c * shade);
            let tri = corners.map(|p| cam.project(&p));
            if tri.iter().any(|v| v.2 <= 0.0) {
                continue;
            }
            raster(&tri, w, h, |i, z| {
                if z < depth[i] {
                    depth[i] = z;
                    colour[i] = rgb;
                    normal_buf[i] = n;
                }
            });
        }
    }
    // Outlines: depth jumps and creases, on the supersampled grid.
    let bg = opts.background.map(|c| (c as f64 / 255.0).powf(2.2));
    let mut lin = vec![[0f64; 3]; n_px];
    for y in 0..h {
        for x in 0..w {
            let i = (y * w + x) as usize;
            let mut c = if depth[i].is_finite() { colour[i] } else if shadow[i] { bg.map(|v| v * 0.55) } else { bg };
            if depth[i].is_finite() {
                let mut edge = false;
                for (dx, dy) in [(1i64, 0i64), (0, 1), (-1, 0), (0, -1)] {
                    let (xx, yy) = (x as i64 + dx, y as i64 + dy);
                    if xx < 0 || yy < 0 || xx >= w as i64 || yy >= h as i64 {
                        continue;
                    }
                    let j = (yy as u32 * w + xx as u32) as usize;
                    if !depth[j].is_finite() {
                        edge = true;
                    } else if (depth[j] - depth[i]).abs() > 0.02 * radius
                        || normal_buf[j].dot(&normal_buf[i]) < 0.9
                    {
                        edge = depth[i] <= depth[j] || edge;
                    }
                }
                if edge {
                    c = c.map(|v| v * 0.25);
                }
            }
            lin[i] = c;
        }
    }
    Ok(downsample(&lin, opts.width, opts.height, ss))
}

fn light_dir() -> Vector3<f64> {
    Vector3::new(0.35, 0.55, 1.0).normalize()
}

/// The camera of the options' view, fitted so that the box (and its floor
/// shadow) fills the image.
fn fit_camera(lo: &Point3<f64>, hi: &Point3<f64>, opts: &RenderOptions, w: u32, h: u32, light: &Vector3<f64>) -> Camera {
    let centre = nalgebra::center(lo, hi);
    let radius = ((hi - lo).norm() / 2.0).max(1e-9);
    let (az, el) = (opts.azimuth_deg.to_radians(), opts.elevation_deg.to_radians());
    let view_dir = Vector3::new(el.cos() * az.cos(), el.cos() * az.sin(), el.sin());
    let eye = centre + view_dir * radius * 3.5;
    let fwd = -view_dir;
    let right = fwd.cross(&Vector3::z()).normalize();
    let up = right.cross(&fwd);
    let mut cam = Camera { eye, right, up, fwd, focal: 1.0, cx: 0.0, cy: 0.0 };
    // Fit the projected bounding box (and its floor shadow area) into the image.
    let mut fit_pts: Vec<Point3<f64>> = (0..8)
        .map(|i| Point3::new(
            if i & 1 == 0 { lo.x } else { hi.x },
            if i & 2 == 0 { lo.y } else { hi.y },
            if i & 4 == 0 { lo.z } else { hi.z },
        ))
        .collect();
    if opts.floor_shadow {
        let extra: Vec<_> = fit_pts.iter().map(|p| shadow_point(p, light, lo.z)).collect();
        fit_pts.extend(extra);
    }
    let proj: Vec<(f64, f64, f64)> = fit_pts.iter().map(|p| cam.project(p)).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y, _) in &proj {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let margin = 0.06;
    let scale = ((w as f64 * (1.0 - 2.0 * margin)) / (x1 - x0)).min((h as f64 * (1.0 - 2.0 * margin)) / (y1 - y0));
    cam.focal = scale;
    cam.cx = w as f64 / 2.0 - scale * (x0 + x1) / 2.0;
    cam.cy = h as f64 / 2.0 - scale * (y0 + y1) / 2.0;

    cam
}

/// Renders and writes a PNG (atomically).
pub fn render_png(layers: &[Layer], path: impl AsRef<Path>, opts: &RenderOptions) -> Result<(), RenderError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let img = render(layers, opts).map_err(|e| rename(e, &name))?;
    write_png(&img, path, &name)
}

/// One coloured point set of a scene; with normals, points are shaded by them
/// and points whose normal faces away from the camera are drawn darker and
/// tinted red (on a correctly oriented cloud those are only seen through gaps).
pub struct PointLayer<'a> {
    pub points: &'a [Point3<f64>],
    pub normals: Option<&'a [Vector3<f64>]>,
    pub colour: [u8; 3],
    /// Disc radius in output pixels.
    pub radius_px: f64,
}

/// Renders point sets as shaded discs (z-buffered), same camera as [`render`].
pub fn render_points(layers: &[PointLayer], opts: &RenderOptions) -> Result<RgbImage, RenderError> {
    let name = "<render>".to_string();
    if !(16..=8192).contains(&opts.width) || !(16..=8192).contains(&opts.height) {
        return Err(RenderError::Size { name, width: opts.width, height: opts.height });
    }
    let all: Vec<Point3<f64>> = layers.iter().flat_map(|l| l.points.iter().copied()).filter(|p| p.iter().all(|c| c.is_finite())).collect();
    if all.is_empty() {
        return Err(RenderError::Empty { name });
    }
    let ss = 2u32;
    let (w, h) = (opts.width * ss, opts.height * ss);
    let (lo, hi) = crate::mesh::aabb_of(&all);
    let light = light_dir();
    let cam = fit_camera(&lo, &hi, opts, w, h, &light);
    let n_px = (w * h) as usize;
    let mut depth = vec![f64::INFINITY; n_px];
    let mut colour = vec![[0f64; 3]; n_px];
    let mut shadow = vec![false; n_px];
    let fill = Vector3::new(-0.6, -0.5, 0.3).normalize();
    let splat = |x: f64, y: f64, r: f64, mut f: Box<dyn FnMut(usize) + '_>| {
        let (x0, x1) = ((x - r).floor().max(0.0) as i64, (x + r).ceil().min(w as f64 - 1.0) as i64);
        let (y0, y1) = ((y - r).floor().max(0.0) as i64, (y + r).ceil().min(h as f64 - 1.0) as i64);
        for py in y0..=y1 {
            for px in x0..=x1 {
                let (dx, dy) = (px as f64 + 0.5 - x, py as f64 + 0.5 - y);
                if dx * dx + dy * dy <= r * r {
                    f((py as u32 * w + px as u32) as usize);
                }
            }
        }
    };
    for l in layers {
        let r = (l.radius_px * ss as f64).max(0.5);
        if opts.floor_shadow {
            for p in l.points.iter().filter(|p| p.iter().all(|c| c.is_finite())) {
                let (x, y, z) = cam.project(&shadow_point(p, &light, lo.z));
                if z > 0.0 {
                    splat(x, y, r, Box::new(|i| shadow[i] = true));
                }
            }
        }
        let base = l.colour.map(|c| (c as f64 / 255.0).powf(2.2));
        for (k, p) in l.points.iter().enumerate() {
            if !p.iter().all(|c| c.is_finite()) {
                continue;
            }
            let (x, y, z) = cam.project(p);
            if z <= 0.0 {
                continue;
            }
            let rgb = match l.normals.and_then(|ns| ns.get(k)) {
                Some(n) => {
                    let facing = n.dot(&(cam.eye - p)) >= 0.0;
                    let shade = 0.22 + 0.68 * n.dot(&light).abs() + 0.2 * n.dot(&fill).abs();
                    if facing {
                        base.map(|c| c * shade)
                    } else {
                        [0.35 * shade, 0.05 * shade, 0.05 * shade]
                    }
                }
                None => base,
            };
            let (depth, colour) = (&mut depth, &mut colour);
            splat(x, y, r, Box::new(move |i| {
                if z < depth[i] {
                    depth[i] = z;
                    colour[i] = rgb;
                }
            }));
        }
    }
    let bg = opts.background.map(|c| (c as f64 / 255.0).powf(2.2));
    let lin: Vec<[f64; 3]> = (0..n_px)
        .map(|i| if depth[i].is_finite() { colour[i] } else if shadow[i] { bg.map(|v| v * 0.6) } else { bg })
        .collect();
    Ok(downsample(&lin, opts.width, opts.height, ss))
}

/// Writes [`render_points`] as a PNG (atomically).
pub fn render_points_png(layers: &[PointLayer], path: impl AsRef<Path>, opts: &RenderOptions) -> Result<(), RenderError> {
    let path = path.as_ref();
    let name = path.display().to_string();
    let img = render_points(layers, opts).map_err(|e| rename(e, &name))?;
    write_png(&img, path, &name)
}

fn rename(e: RenderError, name: &str) -> RenderError {
    match e {
        RenderError::Empty { .. } => RenderError::Empty { name: name.into() },
        RenderError::Size { width, height, .. } => RenderError::Size { name: name.into(), width, height },
        other => other,
    }
}

fn write_png(img: &RgbImage, path: &Path, name: &str) -> Result<(), RenderError> {
    let werr = |message: String| RenderError::Write { name: name.into(), message };
    crate::atomic::write_atomically(path, |e| werr(e.to_string()), |w| {
        img.write_to(w, image::ImageFormat::Png).map_err(|e| werr(e.to_string()))
    })
}

/// Box filter of the supersampled linear-light buffer, back to sRGB-ish gamma.
fn downsample(lin: &[[f64; 3]], width: u32, height: u32, ss: u32) -> RgbImage {
    let w = width * ss;
    let mut img = RgbImage::new(width, height);
    for y in 0..height {
        for x in 0..width {
            let mut acc = [0f64; 3];
            for sy in 0..ss {
                for sx in 0..ss {
                    let i = ((y * ss + sy) * w + x * ss + sx) as usize;
                    for k in 0..3 {
                        acc[k] += lin[i][k];
                    }
                }
            }
            let px = acc.map(|v| ((v / (ss * ss) as f64).clamp(0.0, 1.0).powf(1.0 / 2.2) * 255.0).round() as u8);
            img.put_pixel(x, y, Rgb(px));
        }
    }
    img
}

/// Where a point's shadow falls on the floor z = `floor` for light from `light`.
fn shadow_point(p: &Point3<f64>, light: &Vector3<f64>, floor: f64) -> Point3<f64> {
    let t = (p.z - floor) / light.z;
    Point3::new(p.x - light.x * t, p.y - light.y * t, floor)
}

/// Calls `plot(pixel index, depth)` for pixel centres inside the projected triangle.
fn raster(tri: &[(f64, f64, f64); 3], w: u32, h: u32, mut plot: impl FnMut(usize, f64)) {
    let [(ax, ay, az), (bx, by, bz), (cx, cy, cz)] = *tri;
    let area = (bx - ax) * (cy - ay) - (by - ay) * (cx - ax);
    if area.abs() < 1e-12 {
        return;
    }
    let xmin = ax.min(bx).min(cx).floor().max(0.0) as i64;
    let xmax = ax.max(bx).max(cx).ceil().min(w as f64 - 1.0) as i64;
    let ymin = ay.min(by).min(cy).floor().max(0.0) as i64;
    let ymax = ay.max(by).max(cy).ceil().min(h as f64 - 1.0) as i64;
    for y in ymin..=ymax {
        for x in xmin..=xmax {
            let (px, py) = (x as f64 + 0.5, y as f64 + 0.5);
            let w0 = ((bx - px) * (cy - py) - (by - py) * (cx - px)) / area;
            let w1 = ((cx - px) * (ay - py) - (cy - py) * (ax - px)) / area;
            let w2 = 1.0 - w0 - w1;
            if w0 < 0.0 || w1 < 0.0 || w2 < 0.0 {
                continue;
            }
            let z = w0 * az + w1 * bz + w2 * cz;
            plot((y as u32 * w + x as u32) as usize, z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::chair::{Chair, ChairKind};

    #[test]
    fn chair_fills_the_middle_and_leaves_the_corners() {
        let c = Chair::generate(ChairKind::Dining, 0);
        let m = c.mesh();
        let opts = RenderOptions { width: 64, height: 64, floor_shadow: false, ..Default::default() };
        let img = render(&[Layer { mesh: &m, colour: [200, 100, 50] }], &opts).unwrap();
        let bg = Rgb(opts.background);
        assert_eq!(*img.get_pixel(0, 0), bg);
        assert_eq!(*img.get_pixel(63, 63), bg);
        let drawn = img.pixels().filter(|p| **p != bg).count();
        assert!(drawn > 64 * 64 / 10 && drawn < 64 * 64 * 3 / 4, "{drawn}");
        // The seat is lit from above: its colour keeps the hue of the layer (red > blue).
        let centre = img.get_pixel(32, 34);
        assert!(centre[0] > centre[2], "{centre:?}");
    }

    #[test]
    fn points_render_and_bad_sizes_are_refused() {
        let m = Chair::generate(ChairKind::Stool, 0).mesh();
        let cloud = crate::sampling::sample_surface(&m, 3000, 1);
        let layer = PointLayer { points: &cloud.points, normals: cloud.normals.as_deref(), colour: [60, 120, 200], radius_px: 1.5 };
        let opts = RenderOptions { width: 64, height: 64, ..Default::default() };
        let img = render_points(&[layer], &opts).unwrap();
        let bg = Rgb(opts.background);
        assert!(img.pixels().filter(|p| **p != bg).count() > 300);
        let bad = RenderOptions { width: 4, ..opts.clone() };
        assert!(matches!(render(&[Layer { mesh: &m, colour: [0, 0, 0] }], &bad), Err(RenderError::Size { .. })));
        assert!(matches!(render(&[], &opts), Err(RenderError::Empty { .. })));
    }
}
