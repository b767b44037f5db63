#![allow(non_snake_case)] // frame names: X_WC, p_C (DESIGN.md §1)
//! Depth frames and their conversion to world-frame point clouds.
//!
//! Conventions (shared with the simulator's cameras, `sim::camera`):
//! - The camera frame C is the optical frame: x right, y down, z forward (along the
//!   optical axis), origin at the centre of projection.
//! - A depth frame stores, per pixel, the depth along z_C in millimetres (u16,
//!   row-major, `v * width + u`); 0 means "no return".
//! - Pixel (u, v) with integer u, v is the centre of that pixel; the ray through it
//!   is ((u - cx) / fx, (v - cy) / fy, 1) in C. With cx = (width - 1) / 2 the
//!   principal point is the image centre.
//! - `X_WC` is the pose of C in the world frame W, so `p_W = X_WC * p_C`.

use geometry::PointCloud;
use nalgebra::{Isometry3, Point3, Vector3};
use serde::{Deserialize, Serialize};

/// Pinhole intrinsics of a depth camera, in pixels.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Intrinsics {
    pub width: u32,
    pub height: u32,
    pub fx: f64,
    pub fy: f64,
    pub cx: f64,
    pub cy: f64,
}

impl Intrinsics {
    /// Kinect v1 depth camera at 640 × 480: fx = fy = 525 px (about 62.7° × 49.1°
    /// across pixel edges; the often-quoted 57° × 43° is the usable cone).
    pub fn kinect_v1() -> Self {
        Intrinsics { width: 640, height: 480, fx: 525.0, fy: 525.0, cx: 319.5, cy: 239.5 }
    }

    /// Direction of the ray through pixel (u, v) in C, scaled so that its z is 1.
    pub fn pixel_ray(&self, u: f64, v: f64) -> Vector3<f64> {
        Vector3::new((u - self.cx) / self.fx, (v - self.cy) / self.fy, 1.0)
    }

    /// Pixel coordinates (u, v) of a point in C (z > 0 assumed).
    pub fn project(&self, p_C: &Point3<f64>) -> (f64, f64) {
        (self.fx * p_C.x / p_C.z + self.cx, self.fy * p_C.y / p_C.z + self.cy)
    }

    pub fn pixel_count(&self) -> usize {
        self.width as usize * self.height as usize
    }
}

/// One depth frame: depth along the optical axis in millimetres, 0 = no return.
#[derive(Debug, Clone, PartialEq)]
pub struct DepthFrame {
    pub width: u32,
    pub height: u32,
    pub depth_mm: Vec<u16>,
}

impl DepthFrame {
    /// Depth at pixel (u, v) in metres, `None` where there was no return.
    pub fn depth_m(&self, u: u32, v: u32) -> Option<f64> {
        let d = self.depth_mm[v as usize * self.width as usize + u as usize];
        (d != 0).then_some(d as f64 * 1e-3)
    }

    /// Number of pixels with a return.
    pub fn valid_count(&self) -> usize {
        self.depth_mm.iter().filter(|&&d| d != 0).count()
    }
}

/// Why a depth frame cannot be converted.
#[derive(Debug, thiserror::Error, PartialEq)]
pub enum DepthError {
    #[error("depth frame is {frame_w}x{frame_h} but the intrinsics are for {intr_w}x{intr_h}")]
    SizeMismatch { frame_w: u32, frame_h: u32, intr_w: u32, intr_h: u32 },
    #[error("depth frame {width}x{height} should hold {expected} pixels but holds {actual}")]
    BadLength { width: u32, height: u32, expected: usize, actual: usize },
    #[error("intrinsics are not usable: {0}")]
    BadIntrinsics(String),
    #[error("camera {0}: the pose's rotation is not a rotation matrix (or the position is not finite)")]
    BadPose(String),
    #[error("{name}: {message}")]
    Png { name: String, message: String },
    #[error("depth_frame_t from camera {camera:?}: {what}")]
    BadMessage { camera: String, what: String },
}

