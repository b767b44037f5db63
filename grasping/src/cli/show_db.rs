//! `show-db DB [--json] [--png P]`: the stored templates and dual grasps.

use std::path::PathBuf;

use std::io::Write;

use anyhow::Context;

use super::json::template_json;

#[derive(Debug, clap::Args)]
pub struct ShowDbArgs {
    /// Database file.
    pub db: PathBuf,
    /// Print every grasp as JSON (DESIGN.md §6) on stdout.
    #[arg(long)]
    pub json: bool,
    /// Draw the first template with its best grasps and the sampling chart.
    #[arg(long)]
    pub png: Option<PathBuf>,
    /// Grasps drawn in the PNG.
    #[arg(long, default_value_t = 10)]
    pub png_grasps: usize,
}

pub fn run(a: &ShowDbArgs) -> anyhow::Result<()> {
    let templates = crate::database::load(&a.db)?;
    if let Some(p) = &a.png {
        let t = templates.first().with_context(|| format!("{}: database holds no template to draw", a.db.display()))?;
        crate::picture::render_template_png(t, a.png_grasps, p).map_err(anyhow::Error::msg)?;
    }
    let mut out = std::io::stdout().lock();
    let written = (|| -> std::io::Result<()> {
        if a.json {
            let v = serde_json::json!({"templates": templates.iter().map(template_json).collect::<Vec<_>>()});
            writeln!(out, "{v}")?;
        } else {
            for t in &templates {
                writeln!(out, "{} ({}): {} dual grasps, mu {}, r {:.3} m", t.name, t.source, t.grasps.len(), t.contact_model.mu, t.contact_model.r)?;
                for (k, g) in t.grasps.iter().enumerate() {
                    let p: Vec<String> = g.arms.iter().map(|a| { let v = a.X_WG.translation.vector; format!("({:.3}, {:.3}, {:.3})", v.x, v.y, v.z) }).collect();
                    writeln!(out, "  {k:2}: Q {:.4}  v1 {:.5}  eps {:.4}  {} + {}", g.q, g.v1, g.epsilon, p[0], p[1])?;
                }
            }
        }
        out.flush()
    })();
    match written {
        // a closed pipe (| head) is the reader's choice, not an error
        Err(e) if e.kind() == std::io::ErrorKind::BrokenPipe => Ok(()),
        other => other.context("writing to stdout"),
    }
}
