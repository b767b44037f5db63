//! Rendering depth frames by ray casting, one ray per pixel centre.

use nalgebra::{Isometry3, Point3};
use parry3d_f64::query::Ray;
use perception::depth::{depth_to_cloud, CameraInfo, DepthFrame};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};
use rayon::prelude::*;

use super::KinectModel;
use crate::scene::Scene;

/// One camera's output: its description, depth frame and world-frame cloud.
pub struct RenderedCamera {
    pub info: CameraInfo,
    pub depth: DepthFrame,
    pub cloud: geometry::PointCloud,
}

/// Depth frame of `scene` seen from `X_WC`. Row v draws its noise from a ChaCha8
/// stream chosen by (`seed`, `camera`, v), so any thread count gives the same frame.
pub fn render_depth(scene: &Scene, model: &KinectModel, X_WC: &Isometry3<f64>, seed: u64, camera: u32) -> DepthFrame {
    let intr = model.intrinsics;
    let (w, h) = (intr.width as usize, intr.height as usize);
    let origin = Point3::from(X_WC.translation.vector);
    // Rays scaled to unit camera z: the time of impact is the depth itself.
    let max_toi = model.max_depth * 1.2;
    let mut depth_mm = vec![0u16; w * h];
    depth_mm.par_chunks_mut(w).enumerate().for_each(|(v, row)| {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        rng.set_stream(((camera as u64) << 32) | v as u64);
        for (u, out) in row.iter_mut().enumerate() {
            let dir = X_WC.rotation * intr.pixel_ray(u as f64, v as f64);
            let ray = Ray::new(origin, dir);
            // One draw per pixel whether or not it hits: the stream stays aligned.
            let gauss: f64 = StandardNormal.sample(&mut rng);
            if let Some(hit) = scene.cast(&ray, max_toi) {
                let cos_incidence = hit.normal.dot(&dir).abs() / dir.norm();
                *out = model.measure(hit.toi, cos_incidence, gauss);
            }
        }
    });
    DepthFrame { width: intr.width, height: intr.height, depth_mm }
}

