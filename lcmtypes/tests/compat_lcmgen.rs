//! Compatibility with Debian's lcm-gen, byte for byte.
//!
//! For every type of `lcmtypes/*.lcm` and of the codegen fixture:
//! - the fingerprint equals the one of lcm-gen's C bindings (`__x_get_hash()`),
//!   and the base hash the one in the generated C source;
//! - the Rust encoding of a deterministically filled message equals the bytes
//!   lcm-gen's C encoder produces for the same filling (the C filler is
//!   generated from the same parse by `codegen::c_fill`), Rust decodes those
//!   bytes to the same message, and lcm-gen's C decoder accepts Rust's bytes and
//!   encodes them back identically;
//! - lcm-gen's Python bindings decode Rust's bytes and encode them back identically;
//! - lcm-gen accepts the files for C, Python and Java unchanged.
//!
//! Needs `lcm-gen`, `cc`, `pkg-config` and `liblcm-dev` (scripts/test.sh installs
//! them); fails with a clear message when they are missing, since skipping
//! would hide drift.

use lcmtypes::codegen::{self, Schema};
use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};
use std::process::Command;

const SEEDS: &[u64] = &[0, 1, 2, 3, 5, 8, 13, 21, 34, 55, 89, 144, 0xdead_beef, u64::MAX];

fn manifest() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn lcm_files() -> Vec<PathBuf> {
    let mut files = Vec::new();
    for dir in [manifest(), manifest().join("tests/codegen_fixtures")] {
        let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
            .unwrap_or_else(|e| panic!("{}: {e}", dir.display()))
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "lcm"))
            .collect();
        v.sort();
        files.extend(v);
    }
    assert!(files.len() >= 14, "expected the chairlift .lcm files and the fixture, found {files:?}");
    files
}

fn all_types() -> Vec<lcmtypes::TypeInfo> {
    lcmtypes::chairlift::TYPES.iter().chain(lcmtypes::chairlift_fixture::TYPES).copied().collect()
}

fn filled_encoding(name: &str, seed: u64) -> Vec<u8> {
    lcmtypes::chairlift::dispatch_filled_encoding(name, seed)
        .or_else(|| lcmtypes::chairlift_fixture::dispatch_filled_encoding(name, seed))
        .unwrap_or_else(|| panic!("no Rust type {name}"))
}

fn decode_compare(name: &str, buf: &[u8], seed: u64) -> Result<(bool, Vec<u8>), lcmtypes::DecodeError> {
    lcmtypes::chairlift::dispatch_decode_compare(name, buf, seed)
        .or_else(|| lcmtypes::chairlift_fixture::dispatch_decode_compare(name, buf, seed))
        .unwrap_or_else(|| panic!("no Rust type {name}"))
}

fn run(cmd: &mut Command, what: &str) -> String {
    let out = cmd.output().unwrap_or_else(|e| panic!("cannot run {what} ({cmd:?}): {e}; scripts/test.sh installs it"));
    assert!(
        out.status.success(),
        "{what} failed ({cmd:?}):\n{}\n{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("utf-8 output")
}

fn lcm_gen(args: &[&str], files: &[PathBuf]) {
    let mut cmd = Command::new("lcm-gen");
    cmd.args(args).args(files);
    run(&mut cmd, "lcm-gen");
}

fn hex(b: &[u8]) -> String {
    b.iter().map(|x| format!("{x:02x}")).collect()
}

fn unhex(s: &str) -> Vec<u8> {
    (0..s.len() / 2).map(|i| u8::from_str_radix(&s[2 * i..2 * i + 2], 16).expect("hex")).collect()
}

/// Generate the C bindings and the fill program, compile, return the binary.
fn build_c_program(dir: &Path, schema: &Schema, files: &[PathBuf]) -> PathBuf {
    let cdir = dir.join("c");
    std::fs::create_dir_all(&cdir).unwrap();
    lcm_gen(&["-c", "--c-cpath", cdir.to_str().unwrap(), "--c-hpath", cdir.to_str().unwrap()], files);
    let main = cdir.join("fill_main.c");
    std::fs::write(&main, codegen::c_fill::program(schema, SEEDS)).unwrap();
    let flags = run(Command::new("pkg-config").args(["--cflags", "--libs", "lcm"]), "pkg-config lcm (liblcm-dev)");
    let mut sources: Vec<PathBuf> = std::fs::read_dir(&cdir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|x| x == "c"))
        .collect();
    sources.sort();
    let exe = dir.join("fill");
    let mut cc = Command::new("cc");
    cc.arg("-std=gnu99").arg("-O1").arg("-I").arg(&cdir).args(&sources).arg("-o").arg(&exe);
    cc.args(flags.split_whitespace());
    run(&mut cc, "cc");
    exe
}

