//! `chairlift-perception segment`: the command line around [`super::segment`].
//! Parameters: defaults, then `--config FILE.json` (keys as in
//! [`SegmentParams`]), then the flags.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{bail, Context, Result};
use serde_json::json;

use super::{segment, SegmentParams, View};
use crate::depth::{design_cameras, write_atomic, CameraInfo, CamerasFile};

#[derive(Debug, clap::Args)]
#[command(about = "Segment the chair from the cameras' world-frame clouds (voxel grid, outliers, ground, clusters, normals)")]
pub struct SegmentArgs {
    /// The cameras' clouds in the world frame (PLY), e.g. scene/cam0.ply scene/cam1.ply
    #[arg(required = true)]
    pub clouds: Vec<PathBuf>,
    /// Object cloud with normals (PLY)
    #[arg(long)]
    pub out: PathBuf,
    /// The cameras (intrinsics, poses), matched to the clouds by file stem (cam0.ply
    /// is camera "cam0"), else by order. Default: cameras.json beside the first
    /// cloud, else the design's two cameras.
    #[arg(long)]
    pub cameras: Option<PathBuf>,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Also write a picture of every voxel's fate, seen from each camera (PNG)
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Print the JSON result on stdout
    #[arg(long)]
    pub json: bool,
}

#[derive(Debug, clap::Args)]
#[command(about = "Time the segmentation stages: read the clouds once, segment them --repeat times, report the median per stage")]
pub struct BenchArgs {
    /// The cameras' clouds in the world frame (PLY)
    #[arg(required = true)]
    pub clouds: Vec<PathBuf>,
    /// The cameras (as for segment)
    #[arg(long)]
    pub cameras: Option<PathBuf>,
    #[command(flatten)]
    pub params: ParamArgs,
    /// Runs to time
    #[arg(long, default_value_t = 5)]
    pub repeat: usize,
    /// Print the JSON result on stdout
    #[arg(long)]
    pub json: bool,
}

/// The pipeline's parameters as flags; each flag is also a key of the `--config` file.
#[derive(Debug, Default, clap::Args)]
pub struct ParamArgs {
    /// Parameters as a JSON object (keys: voxel_size, sor_neighbours, ...); flags override it
    #[arg(long)]
    pub config: Option<PathBuf>,
    /// Voxel grid edge, m [0.02]
    #[arg(long)]
    pub voxel_size: Option<f64>,
    /// Statistical outlier removal: neighbours [50]
    #[arg(long)]
    pub sor_neighbours: Option<usize>,
    /// Statistical outlier removal: standard deviations [3]
    #[arg(long)]
    pub sor_std_ratio: Option<f64>,
    /// Remove outliers after the ground (true, default) or before it (false, the paper's order)
    #[arg(long)]
    pub sor_after_ground: Option<bool>,
    /// Ground plane distance threshold, m [0.03]
    #[arg(long)]
    pub plane_threshold: Option<f64>,
    /// RANSAC iterations at most [1000]
    #[arg(long)]
    pub plane_iterations: Option<usize>,
    /// RANSAC early-stop confidence [0.999]
    #[arg(long)]
    pub plane_confidence: Option<f64>,
    /// Largest tilt of the ground from horizontal, degrees [30]
    #[arg(long)]
    pub plane_max_tilt_deg: Option<f64>,
    /// Smallest fraction of points on the ground [0.05]
    #[arg(long)]
    pub plane_min_inlier_fraction: Option<f64>,
    /// Seed of the RANSAC sampling [0]
    #[arg(long)]
    pub seed: Option<u64>,
    /// Euclidean clustering tolerance, m [0.2]
    #[arg(long)]
    pub cluster_tolerance: Option<f64>,
    /// Smallest cluster, points [250]
    #[arg(long)]
    pub cluster_min_points: Option<usize>,
    /// Also keep clusters under or over the largest (a desk chair's base) of at least this many points; 0: off [50]
    #[arg(long)]
    pub stacked_min_points: Option<usize>,
    /// Neighbours for each normal's PCA [20]
    #[arg(long)]
    pub normal_neighbours: Option<usize>,
}

impl ParamArgs {
    /// Defaults < config file < flags.
    pub fn params(&self) -> Result<SegmentParams> {
        let mut p = match &self.config {
            Some(path) => {
                let text = std::fs::read_to_string(path).with_context(|| format!("reading --config {}", path.display()))?;
                serde_json::from_str(&text).with_context(|| format!("--config {}: not a valid parameter file", path.display()))?
            }
            None => SegmentParams::default(),
        };
        macro_rules! over {
            ($($f:ident),*) => { $( if let Some(v) = self.$f { p.$f = v; } )* };
        }
        over!(
            voxel_size, sor_neighbours, sor_std_ratio, sor_after_ground, plane_threshold, plane_iterations, plane_confidence,
            plane_max_tilt_deg, plane_min_inlier_fraction, seed, cluster_tolerance, cluster_min_points, stacked_min_points,
            normal_neighbours
        );
        p.validate()?;
        Ok(p)
    }
}

/// Reads `cameras.json`.
pub fn read_cameras(path: &Path) -> Result<Vec<CameraInfo>> {
    let text = std::fs::read_to_string(path).with_context(|| format!("reading cameras {}", path.display()))?;
    let file: CamerasFile =
        serde_json::from_str(&text).with_context(|| format!("{}: not a cameras file", path.display()))?;
    if file.cameras.is_empty() {
        bail!("{}: lists no cameras", path.display());
    }
    Ok(file.cameras)
}

