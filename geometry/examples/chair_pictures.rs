//! Writes one picture per chair kind: `cargo run -p geometry --example chair_pictures -- OUT_DIR [SEED] [SIZE]`
//! (the README's pictures are `docs/chairs/KIND.png`, seed 2, 360 px).

use geometry::chair::{Chair, ChairKind};
use geometry::render::RenderOptions;

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let Some(out) = args.get(1) else {
        eprintln!("usage: chair_pictures OUT_DIR [SEED] [SIZE]");
        std::process::exit(2);
    };
    let seed = args.get(2).and_then(|s| s.parse().ok()).unwrap_or(2);
    let size = args.get(3).and_then(|s| s.parse().ok()).unwrap_or(360);
    let opts = RenderOptions { width: size, height: size, ..Default::default() };
    for kind in ChairKind::ALL {
        let path = std::path::Path::new(out).join(format!("{kind}.png"));
        if let Err(e) = Chair::generate(kind, seed).render_png(&path, &opts) {
            eprintln!("chair_pictures: error: {e}");
            std::process::exit(1);
        }
        eprintln!("{kind}:{seed} -> {}", path.display());
    }
}
