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
