//! `chairlift-grasping detect` on bad input: a missing, a corrupt or an empty
//! database and an empty cloud each give one error line naming the problem,
//! exit code 1 and nothing on stdout.

use std::process::Command;

use geometry::chair::{Chair, ChairKind};
use geometry::sampling::sample_surface;

#[test]
fn detect_cli_refuses_bad_input_with_one_error() {
    let dir = std::env::temp_dir().join(format!("detect-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let db = dir.join("db");
    grasping::database::save(&db, &[]).unwrap();
    let corrupt = dir.join("corrupt");
    let mut bytes = std::fs::read(&db).unwrap();
    let n = bytes.len();
    bytes[n - 6] ^= 0xff;
    std::fs::write(&corrupt, bytes).unwrap();
    let empty_cloud = dir.join("empty.ply");
    std::fs::write(&empty_cloud, "ply\nformat ascii 1.0\nelement vertex 0\nproperty float x\nproperty float y\nproperty float z\nend_header\n").unwrap();
    let cloud = dir.join("cloud.ply");
    geometry::cloud_io::write_ply(&cloud, &sample_surface(&Chair::generate(ChairKind::Dining, 2).mesh(), 500, 1)).unwrap();
    let bin = env!("CARGO_BIN_EXE_chairlift-grasping");
    for (dbp, cp, want) in [
        (dir.join("missing"), cloud.clone(), "missing"),
        (corrupt.clone(), cloud.clone(), "corrupt"),
        (db.clone(), empty_cloud.clone(), "empty"),
        (db.clone(), cloud.clone(), "no template"),
    ] {
        let out = Command::new(bin).args(["detect", "--json", "--db"]).arg(&dbp).arg("--cloud").arg(&cp).output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(1), "{want}: {err}");
        assert!(out.stdout.is_empty(), "{want}: output on stdout");
        assert_eq!(err.trim().lines().count(), 1, "{want}: {err}");
        assert!(err.to_lowercase().contains(want), "{want}: {err}");
    }
    std::fs::remove_dir_all(&dir).unwrap();
}
