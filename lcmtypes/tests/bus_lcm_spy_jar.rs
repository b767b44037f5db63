//! scripts/lcm-spy.sh builds a jar with a Java class for every chairlift type
//! (what lcm-spy needs to decode every channel).
mod bus_support;

use std::process::Command;

#[test]
fn lcm_spy_jar_has_every_chairlift_type() {
    let dir = tempfile::tempdir().unwrap();
    let build = dir.path().join("spy");
    let out = Command::new(bus_support::repo_root().join("scripts/lcm-spy.sh"))
        .arg("--build-only")
        .env("CHAIRLIFT_SPY_BUILD", &build)
        .output()
        .unwrap();
    assert!(out.status.success(), "lcm-spy.sh --build-only failed:\n{}", String::from_utf8_lossy(&out.stderr));
    let listing = Command::new("jar").arg("tf").arg(build.join("chairlift-lcmtypes.jar")).output().unwrap();
    let listing = String::from_utf8_lossy(&listing.stdout);
    for t in lcmtypes::TYPES {
        let class = format!("{}.class", t.name.replace('.', "/"));
        assert!(listing.lines().any(|l| l == class), "{class} missing from the jar:\n{listing}");
    }
    assert!(listing.lines().any(|l| l == "chairlift_spy/Demo.class"));
}
