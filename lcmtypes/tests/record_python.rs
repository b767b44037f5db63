//! A recording is readable by PyPI's mcap reader and decodable with lcm-gen's
//! Python bindings.
mod bus_support;

use std::process::Command;

use bus_support::{lcm_gen_python, probe_lcm_path, python, python_dir, Probe, PROBE_LCM};
use lcmtypes::record::{RecordingFile, TypeInfo, TypeRegistry};
use lcmtypes::Message;

#[test]
fn pypi_mcap_reads_the_recording_and_lcm_gen_python_decodes_it() {
    let dir = tempfile::tempdir().unwrap();
    let gen = dir.path().join("py");
    lcm_gen_python(&[probe_lcm_path()], &gen);
    let path = dir.path().join("run.mcap");
    let registry = TypeRegistry::new().with(TypeInfo::of::<Probe>(PROBE_LCM));
    let mut f = RecordingFile::create(&path, registry).unwrap();
    let probes: Vec<Probe> = (0..4).map(Probe::sample).collect();
    for (i, p) in probes.iter().enumerate() {
        f.recorder().record("PROBE", &p.encode(), 1_700_000_000_000_000 + i as i64 * 1000).unwrap();
    }
    f.recorder().record("BLOB", &[9; 12], 1_700_000_000_500_000).unwrap();
    f.finish().unwrap();

    let out = Command::new(python())
        .arg(python_dir().join("mcap_read.py"))
        .arg(&path)
        .env("PYTHONPATH", &gen)
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "mcap_read.py failed:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> = stdout.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), 6, "{stdout}");
    for (i, (line, probe)) in lines.iter().zip(&probes).enumerate() {
        assert_eq!(line["topic"], "PROBE");
        assert_eq!(line["message_encoding"], "lcm");
        assert_eq!(line["metadata"]["fingerprint"], "0xc269e552b8168661");
        assert_eq!(line["schema"]["name"], "chairlift_test.probe_t");
        assert_eq!(line["schema"]["encoding"], "lcm");
        assert_eq!(line["schema"]["data"], PROBE_LCM);
        assert_eq!(line["log_time"], 1_700_000_000_000_000_000u64 + i as u64 * 1_000_000);
        assert_eq!(line["message"], probe.to_json(), "message {i} decoded by Python");
    }
    assert_eq!(lines[4]["topic"], "BLOB");
    assert!(lines[4]["schema"].is_null());
    assert_eq!(lines[5]["summary_messages"], 5);
}

#[test]
fn every_chairlift_type_decodes_in_python_from_the_recorded_schema_alone() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("all.mcap");
    let mut f = RecordingFile::create(&path, TypeRegistry::chairlift()).unwrap();
    let mut expected = Vec::new();
    for (i, t) in lcmtypes::TYPES.iter().enumerate() {
        for seed in [1, 2] {
            let data = lcmtypes::chairlift::dispatch_filled_encoding(t.name, seed).unwrap();
            f.recorder().record(&format!("T_{}", t.name), &data, 1_700_000_000_000_000 + i as i64).unwrap();
            expected.push(t.name);
        }
    }
    let summary = f.finish().unwrap();
    assert_eq!(summary.unknown_messages, 0);

    // No PYTHONPATH: the only bindings are the ones generated from the file.
    let out = Command::new(python())
        .arg(python_dir().join("mcap_read.py"))
        .arg("--from-schema")
        .arg(&path)
        .env_remove("PYTHONPATH")
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success(), "mcap_read.py failed:\n{stdout}\n{}", String::from_utf8_lossy(&out.stderr));
    let lines: Vec<serde_json::Value> = stdout.lines().map(|l| serde_json::from_str(l).unwrap()).collect();
    assert_eq!(lines.len(), expected.len() + 1);
    for (line, name) in lines.iter().zip(&expected) {
        assert_eq!(line["schema"]["name"], *name);
        assert_eq!(line["topic"], format!("T_{name}"));
        let t = lcmtypes::TYPES.iter().find(|t| t.name == *name).unwrap();
        assert_eq!(line["metadata"]["fingerprint"], format!("{:#018x}", t.fingerprint));
        assert!(line["schema"]["data"].as_str().unwrap().starts_with(t.lcm_source));
        assert_eq!(line["reencoded_equal"], true, "{name}: Python's re-encoding differs");
    }
}

#[test]
fn nested_schemas_carry_their_nested_types() {
    let reg = TypeRegistry::chairlift();
    assert_eq!(reg.len(), lcmtypes::TYPES.len());
    let set = reg.get(lcmtypes::DualGraspSet::FINGERPRINT).unwrap();
    for nested in ["struct dual_grasp_t", "struct grasp_t", "struct contact_t"] {
        assert!(set.schema.contains(nested), "dual_grasp_set_t schema lacks {nested}");
    }
    let hb = reg.get(lcmtypes::Heartbeat::FINGERPRINT).unwrap();
    assert_eq!(hb.schema, lcmtypes::Heartbeat::LCM_SOURCE, "no nesting, just its own text");
}

#[test]
fn compressed_recordings_read_back_in_rust_and_python() {
    use lcmtypes::record::{read_recording, Compression};
    let dir = tempfile::tempdir().unwrap();
    let gen = dir.path().join("py");
    lcm_gen_python(&[probe_lcm_path()], &gen);
    let mut sizes = Vec::new();
    for compression in [Compression::None, Compression::Zstd, Compression::Lz4] {
        let path = dir.path().join(format!("{compression:?}.mcap"));
        let registry = TypeRegistry::new().with(TypeInfo::of::<Probe>(PROBE_LCM));
        let mut f = RecordingFile::create_with(&path, registry, compression).unwrap();
        let probes: Vec<Probe> = (0..200).map(Probe::sample).collect();
        for (i, p) in probes.iter().enumerate() {
            f.recorder().record("PROBE", &p.encode(), 1_700_000_000_000_000 + i as i64).unwrap();
        }
        f.finish().unwrap();
        sizes.push(std::fs::metadata(&path).unwrap().len());
        let back: Vec<Probe> = read_recording(&path).unwrap().iter().map(|m| Probe::decode(&m.data).unwrap()).collect();
        assert_eq!(back, probes, "{compression:?} in Rust");
        let out = Command::new(python()).arg(python_dir().join("mcap_read.py")).arg(&path).env("PYTHONPATH", &gen).output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{compression:?}: {}", String::from_utf8_lossy(&out.stderr));
        let decoded: Vec<serde_json::Value> =
            stdout.lines().map(|l| serde_json::from_str::<serde_json::Value>(l).unwrap()).filter(|v| v.get("message").is_some()).map(|v| v["message"].clone()).collect();
        assert_eq!(decoded, probes.iter().map(Probe::to_json).collect::<Vec<_>>(), "{compression:?} in Python");
    }
    assert!(sizes[1] < sizes[0] && sizes[2] < sizes[0], "compressed files are smaller: {sizes:?}");
}
