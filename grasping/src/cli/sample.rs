//! `sample --mesh F --points N --out C.ply [--seed S]`: oriented surface cloud.

use std::path::PathBuf;

use anyhow::{bail, Context};

#[derive(Debug, clap::Args)]
pub struct SampleArgs {
    /// Mesh file (OBJ, STL or PLY).
    #[arg(long)]
    pub mesh: PathBuf,
    /// Number of points.
    #[arg(long)]
    pub points: usize,
    /// Output PLY with nx ny nz.
    #[arg(long)]
    pub out: PathBuf,
    #[arg(long, default_value_t = 0)]
    pub seed: u64,
    /// Print a JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

pub fn run(a: &SampleArgs) -> anyhow::Result<()> {
    if a.points == 0 {
        bail!("--points must be at least 1");
    }
    let mesh = geometry::TriMesh::load(&a.mesh).with_context(|| format!("loading the mesh {}", a.mesh.display()))?;
    let cloud = geometry::sampling::sample_surface(&mesh, a.points, a.seed);
    if cloud.points.is_empty() {
        bail!("{}: surface sampling produced no points", a.mesh.display());
    }
    geometry::cloud_io::write_ply(&a.out, &cloud).with_context(|| format!("writing {}", a.out.display()))?;
    if a.json {
        println!("{}", serde_json::json!({"points": cloud.points.len(), "out": a.out.display().to_string()}));
    } else {
        eprintln!("wrote {} oriented points to {}", cloud.points.len(), a.out.display());
    }
    Ok(())
}