/// The views: each cloud with its camera.
pub fn load_views(clouds: &[PathBuf], cameras: Option<&Path>) -> Result<Vec<View>> {
    let default_file = clouds.first().and_then(|c| c.parent()).map(|d| d.join("cameras.json"));
    let infos = match (cameras, default_file) {
        (Some(p), _) => read_cameras(p)?,
        (None, Some(d)) if d.is_file() => read_cameras(&d)?,
        _ => design_cameras(),
    };
    let mut views = Vec::new();
    for (i, path) in clouds.iter().enumerate() {
        let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
        let info = infos
            .iter()
            .find(|c| c.name == stem)
            .or_else(|| infos.get(i))
            .with_context(|| format!("{}: no camera for it ({} cameras known)", path.display(), infos.len()))?;
        let X_WC = info.X_WC()?;
        let cloud = geometry::cloud_io::read_ply(path).with_context(|| format!("reading cloud {}", path.display()))?;
        views.push(View { name: path.display().to_string(), cloud, intrinsics: info.intrinsics, X_WC });
    }
    Ok(views)
}

pub fn run(args: &SegmentArgs) -> Result<()> {
    let params = args.params.params()?;
    let t = Instant::now();
    let views = load_views(&args.clouds, args.cameras.as_deref())?;
    let read_ms = t.elapsed().as_secs_f64() * 1e3;
    let seg = segment(&views, &params)?;
    geometry::cloud_io::write_ply(&args.out, &seg.object).with_context(|| format!("writing {}", args.out.display()))?;
    if let Some(png) = &args.png {
        let img = super::picture::fate_picture(&seg, &views);
        let mut bytes = Vec::new();
        img.write_to(&mut std::io::Cursor::new(&mut bytes), image::ImageFormat::Png)?;
        write_atomic(png, &bytes).with_context(|| format!("writing {}", png.display()))?;
    }
    let c = &seg.counts;
    let input: serde_json::Map<String, serde_json::Value> =
        views.iter().zip(&c.views).map(|(v, n)| (v.name.clone(), json!(n))).collect();
    let m = &seg.ms;
    let result = json!({
        "points": {
            "input": input, "merged": c.merged, "voxel": c.voxel, "outliers": c.outliers,
            "ground": c.ground, "cluster": c.cluster,
        },
        "ms": {
            "read": read_ms, "merge": m.merge, "voxel": m.voxel, "outliers": m.outliers,
            "ground": m.ground, "cluster": m.cluster, "normals": m.normals, "total": m.total,
        },
        "stage_order": stage_order(&params),
        "clusters": seg.clusters,
        "stacked": seg.stacked,
        "ground_plane": {"normal": seg.ground.normal.as_slice(), "offset": seg.ground.offset},
        "ransac_iterations": seg.ransac_iterations,
        "params": params,
        "out": args.out,
    });
    if args.json {
        println!("{result}");
    } else {
        eprintln!(
            "points: merged {} -> voxel {} -> outliers removed {} -> off the ground {} -> largest cluster {} ({} clusters)",
            c.merged, c.voxel, c.outliers, c.ground, c.cluster, seg.clusters
        );
        eprintln!(
            "ms: merge {:.1}, voxel {:.1}, outliers {:.1}, ground {:.1}, cluster {:.1}, normals {:.1}, total {:.1}",
            m.merge, m.voxel, m.outliers, m.ground, m.cluster, m.normals, m.total
        );
        eprintln!("wrote {}", args.out.display());
    }
    Ok(())
}

fn stage_order(p: &SegmentParams) -> [&'static str; 6] {
    if p.sor_after_ground {
        ["merge", "voxel", "ground", "outliers", "cluster", "normals"]
    } else {
        ["merge", "voxel", "outliers", "ground", "cluster", "normals"]
    }
}

fn median(mut x: Vec<f64>) -> f64 {
    x.sort_by(f64::total_cmp);
    x[x.len() / 2]
}

pub fn run_bench(args: &BenchArgs) -> Result<()> {
    if args.repeat == 0 {
        bail!("--repeat 0: must run at least once");
    }
    let params = args.params.params()?;
    let t = Instant::now();
    let views = load_views(&args.clouds, args.cameras.as_deref())?;
    let read_ms = t.elapsed().as_secs_f64() * 1e3;
    let runs: Vec<_> = (0..args.repeat).map(|_| segment(&views, &params)).collect::<Result<_, _>>()?;
    let stage = |f: fn(&super::StageTimes) -> f64| median(runs.iter().map(|r| f(&r.ms)).collect());
    let c = &runs[0].counts;
    let result = json!({
        "repeat": args.repeat,
        "stage_order": stage_order(&params),
        "params": params,
        "read_ms": read_ms,
        "threads": rayon::current_num_threads(),
        "points": {"merged": c.merged, "voxel": c.voxel, "outliers": c.outliers, "ground": c.ground, "cluster": c.cluster},
        "ms": {
            "merge": stage(|m| m.merge), "voxel": stage(|m| m.voxel), "outliers": stage(|m| m.outliers),
            "ground": stage(|m| m.ground), "cluster": stage(|m| m.cluster), "normals": stage(|m| m.normals),
            "total": stage(|m| m.total),
        },
        "ms_min_total": runs.iter().map(|r| r.ms.total).fold(f64::INFINITY, f64::min),
    });
    if args.json {
        println!("{result}");
    } else {
        eprintln!("{}", serde_json::to_string_pretty(&result)?);
    }
    Ok(())
}
