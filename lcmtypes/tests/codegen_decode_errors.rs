//! Decoding is total: every kind of bad buffer gives a `DecodeError` that names
//! the field; encoding refuses inconsistent messages, naming the field.

use lcmtypes::fill::Fill;
use lcmtypes::{DualGraspSet, Heartbeat, Message, PointCloud};

fn be_i32(v: i32) -> [u8; 4] {
    v.to_be_bytes()
}

/// A point cloud buffer up to and including `num_points`.
fn cloud_head(num_points: i32) -> Vec<u8> {
    let mut b = PointCloud::FINGERPRINT.to_be_bytes().to_vec();
    b.extend_from_slice(&7i64.to_be_bytes()); // utime
    for s in ["world", "cam0"] {
        b.extend_from_slice(&be_i32(s.len() as i32 + 1));
        b.extend_from_slice(s.as_bytes());
        b.push(0);
    }
    b.extend_from_slice(&be_i32(num_points));
    b
}

/// A heartbeat buffer whose `process` string has the raw bytes `raw` with length `len`.
fn heartbeat_with_process(len: i32, raw: &[u8]) -> Vec<u8> {
    let mut b = Heartbeat::FINGERPRINT.to_be_bytes().to_vec();
    b.extend_from_slice(&1i64.to_be_bytes());
    b.extend_from_slice(&be_i32(len));
    b.extend_from_slice(raw);
    b
}

#[test]
fn well_formed_cloud_decodes() {
    let mut b = cloud_head(1);
    for v in [1.0f32, 2.0, 3.0] {
        b.extend_from_slice(&v.to_be_bytes());
    }
    b.extend_from_slice(&be_i32(0));
    let c = PointCloud::decode(&b).unwrap();
    assert_eq!((c.frame.as_str(), c.source.as_str(), c.points.as_slice()), ("world", "cam0", &[[1.0, 2.0, 3.0]][..]));
    assert_eq!(c.encode(), b);
}

#[test]
fn negative_count_names_the_array_and_its_size_member() {
    let e = PointCloud::decode(&cloud_head(-1)).unwrap_err();
    assert_eq!((e.type_name, e.field.as_str()), ("chairlift.point_cloud_t", "points"));
    assert!(e.problem.contains("num_points") && e.problem.contains("negative"), "{e}");
}

#[test]
fn count_beyond_the_buffer_is_refused_before_allocating() {
    let e = PointCloud::decode(&cloud_head(i32::MAX)).unwrap_err();
    assert_eq!(e.field, "points");
    assert!(e.problem.contains("needs at least"), "{e}");
    // 2^31 points of 12 bytes would be 25 GB: the check happens first.
    assert!(e.problem.contains(&(i32::MAX as u128 * 12).to_string()), "{e}");
}

#[test]
fn truncated_buffer_names_the_element() {
    let mut b = cloud_head(2);
    b.extend_from_slice(&1.0f32.to_be_bytes());
    let mut full = b.clone();
    full.extend_from_slice(&[0; 20]);
    full.extend_from_slice(&be_i32(0));
    assert!(PointCloud::decode(&full).is_ok());
    // Enough bytes in total for the count check, but cut inside points[1]:
    let cut = &full[..b.len() + 4 * 3 + 2];
    let e = PointCloud::decode(&cut[..cut.len()]).unwrap_err();
    assert!(e.field == "points" || e.field.starts_with("points["), "{e}");
    let e = PointCloud::decode(&full[..full.len() - 2]).unwrap_err();
    assert_eq!(e.field, "num_normals", "{e}");
    assert!(e.problem.contains("truncated"), "{e}");
}

#[test]
fn string_problems_are_named() {
    let no_nul = Heartbeat::decode(&heartbeat_with_process(3, b"abc")).unwrap_err();
    assert_eq!(no_nul.field, "process");
    assert!(no_nul.problem.contains("NUL-terminated"), "{no_nul}");

    let bad_utf8 = Heartbeat::decode(&heartbeat_with_process(3, &[0xff, 0xfe, 0])).unwrap_err();
    assert_eq!(bad_utf8.field, "process");
    assert!(bad_utf8.problem.contains("UTF-8"), "{bad_utf8}");

    let zero = Heartbeat::decode(&heartbeat_with_process(0, &[])).unwrap_err();
    assert!(zero.problem.contains("below 1"), "{zero}");

    let interior = Heartbeat::decode(&heartbeat_with_process(3, b"a\0\0")).unwrap_err();
    assert!(interior.problem.contains("NUL byte at offset 1"), "{interior}");

    let long = Heartbeat::decode(&heartbeat_with_process(i32::MAX, b"x\0")).unwrap_err();
    assert!(long.problem.contains("truncated"), "{long}");
}