/// Back-projects every returned pixel of `frame` into the world frame:
/// `p_W = X_WC * (depth * ray(u, v))`. Points come out row by row, left to right.
pub fn depth_to_cloud(
    frame: &DepthFrame,
    intrinsics: &Intrinsics,
    X_WC: &Isometry3<f64>,
) -> Result<PointCloud, DepthError> {
    check_frame(frame, intrinsics)?;
    let mut points = Vec::with_capacity(frame.valid_count());
    for v in 0..frame.height {
        for u in 0..frame.width {
            if let Some(z) = frame.depth_m(u, v) {
                let p_C = Point3::from(intrinsics.pixel_ray(u as f64, v as f64) * z);
                points.push(X_WC * p_C);
            }
        }
    }
    Ok(PointCloud { points, normals: None })
}

fn check_frame(frame: &DepthFrame, intr: &Intrinsics) -> Result<(), DepthError> {
    if !(intr.fx > 0.0 && intr.fy > 0.0 && intr.cx.is_finite() && intr.cy.is_finite()) {
        return Err(DepthError::BadIntrinsics(format!(
            "fx {} fy {} cx {} cy {}",
            intr.fx, intr.fy, intr.cx, intr.cy
        )));
    }
    if frame.width != intr.width || frame.height != intr.height {
        return Err(DepthError::SizeMismatch {
            frame_w: frame.width,
            frame_h: frame.height,
            intr_w: intr.width,
            intr_h: intr.height,
        });
    }
    let expected = frame.width as usize * frame.height as usize;
    if frame.depth_mm.len() != expected {
        return Err(DepthError::BadLength {
            width: frame.width,
            height: frame.height,
            expected,
            actual: frame.depth_mm.len(),
        });
    }
    Ok(())
}

/// The pose of a camera at `eye` looking at `target`, with the image's "up"
/// (-y_C) as close to `up_W` as possible. Returns `None` if the view direction
/// is parallel to `up_W` or eye == target.
pub fn look_at(eye: &Point3<f64>, target: &Point3<f64>, up_W: &Vector3<f64>) -> Option<Isometry3<f64>> {
    let z = (target - eye).try_normalize(1e-12)?;
    let x = z.cross(up_W).try_normalize(1e-9)?;
    let y = z.cross(&x);
    let R_WC = nalgebra::Rotation3::from_matrix_unchecked(nalgebra::Matrix3::from_columns(&[x, y, z]));
    Some(Isometry3::from_parts(eye.coords.into(), nalgebra::UnitQuaternion::from_rotation_matrix(&R_WC)))
}

/// One camera of a scene as `cameras.json` stores it: intrinsics and the pose X_WC
/// (position of C in W, rotation matrix whose columns are C's axes in W).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CameraInfo {
    pub name: String,
    pub intrinsics: Intrinsics,
    /// Valid depth range, m.
    pub min_depth: f64,
    pub max_depth: f64,
    pub position: [f64; 3],
    pub rotation: [[f64; 3]; 3],
}

