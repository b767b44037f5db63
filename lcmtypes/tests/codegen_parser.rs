//! The LCM parser: what it accepts, and that bad definitions give one error
//! naming the file, line and problem (as lcm-gen refuses them).

use lcmtypes::codegen::{hash, parse::parse_c_integer, ConstValue, Dim, Primitive, Schema, TypeRef};

fn parse(src: &str) -> Result<Schema, String> {
    Schema::from_sources(&[("t.lcm".to_string(), src.to_string())]).map_err(|e| e.to_string())
}

fn err(src: &str) -> String {
    parse(src).expect_err("should be refused")
}

#[test]
fn accepts_the_whole_language() {
    let s = parse(
        "// file comment\npackage p.q;\n/** doc of a */\nstruct a_t {\n  const int8_t X = -1, Y = 0x10; // two\n  const double Z = 1e-3;\n\
         int32_t n, m;  /* block */ double v[n][3], w[2][m];\n  b_t inner[n];\n  p.q.b_t other;\n  string s; boolean f; byte raw[m];\n}\n\
         struct b_t { int64_t t; }\n",
    )
    .unwrap();
    assert_eq!(s.structs.len(), 2);
    let a = &s.structs[0];
    assert_eq!((a.package.as_str(), a.name.as_str(), a.full_name()), ("p.q", "a_t", "p.q.a_t".to_string()));
    assert_eq!(a.doc.as_deref(), Some("doc of a"));
    let names: Vec<&str> = a.members.iter().map(|m| m.name.as_str()).collect();
    assert_eq!(names, ["n", "m", "v", "w", "inner", "other", "s", "f", "raw"]);
    assert_eq!(a.members[2].dims, vec![Dim::Var { member: "n".into() }, Dim::Const { text: "3".into(), size: 3 }]);
    assert_eq!(a.members[3].dims, vec![Dim::Const { text: "2".into(), size: 2 }, Dim::Var { member: "m".into() }]);
    assert_eq!(a.members[4].ty, TypeRef::Struct { package: "p.q".into(), name: "b_t".into() });
    assert_eq!(a.members[5].ty, a.members[4].ty);
    assert_eq!(a.members[8].ty, TypeRef::Primitive(Primitive::Byte));
    assert_eq!(a.constants.len(), 3);
    assert_eq!(a.constants[1].value, ConstValue::Int(16));
    assert_eq!(a.constants[2].value, ConstValue::Float(1e-3));
    assert!(a.is_count("n") && a.is_count("m") && !a.is_count("s"));
    // min size: n, m (8) + other (8) + s (5) + f (1); variable arrays count 0.
    assert_eq!(s.min_body_size(a), 22);
}

#[test]
fn c_integer_literals_follow_strtoll() {
    assert_eq!(parse_c_integer("010"), Some(8));
    assert_eq!(parse_c_integer("0x1F"), Some(31));
    assert_eq!(parse_c_integer("-12"), Some(-12));
    assert_eq!(parse_c_integer("0"), Some(0));
    assert_eq!(parse_c_integer("08"), None);
    assert_eq!(parse_c_integer("1.5"), None);
}

#[test]
fn refuses_what_lcm_gen_refuses() {
    let cases = [
        ("struct a_t { double v[n]; int32_t n; }", "declared before the array"),
        ("struct a_t { double n; float v[n]; }", "scalar integer member"),
        ("struct a_t { int32_t n[2]; float v[n]; }", "scalar integer member"),
        ("struct a_t { float v[0]; }", "must be > 0"),
        ("struct a_t { float v[]; }", "either as a constant or variable"),
        ("struct a_t { int32_t x; double x; }", "duplicate member name `x`"),
        ("struct a_t { const int32_t X = 1; double X; }", "duplicate member name `X`"),
        ("struct a_t { const int8_t X = 200; }", "out of range for int8_t"),
        ("struct a_t { const string X = 1; }", "invalid type for const"),
        ("struct a_t { const int32_t X = 1.5; }", "expected integer value"),
        ("struct a_t { int32_t x }", "expected `;`"),
        ("struct a_t { int32_t 9x; }", "invalid member name"),
        ("struct a_t { /* open", "never closed"),
        ("struct a_t { c_t x; }", "unknown type `c_t`"),
        ("struct a_t { int32_t x; }\nstruct a_t { int32_t y; }", "defined twice"),
        ("enum e_t { A, B }", "enum"),
        ("struct a_t { int32_t x; } extra", "expected `package` or `struct`"),
        ("struct a_t { int32_t x; @ }", "unexpected character"),
        ("struct a_t { int32_t x;", "end of file"),
    ];
    for (src, want) in cases {
        let e = err(src);
        assert!(e.contains(want), "{src:?}: expected an error containing {want:?}, got {e:?}");
        assert!(e.starts_with("t.lcm:"), "{e}");
    }
}

#[test]
fn errors_point_at_the_line() {
    let e = err("package p;\n\nstruct a_t {\n  int32_t a;\n  double v[k];\n}\n");
    assert!(e.starts_with("t.lcm:5:"), "{e}");
}

#[test]
fn recursive_types_hash_like_lcm_gen_but_are_refused_by_the_rust_emitter() {
    let s = parse("package p; struct node_t { int32_t n; node_t children[n]; }").unwrap();
    let node = &s.structs[0];
    assert!(s.is_recursive(node));
    // The nested occurrence is on the path, so it adds 0: fingerprint = rotl(base, 1).
    assert_eq!(s.fingerprint(node), hash::base_hash(node).rotate_left(1));
    let e = lcmtypes::codegen::rust::emit_package(&s, "p").unwrap_err().to_string();
    assert!(e.contains("recursive"), "{e}");
}

#[test]
fn hash_ignores_type_names_of_nested_types_but_not_member_names() {
    let a = parse("package p; struct a_t { b_t x; } struct b_t { int32_t y; }").unwrap();
    let renamed = parse("package p; struct a_t { c_t x; } struct c_t { int32_t y; }").unwrap();
    let member = parse("package p; struct a_t { b_t z; } struct b_t { int32_t y; }").unwrap();
    let fp = |s: &Schema| s.fingerprint(&s.structs[0]);
    assert_eq!(fp(&a), fp(&renamed));
    assert_ne!(fp(&a), fp(&member));
    // The nested type contributes its own fingerprint: a_t's is not just its base rotated.
    assert_ne!(fp(&a), hash::base_hash(&a.structs[0]).rotate_left(1));
}

#[test]
fn rust_names() {
    use lcmtypes::codegen::rust::rust_type_name;
    assert_eq!(rust_type_name("depth_frame_t"), "DepthFrame");
    assert_eq!(rust_type_name("pose_t"), "Pose");
    assert_eq!(rust_type_name("_t"), "T");
    assert_eq!(rust_type_name("x2_t"), "X2");
}