/// Renders every camera: cam0, cam1, ... for the poses given.
pub fn render_scene(scene: &Scene, model: &KinectModel, poses: &[Isometry3<f64>], seed: u64) -> Vec<RenderedCamera> {
    poses
        .iter()
        .enumerate()
        .map(|(i, X_WC)| {
            let depth = render_depth(scene, model, X_WC, seed, i as u32);
            let cloud = depth_to_cloud(&depth, &model.intrinsics, X_WC).expect("frame made for these intrinsics");
            let info = CameraInfo::new(&format!("cam{i}"), model.intrinsics, model.min_depth, model.max_depth, X_WC);
            RenderedCamera { info, depth, cloud }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use geometry::TriMesh;
    use nalgebra::{Point3, Vector3};
    use perception::depth::look_at;

    /// A box [x0, x0 + 0.1] × [-4, 4] × [0.05, 5]: a wall facing -x.
    fn wall(x0: f64) -> TriMesh {
        let (lo, hi) = (Point3::new(x0, -4.0, 0.05), Point3::new(x0 + 0.1, 4.0, 5.0));
        let v: Vec<Point3<f64>> = (0..8)
            .map(|i| {
                Point3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        let t = vec![
            [0, 2, 1], [1, 2, 3], [4, 5, 6], [5, 7, 6], [0, 1, 4], [1, 5, 4],
            [2, 6, 3], [3, 6, 7], [0, 4, 2], [2, 4, 6], [1, 3, 5], [3, 7, 5],
        ];
        TriMesh { vertices: v, triangles: t }
    }

    fn facing_wall(depth: f64) -> (Scene, Isometry3<f64>) {
        let scene = Scene::new(&wall(depth)).unwrap();
        let eye = Point3::new(0.0, 0.0, 2.0);
        (scene, look_at(&eye, &Point3::new(1.0, 0.0, 2.0), &Vector3::z()).unwrap())
    }

    /// Depths (m) of the central 200 × 200 pixels.
    fn centre_depths(frame: &DepthFrame) -> Vec<f64> {
        let mut out = Vec::new();
        for v in 140..340 {
            for u in 220..420 {
                out.push(frame.depth_m(u, v).expect("the wall returns everywhere in the centre"));
            }
        }
        out
    }

    /// The spread of a flat wall perpendicular to the optical axis at 1 m and 3 m
    /// matches sigma(z) (plus the mm rounding's 1/12 mm^2), and its mean is z.
    #[test]
    fn noise_spread_matches_the_model_at_1_and_3_m() {
        let model = KinectModel::default();
        for (z, seed) in [(1.0, 11), (3.0, 12)] {
            let (scene, X_WC) = facing_wall(z);
            let d = centre_depths(&render_depth(&scene, &model, &X_WC, seed, 0));
            let n = d.len() as f64;
            let mean = d.iter().sum::<f64>() / n;
            let std = (d.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
            let expected = (model.sigma(z).powi(2) + 1e-6 / 12.0).sqrt();
            // 40,000 samples: the standard error of std is 0.35 %; allow 3 %.
            assert!((std / expected - 1.0).abs() < 0.03, "z {z}: std {std} expected {expected}");
            assert!((mean - z).abs() < 4.0 * expected / n.sqrt() + 5e-4, "z {z}: mean {mean}");
            // and the spread really grows with z^2: about 7.6 x from 1 m to 3 m
        }
        assert!((model.sigma(3.0) / model.sigma(1.0) - 7.45).abs() < 0.05);
    }

    #[test]
    fn same_seed_same_frame_other_seed_other_noise() {
        let model = KinectModel::default();
        let (scene, X_WC) = facing_wall(2.0);
        let a = render_depth(&scene, &model, &X_WC, 5, 0);
        assert_eq!(a, render_depth(&scene, &model, &X_WC, 5, 0));
        let b = render_depth(&scene, &model, &X_WC, 6, 0);
        let c = render_depth(&scene, &model, &X_WC, 5, 1);
        assert_ne!(a, b);
        assert_ne!(a, c);
        // noise-free structure is the same: the same pixels return
        let valid = |f: &DepthFrame| f.depth_mm.iter().map(|&d| d != 0).collect::<Vec<_>>();
        assert_eq!(valid(&a), valid(&b));
    }

    #[test]
    fn grazing_wall_and_range_give_no_returns() {
        let model = KinectModel::default();
        // Looking along the wall's face at 85° incidence: nothing comes back from it.
        let scene = Scene::new(&wall(1.0)).unwrap();
        let eye = Point3::new(0.9, 0.0, 2.0);
        let dir = Vector3::new(85f64.to_radians().cos(), 85f64.to_radians().sin(), 0.0);
        let X_WC = look_at(&eye, &(eye + dir), &Vector3::z()).unwrap();
        let f = render_depth(&scene, &model, &X_WC, 1, 0);
        assert_eq!(f.depth_m(320, 240), None);
        // A wall at 4.5 m is out of range; at 0.3 m too close.
        for z in [4.5, 0.3] {
            let (scene, X_WC) = facing_wall(z);
            let f = render_depth(&scene, &model, &X_WC, 1, 0);
            assert_eq!(f.depth_m(320, 240), None, "wall at {z} m");
        }
    }

    /// Every returned pixel of the design's scene lies on the floor or on the box
    /// within the noise, and the world cloud equals the frame's back-projection.
    #[test]
    fn rendered_points_lie_on_the_scene() {
        let cube = wall(-0.2); // a thick slab through the middle
        let scene = Scene::new(&cube).unwrap();
        let model = KinectModel::default();
        let poses = crate::scene::default_camera_poses();
        let cams = render_scene(&scene, &model, &poses, 3);
        use parry3d_f64::query::PointQuery;
        for c in &cams {
            assert_eq!(c.cloud.points.len(), c.depth.valid_count());
            assert!(c.cloud.points.len() > 100_000);
            for p in c.cloud.points.iter().step_by(37) {
                let to_box = scene.chair.distance_to_local_point(p, false);
                let d = (p - c.info.X_WC().unwrap().translation.vector).coords.norm();
                let tol = 6.0 * model.sigma(d) + 0.002;
                assert!(p.z.abs() < tol || to_box < tol, "{p:?} off the scene");
            }
        }
    }
}