impl CameraInfo {
    pub fn new(name: &str, intrinsics: Intrinsics, min_depth: f64, max_depth: f64, X_WC: &Isometry3<f64>) -> Self {
        let R = X_WC.rotation.to_rotation_matrix();
        let m = R.matrix();
        let t = X_WC.translation.vector;
        CameraInfo {
            name: name.to_string(),
            intrinsics,
            min_depth,
            max_depth,
            position: [t.x, t.y, t.z],
            rotation: [
                [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
                [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
                [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
            ],
        }
    }

    /// The pose of the camera in W; an error if `rotation` is not a rotation.
    pub fn X_WC(&self) -> Result<Isometry3<f64>, DepthError> {
        let r = &self.rotation;
        let m = nalgebra::Matrix3::new(r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2]);
        let orthonormal = (m.transpose() * m - nalgebra::Matrix3::identity()).norm() < 1e-6 && (m.determinant() - 1.0).abs() < 1e-6;
        if !orthonormal || self.position.iter().any(|c| !c.is_finite()) {
            return Err(DepthError::BadPose(self.name.clone()));
        }
        let R = nalgebra::Rotation3::from_matrix_unchecked(m);
        Ok(Isometry3::from_parts(
            Vector3::from(self.position).into(),
            nalgebra::UnitQuaternion::from_rotation_matrix(&R),
        ))
    }
}

/// The contents of a scene's `cameras.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CamerasFile {
    /// How to read the numbers (free text, for people).
    #[serde(default)]
    pub convention: String,
    pub cameras: Vec<CameraInfo>,
}

/// Where the design's two cameras stand and what they look at (DESIGN.md §1).
pub const DESIGN_CAMERA_EYES: [[f64; 3]; 2] = [[1.0, -1.0, 1.0], [-1.0, 1.0, 1.0]];
pub const DESIGN_CAMERA_TARGET: [f64; 3] = [0.0, 0.0, 0.4];

/// The design's cameras cam0, cam1: Kinect v1 intrinsics, 0.5-4.0 m, poses from
/// [`look_at`] with image up toward +z. Used when a scene comes without its
/// `cameras.json`.
pub fn design_cameras() -> Vec<CameraInfo> {
    DESIGN_CAMERA_EYES
        .iter()
        .enumerate()
        .map(|(i, e)| {
            let X_WC = look_at(&Point3::from(*e), &Point3::from(DESIGN_CAMERA_TARGET), &Vector3::z())
                .expect("the design's cameras do not look straight down");
            CameraInfo::new(&format!("cam{i}"), Intrinsics::kinect_v1(), 0.5, 4.0, &X_WC)
        })
        .collect()
}

/// Reads a 16-bit grayscale PNG of depth in millimetres.
pub fn read_depth_png(path: &std::path::Path) -> Result<DepthFrame, DepthError> {
    let name = path.display().to_string();
    let img = image::open(path).map_err(|e| DepthError::Png { name: name.clone(), message: e.to_string() })?;
    let image::DynamicImage::ImageLuma16(img) = img else {
        return Err(DepthError::Png { name, message: "not a 16-bit grayscale PNG".into() });
    };
    Ok(DepthFrame { width: img.width(), height: img.height(), depth_mm: img.into_raw() })
}

/// Encodes a depth frame as a 16-bit grayscale PNG (depth in mm).
pub fn encode_depth_png(frame: &DepthFrame) -> Result<Vec<u8>, DepthError> {
    let mut bytes = Vec::new();
    let img = image::ImageBuffer::<image::Luma<u16>, _>::from_raw(frame.width, frame.height, frame.depth_mm.clone())
        .ok_or(DepthError::BadLength {
            width: frame.width,
            height: frame.height,
            expected: frame.width as usize * frame.height as usize,
            actual: frame.depth_mm.len(),
        })?;
    img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)
        .map_err(|e| DepthError::Png { name: "<depth frame>".into(), message: e.to_string() })?;
    Ok(bytes)
}

/// Writes `bytes` to `path` through a temporary file in the same folder and a
/// rename, so a reader never sees half a file.
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> std::io::Result<()> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(std::path::Path::new("."));
    let file = path.file_name().map(|f| f.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{file}.tmp{}", std::process::id()));
    std::fs::write(&tmp, bytes)?;
    std::fs::rename(&tmp, path).inspect_err(|_| {
        let _ = std::fs::remove_file(&tmp);
    })
}