/// Base hashes as written in lcm-gen's C sources, by C type name.
fn c_base_hashes(cdir: &Path) -> BTreeMap<String, u64> {
    let mut out = BTreeMap::new();
    for e in std::fs::read_dir(cdir).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_none_or(|x| x != "c") || p.file_stem().unwrap() == "fill_main" {
            continue;
        }
        let text = std::fs::read_to_string(&p).unwrap();
        let at = text.find("uint64_t hash = (uint64_t)0x").unwrap_or_else(|| panic!("no base hash in {}", p.display()));
        let h = &text[at + "uint64_t hash = (uint64_t)0x".len()..];
        let h = &h[..h.find("LL").unwrap()];
        out.insert(p.file_stem().unwrap().to_string_lossy().into_owned(), u64::from_str_radix(h, 16).unwrap());
    }
    out
}

#[test]
fn fingerprints_and_encodings_match_lcm_gen_c() {
    let files = lcm_files();
    let schema = Schema::load_files(&files).expect("the .lcm files parse");
    let tmp = tempfile::tempdir().unwrap();
    let exe = build_c_program(tmp.path(), &schema, &files);
    let output = run(&mut Command::new(&exe), "the C fill program");

    // Base hashes, straight from lcm-gen's sources.
    let bases = c_base_hashes(&tmp.path().join("c"));
    for s in &schema.structs {
        let c = codegen::c_fill::c_name(&s.package, &s.name);
        assert_eq!(
            Some(&codegen::hash::base_hash(s)),
            bases.get(&c),
            "base hash of {} differs from lcm-gen's",
            s.full_name()
        );
    }

    let types = all_types();
    let mut hashed = BTreeSet::new();
    let mut encoded: BTreeMap<String, usize> = BTreeMap::new();
    for line in output.lines() {
        let parts: Vec<&str> = line.split(' ').collect();
        match parts.as_slice() {
            ["hash", name, h] => {
                let c_fp = u64::from_str_radix(h, 16).unwrap();
                let info = types.iter().find(|t| t.name == *name).unwrap_or_else(|| panic!("no Rust type {name}"));
                assert_eq!(info.fingerprint, c_fp, "fingerprint of {name}: Rust {:#018x}, lcm-gen C {c_fp:#018x}", info.fingerprint);
                hashed.insert(name.to_string());
            }
            ["enc", name, seed, h] => {
                let seed: u64 = seed.parse().unwrap();
                let c_bytes = unhex(h);
                let rust_bytes = filled_encoding(name, seed);
                assert_eq!(
                    hex(&rust_bytes),
                    hex(&c_bytes),
                    "{name} filled from seed {seed}: Rust and lcm-gen C encodings differ"
                );
                let (same, again) = decode_compare(name, &c_bytes, seed)
                    .unwrap_or_else(|e| panic!("Rust cannot decode C's {name} (seed {seed}): {e}"));
                assert!(same, "{name} (seed {seed}): Rust decodes C's bytes to another message");
                assert_eq!(again, c_bytes);
                *encoded.entry(name.to_string()).or_default() += 1;
            }
            _ => panic!("unexpected line from the C program: {line}"),
        }
    }
    let names: BTreeSet<String> = types.iter().map(|t| t.name.to_string()).collect();
    assert_eq!(hashed, names, "every type's fingerprint is compared");
    assert_eq!(encoded.keys().cloned().collect::<BTreeSet<_>>(), names, "every type's encoding is compared");
    assert!(encoded.values().all(|&n| n == SEEDS.len()));

    // C decodes Rust's bytes and encodes them back unchanged.
    let mut input = String::new();
    for t in &types {
        for &seed in SEEDS {
            input.push_str(&format!("{} {}\n", t.name, hex(&filled_encoding(t.name, seed))));
        }
    }
    let mut child = Command::new(&exe)
        .arg("decode")
        .stdin(std::process::Stdio::piped())
        .stdout(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    {
        use std::io::Write;
        child.stdin.take().unwrap().write_all(input.as_bytes()).unwrap();
    }
    let out = child.wait_with_output().unwrap();
    assert!(out.status.success());
    let decoded = String::from_utf8(out.stdout).unwrap();
    let expected: Vec<&str> = input.lines().collect();
    let got: Vec<&str> = decoded.lines().collect();
    assert_eq!(got.len(), expected.len(), "C decoded every Rust message:\n{decoded}");
    for (g, e) in got.iter().zip(&expected) {
        let (name, h) = e.split_once(' ').unwrap();
        assert_eq!(*g, format!("dec {name} 0 {h}"), "C decoding of Rust's {name}");
    }
}

#[test]
fn lcm_gen_python_decodes_rust_bytes() {
    let files = lcm_files();
    let tmp = tempfile::tempdir().unwrap();
    let py = tmp.path().join("py");
    lcm_gen(&["-p", "--ppath", py.to_str().unwrap()], &files);
    let mut cases = String::new();
    // Only the chairlift package: the fixture has boolean arrays, which Debian's
    // lcm-gen 1.3.1 Python bindings cannot re-encode under Python 3 (`map`
    // object); `chairlift_types_avoid_boolean_arrays` keeps chairlift clear of it.
    for t in lcmtypes::chairlift::TYPES {
        for &seed in &SEEDS[..6] {
            let (pkg, ty) = t.name.split_once('.').unwrap();
            cases.push_str(&format!("{pkg} {ty} {}\n", hex(&filled_encoding(t.name, seed))));
        }
    }
    std::fs::write(tmp.path().join("cases.txt"), &cases).unwrap();
    let script = r#"
import importlib, sys
bad = 0
for line in open(sys.argv[1]):
    pkg, ty, h = line.split()
    cls = getattr(importlib.import_module(pkg + "." + ty), ty)
    b = bytes.fromhex(h)
    again = cls.decode(b).encode()
    if again != b:
        bad += 1
        print("MISMATCH", pkg, ty, h, again.hex())
print("checked", sum(1 for _ in open(sys.argv[1])), "bad", bad)
sys.exit(1 if bad else 0)
"#;
    let mut cmd = Command::new("python3");
    cmd.arg("-c").arg(script).arg(tmp.path().join("cases.txt")).env("PYTHONPATH", &py);
    let out = run(&mut cmd, "python3 with lcm-gen's Python bindings");
    assert!(out.contains("bad 0"), "{out}");
}

#[test]
fn lcm_gen_java_accepts_the_files() {
    let files = lcm_files();
    let tmp = tempfile::tempdir().unwrap();
    let j = tmp.path().join("java");
    lcm_gen(&["-j", "--jpath", j.to_str().unwrap()], &files);
    for t in all_types() {
        let (pkg, ty) = t.name.split_once('.').unwrap();
        let f = j.join(pkg).join(format!("{ty}.java"));
        assert!(f.exists(), "lcm-gen -j wrote no {}", f.display());
    }
}

#[test]
fn rust_fingerprints_equal_codegen_fingerprints() {
    let schema = Schema::load_files(&lcm_files()).unwrap();
    for t in all_types() {
        let (pkg, ty) = t.name.split_once('.').unwrap();
        let s = schema.lookup(pkg, ty).unwrap();
        assert_eq!(schema.fingerprint(s), t.fingerprint, "{}", t.name);
        assert!(t.lcm_source.contains(&format!("struct {ty}")), "{} carries its .lcm source", t.name);
    }
}

/// lcm-gen 1.3.1's Python bindings decode a boolean array into a `map` object
/// under Python 3 and then fail to encode it; chairlift's types must not have one.
#[test]
fn chairlift_types_avoid_boolean_arrays() {
    let schema = Schema::load_dir(&manifest()).unwrap();
    for s in &schema.structs {
        for m in &s.members {
            let is_bool = m.ty == codegen::TypeRef::Primitive(codegen::Primitive::Boolean);
            assert!(!is_bool || m.dims.is_empty(), "{}.{} is a boolean array", s.full_name(), m.name);
        }
    }
}