#[test]
fn fingerprint_and_trailing_bytes() {
    let b = Heartbeat::filled(3).encode();
    let e = PointCloud::decode(&b).unwrap_err();
    assert_eq!(e.field, "(fingerprint)");
    assert!(e.problem.contains(&format!("{:#018x}", Heartbeat::FINGERPRINT)), "{e}");
    let e = Heartbeat::decode(&b[..5]).unwrap_err();
    assert_eq!(e.field, "(fingerprint)");
    let mut longer = b.clone();
    longer.push(0);
    assert_eq!(Heartbeat::decode(&longer).unwrap_err().field, "(end)");
    assert!(Heartbeat::decode(&[]).is_err());
}

#[test]
fn nested_errors_carry_the_whole_path() {
    let mut seed = 0;
    let set = loop {
        let s = DualGraspSet::filled(seed);
        // One grasp whose first arm has contacts and strings: bytes beyond the
        // minimum size, so a cut inside arms[1] passes the upfront size check.
        if s.num_grasps == 1 && s.grasps[0].arms[0].num_contacts >= 2 && s.grasps[0].arms[1].num_contacts > 0 {
            break s;
        }
        seed += 1;
    };
    let b = set.encode();
    // Every prefix fails; the fields named go down into the nested arrays.
    let fields: Vec<String> = (8..b.len()).filter_map(|n| DualGraspSet::decode(&b[..n]).err()).map(|e| e.field).collect();
    for want in ["grasps", "grasps[0].arms[1].rotation[2][1]", "grasps[0].arms[1].contacts", "grasps[0].reachable"] {
        assert!(fields.iter().any(|f| f == want), "no prefix failed at {want}: {fields:?}");
    }
}

#[test]
fn inconsistent_messages_are_refused_on_encode() {
    let mut c = PointCloud { num_points: 2, points: vec![[0.0; 3]], ..Default::default() };
    let e = c.try_encode().unwrap_err();
    assert_eq!((e.type_name, e.field.as_str()), ("chairlift.point_cloud_t", "points"));
    assert!(e.problem.contains("num_points is 2"), "{e}");
    c.num_points = 1;
    assert!(c.try_encode().is_ok());
    c.frame = "wor\0ld".into();
    assert_eq!(c.try_encode().unwrap_err().field, "frame");

    let mut d = lcmtypes::DepthFrame { width: 2, height: 1, depth_mm: vec![vec![1, 2, 3]], ..Default::default() };
    assert_eq!(d.try_encode().unwrap_err().field, "depth_mm[0]");
    d.depth_mm[0].pop();
    assert!(d.try_encode().is_ok());

    let mut set = DualGraspSet::filled(0);
    set.grasps = vec![Default::default()];
    set.num_grasps = 1;
    set.grasps[0].arms[1].num_contacts = 1;
    assert_eq!(set.try_encode().unwrap_err().field, "grasps[0].arms[1].contacts");
}

#[test]
#[should_panic(expected = "cannot encode chairlift.point_cloud_t.points")]
fn encode_panics_with_the_field_on_a_programming_error() {
    let c = PointCloud { num_points: 1, ..Default::default() };
    let _ = c.encode();
}

#[test]
fn constants_are_generated() {
    assert_eq!(lcmtypes::DepthFrame::NO_RETURN, 0i16);
    assert_eq!(lcmtypes::EpisodeStatus::STAGE_DONE, 10i8);
    assert_eq!(lcmtypes::GripperCommand::ACTION_OPEN, 3i8);
    assert_eq!(lcmtypes::JointState::NUM_JOINTS, 6i32);
    use lcmtypes::chairlift_fixture::Everything as E;
    assert_eq!((E::I8, E::I16, E::I32, E::I32_HEX, E::I64), (-128, 0x7fff, -7, -16, i64::MAX));
    assert_eq!((E::F, E::D), (1500.0f32, -2.25f64));
}