/// The bus's `depth_frame_t` into a frame and its camera: the thin translation
/// layer of a perception process (the pure code never sees the message). Every
/// field is checked: size against the array, intrinsics, pose (unit quaternion),
/// range, and no negative depth.
pub fn frame_from_msg(msg: &lcmtypes::DepthFrame) -> Result<(DepthFrame, CameraInfo), DepthError> {
    let bad = |what: String| DepthError::BadMessage { camera: msg.camera_name.clone(), what };
    if msg.width <= 0 || msg.height <= 0 {
        return Err(bad(format!("size {}x{}", msg.width, msg.height)));
    }
    let (w, h) = (msg.width as u32, msg.height as u32);
    if msg.depth_mm.len() != h as usize || msg.depth_mm.iter().any(|r| r.len() != w as usize) {
        return Err(bad(format!("depth_mm is not {h} rows of {w}")));
    }
    let q = msg.X_WC.quaternion;
    let qn = (q.iter().map(|c| c * c).sum::<f64>()).sqrt();
    if !((qn - 1.0).abs() < 1e-6) || msg.X_WC.position.iter().any(|c| !c.is_finite()) {
        return Err(bad("X_WC is not a pose (quaternion not unit or position not finite)".into()));
    }
    if !(msg.min_range >= 0.0 && msg.max_range > msg.min_range) {
        return Err(bad(format!("range {}..{} m", msg.min_range, msg.max_range)));
    }
    let mut depth_mm = Vec::with_capacity(w as usize * h as usize);
    for row in &msg.depth_mm {
        for &d in row {
            if d < 0 {
                return Err(bad(format!("negative depth {d} mm")));
            }
            depth_mm.push(d as u16);
        }
    }
    let intrinsics = Intrinsics { width: w, height: h, fx: msg.fx, fy: msg.fy, cx: msg.cx, cy: msg.cy };
    let frame = DepthFrame { width: w, height: h, depth_mm };
    check_frame(&frame, &intrinsics)?;
    let rot = nalgebra::UnitQuaternion::from_quaternion(nalgebra::Quaternion::new(q[0], q[1], q[2], q[3]));
    let X_WC = Isometry3::from_parts(Vector3::from(msg.X_WC.position).into(), rot);
    let info = CameraInfo::new(&msg.camera_name, intrinsics, msg.min_range, msg.max_range, &X_WC);
    Ok((frame, info))
}

