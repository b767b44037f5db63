//! Generates the Rust message types from the `.lcm` files at build time.
//!
//! The generator lives in `src/codegen/` (also compiled into the library as
//! `lcmtypes::codegen`, so tests use the very same parser). Types of every
//! package found in `lcmtypes/*.lcm` go to `$OUT_DIR/<package>.rs`; the codegen
//! fixture in `tests/codegen_fixtures/` goes to `$OUT_DIR/chairlift_fixture.rs`.

#[path = "src/codegen/mod.rs"]
mod codegen;

use std::path::{Path, PathBuf};

fn generate(dir: &Path, out_dir: &Path) -> Result<Vec<String>, codegen::CodegenError> {
    let schema = codegen::Schema::load_dir(dir)?;
    let mut packages: Vec<String> = schema.structs.iter().map(|s| s.package.clone()).collect();
    packages.sort();
    packages.dedup();
    for p in &packages {
        let code = codegen::rust::emit_package(&schema, p)?;
        let path = out_dir.join(format!("{}.rs", codegen::rust::module_name(p)));
        std::fs::write(&path, code).map_err(|error| codegen::CodegenError::Io { path, error })?;
    }
    Ok(packages)
}

fn main() {
    let manifest = PathBuf::from(std::env::var_os("CARGO_MANIFEST_DIR").expect("cargo sets CARGO_MANIFEST_DIR"));
    let out_dir = PathBuf::from(std::env::var_os("OUT_DIR").expect("cargo sets OUT_DIR"));
    println!("cargo:rerun-if-changed=src/codegen");
    println!("cargo:rerun-if-changed=tests/codegen_fixtures");
    for dir in [manifest.clone(), manifest.join("tests/codegen_fixtures")] {
        if let Ok(entries) = std::fs::read_dir(&dir) {
            for e in entries.flatten() {
                if e.path().extension().is_some_and(|x| x == "lcm") {
                    println!("cargo:rerun-if-changed={}", e.path().display());
                }
            }
        }
    }
    let result = generate(&manifest, &out_dir).and_then(|main| {
        let fixture = generate(&manifest.join("tests/codegen_fixtures"), &out_dir)?;
        Ok((main, fixture))
    });
    match result {
        Ok((main, fixture)) => {
            if main != ["chairlift"] || fixture != ["chairlift_fixture"] {
                eprintln!("lcmtypes: expected packages chairlift and chairlift_fixture, found {main:?} and {fixture:?}");
                std::process::exit(1);
            }
        }
        Err(e) => {
            eprintln!("lcmtypes: cannot generate the message types: {e}");
            std::process::exit(1);
        }
    }
}