/// A frame and its camera as the bus's `depth_frame_t` (what `chairlift-sim`
/// publishes). Depths above i16::MAX mm (32.7 m) cannot be sent and become 0.
pub fn frame_to_msg(frame: &DepthFrame, info: &CameraInfo, camera: i32, utime: i64) -> Result<lcmtypes::DepthFrame, DepthError> {
    check_frame(frame, &info.intrinsics)?;
    let X_WC = info.X_WC()?;
    let q = X_WC.rotation.quaternion();
    let depth_mm = frame
        .depth_mm
        .chunks(frame.width as usize)
        .map(|row| row.iter().map(|&d| i16::try_from(d).unwrap_or(0)).collect())
        .collect();
    Ok(lcmtypes::DepthFrame {
        utime,
        camera,
        camera_name: info.name.clone(),
        width: frame.width as i32,
        height: frame.height as i32,
        fx: info.intrinsics.fx,
        fy: info.intrinsics.fy,
        cx: info.intrinsics.cx,
        cy: info.intrinsics.cy,
        X_WC: lcmtypes::Pose { position: info.position, quaternion: [q.w, q.i, q.j, q.k] },
        min_range: info.min_depth,
        max_range: info.max_depth,
        depth_mm,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn look_at_points_the_optical_axis_at_the_target() {
        let eye = Point3::new(1.0, -1.0, 1.0);
        let target = Point3::new(0.0, 0.0, 0.4);
        let X_WC = look_at(&eye, &target, &Vector3::z()).unwrap();
        let p_C = X_WC.inverse() * target;
        assert!(p_C.x.abs() < 1e-12 && p_C.y.abs() < 1e-12);
        assert!((p_C.z - (target - eye).norm()).abs() < 1e-12);
        // Image up (-y_C) has a positive world z component.
        let y_W = X_WC.rotation * Vector3::y();
        assert!(y_W.z < 0.0);
        assert!(look_at(&eye, &Point3::new(1.0, -1.0, 0.0), &Vector3::z()).is_none());
    }

    #[test]
    fn depth_round_trips_through_projection() {
        let intr = Intrinsics::kinect_v1();
        let X_WC = look_at(&Point3::new(-1.0, 1.0, 1.0), &Point3::new(0.0, 0.0, 0.4), &Vector3::z()).unwrap();
        let mut depth_mm = vec![0u16; intr.pixel_count()];
        depth_mm[100 * 640 + 37] = 1234;
        depth_mm[479 * 640 + 639] = 4000;
        let frame = DepthFrame { width: 640, height: 480, depth_mm };
        let cloud = depth_to_cloud(&frame, &intr, &X_WC).unwrap();
        assert_eq!(cloud.points.len(), 2);
        let p_C = X_WC.inverse() * cloud.points[0];
        assert!((p_C.z - 1.234).abs() < 1e-12);
        let (u, v) = intr.project(&p_C);
        assert!((u - 37.0).abs() < 1e-9 && (v - 100.0).abs() < 1e-9);
    }

    #[test]
    fn camera_info_and_png_round_trip() {
        let X_WC = look_at(&Point3::new(1.0, -1.0, 1.0), &Point3::new(0.0, 0.0, 0.4), &Vector3::z()).unwrap();
        let info = CameraInfo::new("cam0", Intrinsics::kinect_v1(), 0.5, 4.0, &X_WC);
        let json = serde_json::to_string(&info).unwrap();
        let back: CameraInfo = serde_json::from_str(&json).unwrap();
        let X = back.X_WC().unwrap();
        assert!((X.to_homogeneous() - X_WC.to_homogeneous()).norm() < 1e-12);
        let mut bad = back.clone();
        bad.rotation[0][0] = 2.0;
        assert!(bad.X_WC().is_err());

        let mut depth_mm = vec![0u16; 640 * 480];
        depth_mm[12345] = 3999;
        depth_mm[0] = 65535;
        let frame = DepthFrame { width: 640, height: 480, depth_mm };
        let dir = std::env::temp_dir().join(format!("chairlift-depth-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let path = dir.join("d.png");
        write_atomic(&path, &encode_depth_png(&frame).unwrap()).unwrap();
        assert_eq!(read_depth_png(&path).unwrap(), frame);
        std::fs::write(&path, b"not a png").unwrap();
        assert!(matches!(read_depth_png(&path), Err(DepthError::Png { .. })));
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn bus_message_round_trips_and_bad_ones_are_errors() {
        let info = design_cameras().remove(1);
        let mut depth_mm = vec![0u16; 640 * 480];
        depth_mm[640 * 7 + 9] = 1500;
        depth_mm[640 * 479 + 639] = 4000;
        let frame = DepthFrame { width: 640, height: 480, depth_mm };
        let msg = frame_to_msg(&frame, &info, 1, 42).unwrap();
        assert_eq!(msg.depth_mm[7][9], 1500);
        let (back, back_info) = frame_from_msg(&msg).unwrap();
        assert_eq!(back, frame);
        assert_eq!(back_info.name, info.name);
        let (a, b) = (back_info.X_WC().unwrap(), info.X_WC().unwrap());
        assert!((a.to_homogeneous() - b.to_homogeneous()).norm() < 1e-12);
        let mut m = msg.clone();
        m.depth_mm.pop();
        assert!(matches!(frame_from_msg(&m), Err(DepthError::BadMessage { .. })));
        let mut m = msg.clone();
        m.X_WC.quaternion = [2.0, 0.0, 0.0, 0.0];
        assert!(matches!(frame_from_msg(&m), Err(DepthError::BadMessage { .. })));
        let mut m = msg.clone();
        m.depth_mm[0][0] = -5;
        assert!(frame_from_msg(&m).unwrap_err().to_string().contains("negative"));
        let mut m = msg;
        m.fx = 0.0;
        assert!(matches!(frame_from_msg(&m), Err(DepthError::BadIntrinsics(_))));
    }

    #[test]
    fn mismatched_frame_is_an_error() {
        let intr = Intrinsics::kinect_v1();
        let frame = DepthFrame { width: 320, height: 240, depth_mm: vec![0; 320 * 240] };
        assert!(matches!(
            depth_to_cloud(&frame, &intr, &Isometry3::identity()),
            Err(DepthError::SizeMismatch { .. })
        ));
        let frame = DepthFrame { width: 640, height: 480, depth_mm: vec![0; 10] };
        assert!(matches!(
            depth_to_cloud(&frame, &intr, &Isometry3::identity()),
            Err(DepthError::BadLength { .. })
        ));
    }
}
