//! Rust emitter: one module per LCM package.
//!
//! Per struct `foo_bar_t` it emits `FooBar` with one public field per member
//! (names kept, Rust keywords as raw identifiers), the constants as associated
//! consts, and `encode_body` / `decode_body` / `validate_body` (the wire body
//! without fingerprint, used for nesting), `validate`, `try_encode`, `Default`,
//! `lcmtypes::Message` and `lcmtypes::fill::Fill`.
//!
//! Representation: a fixed dimension `[N]` becomes `[T; N]`, a variable one
//! `Vec<T>`, outermost first: `double p[n][3]` is `Vec<[f64; 3]>`, `int16_t
//! d[h][w]` is `Vec<Vec<i16>>`. Count members stay explicit fields (as in every
//! LCM binding); `validate` checks they match the vector lengths.

use super::ast::{ConstValue, Dim, Member, Primitive, StructDef, TypeRef};
use super::{CodegenError, Schema};
use std::fmt::Write;

const RUST_KEYWORDS: &[&str] = &[
    "as", "break", "const", "continue", "else", "enum", "extern", "false", "fn", "for", "if", "impl", "in", "let",
    "loop", "match", "mod", "move", "mut", "pub", "ref", "return", "static", "struct", "trait", "true", "type",
    "unsafe", "use", "where", "while", "async", "await", "dyn", "abstract", "become", "box", "do", "final", "macro",
    "override", "priv", "typeof", "unsized", "virtual", "yield", "try", "gen",
];

/// `depth_frame_t` → `DepthFrame`.
pub fn rust_type_name(lcm_name: &str) -> String {
    let base = lcm_name.strip_suffix("_t").filter(|b| !b.is_empty()).unwrap_or(lcm_name);
    let mut out = String::new();
    for part in base.split('_').filter(|p| !p.is_empty()) {
        let mut c = part.chars();
        if let Some(first) = c.next() {
            out.extend(first.to_uppercase());
            out.push_str(c.as_str());
        }
    }
    if out.is_empty() || out.starts_with(|c: char| c.is_ascii_digit()) {
        out.insert(0, 'T');
    }
    out
}

/// A package name as a Rust module path segment (`a.b` → `a_b`).
pub fn module_name(package: &str) -> String {
    package.replace('.', "_")
}

fn field_ident(name: &str) -> Result<String, CodegenError> {
    if matches!(name, "self" | "Self" | "super" | "crate") {
        return Err(CodegenError::Unsupported { what: format!("member name `{name}` cannot be a Rust identifier") });
    }
    Ok(if RUST_KEYWORDS.contains(&name) { format!("r#{name}") } else { name.to_string() })
}

fn prim_rust(p: Primitive) -> &'static str {
    match p {
        Primitive::Int8 => "i8",
        Primitive::Int16 => "i16",
        Primitive::Int32 => "i32",
        Primitive::Int64 => "i64",
        Primitive::Byte => "u8",
        Primitive::Float => "f32",
        Primitive::Double => "f64",
        Primitive::String => "String",
        Primitive::Boolean => "bool",
    }
}

/// Method suffix of the wire reader/writer and fill generator for `p`.
fn prim_fn(p: Primitive) -> &'static str {
    match p {
        Primitive::String => "string",
        Primitive::Boolean => "bool",
        other => prim_rust(other),
    }
}

struct Ctx<'a> {
    schema: &'a Schema,
    package: &'a str,
}

impl Ctx<'_> {
    fn elem_type(&self, ty: &TypeRef) -> String {
        match ty {
            TypeRef::Primitive(p) => prim_rust(*p).to_string(),
            TypeRef::Struct { package, name } if package == self.package => rust_type_name(name),
            TypeRef::Struct { package, name } => format!("super::{}::{}", module_name(package), rust_type_name(name)),
        }
    }

    /// Rust type of a member from dimension `k` inward.
    fn member_type(&self, m: &Member, k: usize) -> String {
        let mut t = self.elem_type(&m.ty);
        for d in m.dims[k..].iter().rev() {
            t = match d {
                Dim::Const { size, .. } => format!("[{t}; {size}]"),
                Dim::Var { .. } => format!("Vec<{t}>"),
            };
        }
        t
    }

    fn default_expr(&self, m: &Member, k: usize) -> String {
        match m.dims.get(k) {
            None => "Default::default()".into(),
            Some(Dim::Const { .. }) => format!("std::array::from_fn(|_| {})", self.default_expr(m, k + 1)),
            Some(Dim::Var { .. }) => "Vec::new()".into(),
        }
    }
}

/// `"name"` or `format!("name[{}][{}]", i0, i1)` for the element at depth `k`.
fn path_expr(name: &str, k: usize) -> String {
    if k == 0 {
        format!("{name:?}")
    } else {
        let brackets = "[{}]".repeat(k);
        let idx: Vec<String> = (0..k).map(|i| format!("i{i}")).collect();
        format!("format!(\"{name}{brackets}\", {})", idx.join(", "))
    }
}

fn encode_expr(ctx: &Ctx, m: &Member, k: usize, expr: &str) -> String {
    if k == m.dims.len() {
        return match &m.ty {
            TypeRef::Primitive(Primitive::String) => format!("crate::wire::put_string(buf, {expr});"),
            TypeRef::Primitive(p) => format!("crate::wire::put_{}(buf, *{expr});", prim_fn(*p)),
            TypeRef::Struct { .. } => format!("({expr}).encode_body(buf);"),
        };
    }
    let _ = ctx;
    format!("for e{k} in ({expr}).iter() {{ {} }}", encode_expr(ctx, m, k + 1, &format!("e{k}")))
}

fn decode_expr(ctx: &Ctx, m: &Member, k: usize) -> String {
    if k == m.dims.len() {
        let path = path_expr(&m.name, k);
        return match &m.ty {
            TypeRef::Primitive(p) => {
                format!("r.{}().map_err(|p| crate::wire::FieldError::new({path}, p))?", prim_fn(*p))
            }
            TypeRef::Struct { .. } => {
                format!("{}::decode_body(r).map_err(|e| e.within({path}))?", ctx.elem_type(&m.ty))
            }
        };
    }
    let inner = decode_expr(ctx, m, k + 1);
    match &m.dims[k] {
        Dim::Const { size, .. } => format!(
            "{{ let mut a{k}: {} = {}; for i{k} in 0..{size} {{ a{k}[i{k}] = {inner}; }} a{k} }}",
            ctx.member_type(m, k),
            ctx.default_expr(m, k)
        ),
        Dim::Var { member } => format!(
            "{{ let n{k} = m_{member} as usize; let mut v{k} = Vec::with_capacity(n{k}); \
             for i{k} in 0..n{k} {{ v{k}.push({inner}); }} v{k} }}"
        ),
    }
}

/// Does a value of this member from dimension `k` inward need checking?
fn needs_validate(m: &Member, k: usize) -> bool {
    m.dims[k..].iter().any(|d| matches!(d, Dim::Var { .. }))
        || matches!(m.ty, TypeRef::Primitive(Primitive::String) | TypeRef::Struct { .. })
}

fn validate_stmt(m: &Member, k: usize, expr: &str) -> String {
    if !needs_validate(m, k) {
        return String::new();
    }
    let path = path_expr(&m.name, k);
    if k == m.dims.len() {
        return match &m.ty {
            TypeRef::Primitive(_) => {
                format!("crate::wire::check_string({expr}).map_err(|p| crate::wire::FieldError::new({path}, p))?;")
            }
            TypeRef::Struct { .. } => format!("({expr}).validate_body().map_err(|e| e.within({path}))?;"),
        };
    }
    let check = match &m.dims[k] {
        Dim::Var { member } => format!(
            "crate::wire::check_len(({expr}).len(), {member:?}, self.{} as i64).map_err(|p| crate::wire::FieldError::new({path}, p))?; ",
            field_ident(member).unwrap_or_default()
        ),
        Dim::Const { .. } => String::new(),
    };
    let inner = validate_stmt(m, k + 1, &format!("e{k}"));
    if inner.is_empty() {
        check
    } else {
        format!("{check}for (i{k}, e{k}) in ({expr}).iter().enumerate() {{ let _ = i{k}; {inner} }}")
    }
}

fn fill_expr(ctx: &Ctx, s: &StructDef, m: &Member, k: usize) -> String {
    if k == m.dims.len() {
        return match &m.ty {
            TypeRef::Primitive(p) if s.is_count(&m.name) && m.dims.is_empty() => {
                format!("rng.count() as {}", prim_rust(*p))
            }
            TypeRef::Primitive(p) => format!("rng.{}()", prim_fn(*p)),
            TypeRef::Struct { .. } => format!("<{} as crate::fill::Fill>::fill(rng)", ctx.elem_type(&m.ty)),
        };
    }
    let inner = fill_expr(ctx, s, m, k + 1);
    match &m.dims[k] {
        Dim::Const { .. } => format!("std::array::from_fn(|_| {inner})"),
        Dim::Var { member } => format!("(0..m_{member} as usize).map(|_| {inner}).collect::<Vec<_>>()"),
    }
}

fn doc_lines(out: &mut String, indent: &str, doc: &Option<String>) {
    if let Some(d) = doc {
        for line in d.lines() {
            let _ = writeln!(out, "{indent}#[doc = {:?}]", format!(" {line}"));
        }
    }
}

fn const_literal(p: Primitive, v: &ConstValue) -> String {
    match (p, v) {
        (_, ConstValue::Int(i)) => format!("{i}"),
        (Primitive::Float, ConstValue::Float(f)) => format!("{:?}f32", *f as f32),
        (_, ConstValue::Float(f)) => format!("{f:?}f64"),
    }
}

fn emit_struct(ctx: &Ctx, s: &StructDef, source: &str, out: &mut String) -> Result<(), CodegenError> {
    if ctx.schema.is_recursive(s) {
        return Err(CodegenError::Recursive { struct_name: s.full_name() });
    }
    let rname = rust_type_name(&s.name);
    let full = s.full_name();
    let fp = ctx.schema.fingerprint(s);
    let base = super::hash::base_hash(s);
    let min = ctx.schema.min_body_size(s);
    let fields: Vec<String> = s.members.iter().map(|m| field_ident(&m.name)).collect::<Result<_, _>>()?;

    // The struct.
    doc_lines(out, "", &s.doc);
    let _ = writeln!(out, "#[doc = {:?}]", format!("\n LCM type `{full}`, generated from `{}`.", file_name(&s.file)));
    out.push_str("#[derive(Debug, Clone, PartialEq)]\n#[allow(non_snake_case)]\n");
    let _ = writeln!(out, "pub struct {rname} {{");
    for (m, f) in s.members.iter().zip(&fields) {
        doc_lines(out, "    ", &m.doc);
        let _ = writeln!(out, "    pub {f}: {},", ctx.member_type(m, 0));
    }
    out.push_str("}\n\n");

    // Constants and wire functions.
    let _ = writeln!(out, "#[allow(non_snake_case, clippy::all)]\nimpl {rname} {{");
    for c in &s.constants {
        doc_lines(out, "    ", &c.doc);
        let _ = writeln!(out, "    pub const {}: {} = {};", c.name, prim_rust(c.ty), const_literal(c.ty, &c.value));
    }
    let _ = writeln!(out, "    /// lcm-gen's base hash of this type (before adding nested types and rotating).");
    let _ = writeln!(out, "    pub const BASE_HASH: u64 = {base:#018x};");
    let _ = writeln!(out, "    /// Smallest encoded size without the fingerprint, bytes.");
    let _ = writeln!(out, "    pub const MIN_BODY_SIZE: usize = {min};");
    let _ = writeln!(out, "    /// The `.lcm` source this type was generated from.");
    let _ = writeln!(out, "    pub const LCM_SOURCE: &'static str = {source:?};");

    let _ = writeln!(out, "\n    #[doc(hidden)]\n    pub fn encode_body(&self, buf: &mut Vec<u8>) {{");
    if s.members.is_empty() {
        out.push_str("        let _ = buf;\n");
    }
    for (m, f) in s.members.iter().zip(&fields) {
        let _ = writeln!(out, "        {}", encode_expr(ctx, m, 0, &format!("&self.{f}")));
    }
    out.push_str("    }\n");

    let _ = writeln!(
        out,
        "\n    #[doc(hidden)]\n    pub fn decode_body(r: &mut crate::wire::Reader<'_>) -> Result<Self, crate::wire::FieldError> {{"
    );
    if s.members.is_empty() {
        out.push_str("        let _ = r;\n");
    }
    for m in &s.members {
        let var_dims: Vec<String> = m
            .dims
            .iter()
            .map(|d| match d {
                Dim::Var { member } => format!("({member:?}, m_{member} as i64)"),
                Dim::Const { text, size } => format!("({text:?}, {size}i64)"),
            })
            .collect();
        if m.dims.iter().any(|d| matches!(d, Dim::Var { .. })) {
            let _ = writeln!(
                out,
                "        r.check_array(&[{}], {}).map_err(|p| crate::wire::FieldError::new({:?}, p))?;",
                var_dims.join(", "),
                ctx.schema.element_min_size(&m.ty),
                m.name
            );
        }
        let _ = writeln!(out, "        let m_{}: {} = {};", m.name, ctx.member_type(m, 0), decode_expr(ctx, m, 0));
    }
    let inits: Vec<String> = s.members.iter().zip(&fields).map(|(m, f)| format!("{f}: m_{}", m.name)).collect();
    let _ = writeln!(out, "        Ok(Self {{ {} }})\n    }}", inits.join(", "));

    let _ = writeln!(out, "\n    #[doc(hidden)]\n    pub fn validate_body(&self) -> Result<(), crate::wire::FieldError> {{");
    for (m, f) in s.members.iter().zip(&fields) {
        let st = validate_stmt(m, 0, &format!("&self.{f}"));
        if !st.is_empty() {
            let _ = writeln!(out, "        {st}");
        }
    }
    out.push_str("        Ok(())\n    }\n");

    let _ = writeln!(
        out,
        "\n    /// Check that every count member matches its array's length and every string\n    \
         /// is encodable (no NUL byte); names the first field that does not.\n    \
         pub fn validate(&self) -> Result<(), crate::EncodeError> {{\n        \
         self.validate_body().map_err(|e| e.into_encode_error({full:?}))\n    }}"
    );
    let _ = writeln!(
        out,
        "\n    /// Encode with the fingerprint in front, or say which field is inconsistent.\n    \
         pub fn try_encode(&self) -> Result<Vec<u8>, crate::EncodeError> {{\n        \
         self.validate()?;\n        \
         let mut buf = Vec::with_capacity(8 + Self::MIN_BODY_SIZE);\n        \
         buf.extend_from_slice(&<Self as crate::Message>::FINGERPRINT.to_be_bytes());\n        \
         self.encode_body(&mut buf);\n        \
         Ok(buf)\n    }}"
    );
    out.push_str("}\n\n");

    // Default.
    let defaults: Vec<String> =
        s.members.iter().zip(&fields).map(|(m, f)| format!("{f}: {}", ctx.default_expr(m, 0))).collect();
    let _ = writeln!(
        out,
        "#[allow(clippy::all)]\nimpl Default for {rname} {{\n    fn default() -> Self {{\n        Self {{ {} }}\n    }}\n}}\n",
        defaults.join(", ")
    );

    // Message.
    let _ = writeln!(
        out,
        "#[allow(clippy::all)]\nimpl crate::Message for {rname} {{\n    \
         const FINGERPRINT: u64 = {fp:#018x};\n    \
         const NAME: &'static str = {full:?};\n    \
         /// # Panics\n    \
         /// When a count member does not match its array's length or a string holds a\n    \
         /// NUL byte (a programming error; use `try_encode` to get it as an error).\n    \
         fn encode(&self) -> Vec<u8> {{\n        \
         match self.try_encode() {{\n            Ok(b) => b,\n            Err(e) => panic!(\"{{e}}\"),\n        }}\n    }}\n    \
         fn try_encode(&self) -> Result<Vec<u8>, crate::EncodeError> {{\n        {rname}::try_encode(self)\n    }}\n    \
         fn decode(buf: &[u8]) -> Result<Self, crate::DecodeError> {{\n        \
         crate::wire::decode_message(buf, {full:?}, {fp:#018x}, Self::decode_body)\n    }}\n}}\n"
    );

    // Fill.
    let _ = writeln!(
        out,
        "#[allow(non_snake_case, clippy::all)]\nimpl crate::fill::Fill for {rname} {{\n    fn fill(rng: &mut crate::fill::FillRng) -> Self {{"
    );
    if s.members.is_empty() {
        out.push_str("        let _ = rng;\n");
    }
    for m in &s.members {
        let _ = writeln!(out, "        let m_{}: {} = {};", m.name, ctx.member_type(m, 0), fill_expr(ctx, s, m, 0));
    }
    let _ = writeln!(out, "        Self {{ {} }}\n    }}\n}}\n", inits.join(", "));
    Ok(())
}

fn file_name(path: &str) -> &str {
    path.rsplit(['/', '\\']).next().unwrap_or(path)
}

/// Rust source for every struct of `package` (to be `include!`d inside a module
/// of the crate `lcmtypes`). Also emits `TYPES` (name, fingerprint, source of
/// each type), `dispatch_*` helpers keyed by type name, and the macro
/// `for_each_<package>_type!`.
pub fn emit_package(schema: &Schema, package: &str) -> Result<String, CodegenError> {
    let ctx = Ctx { schema, package };
    let mut out = String::from("// @generated by lcmtypes/build.rs from the .lcm files. Do not edit.\n\n");
    let mut names = Vec::new();
    let mut rust_names: Vec<String> = Vec::new();
    for (i, s) in schema.structs.iter().enumerate() {
        if s.package != package {
            continue;
        }
        let rname = rust_type_name(&s.name);
        if rust_names.contains(&rname) {
            return Err(CodegenError::Unsupported {
                what: format!("{}: Rust name `{rname}` is taken by another type of the package", s.full_name()),
            });
        }
        emit_struct(&ctx, s, &schema.sources[i], &mut out)?;
        names.push((s.full_name(), rname.clone()));
        rust_names.push(rname);
    }

    out.push_str("/// Every type of this package: name, fingerprint, `.lcm` source.\npub const TYPES: &[crate::TypeInfo] = &[\n");
    for (full, r) in &names {
        let _ = writeln!(
            out,
            "    crate::TypeInfo {{ name: {full:?}, fingerprint: <{r} as crate::Message>::FINGERPRINT, lcm_source: {r}::LCM_SOURCE }},"
        );
    }
    out.push_str("];\n\n");

    out.push_str(
        "/// Encode the message `Fill`ed from `seed` of the type called `name`.\n#[doc(hidden)]\n\
         pub fn dispatch_filled_encoding(name: &str, seed: u64) -> Option<Vec<u8>> {\n    match name {\n",
    );
    for (full, r) in &names {
        let _ = writeln!(
            out,
            "        {full:?} => Some(crate::Message::encode(&<{r} as crate::fill::Fill>::filled(seed))),"
        );
    }
    out.push_str("        _ => None,\n    }\n}\n\n");
    out.push_str(
        "/// Decode `buf` as the type called `name`, compare with the message `Fill`ed from\n\
         /// `seed`, and encode it again.\n#[doc(hidden)]\n\
         pub fn dispatch_decode_compare(name: &str, buf: &[u8], seed: u64) -> Option<Result<(bool, Vec<u8>), crate::DecodeError>> {\n    match name {\n",
    );
    for (full, r) in &names {
        let _ = writeln!(
            out,
            "        {full:?} => Some(<{r} as crate::Message>::decode(buf).map(|m| (m == <{r} as crate::fill::Fill>::filled(seed), crate::Message::encode(&m)))),"
        );
    }
    out.push_str("        _ => None,\n    }\n}\n\n");

    let mac = format!("for_each_{}_type", module_name(package));
    let _ = writeln!(
        out,
        "/// Call `$m!(path::Type)` for every type of package `{package}`.\n#[macro_export]\nmacro_rules! {mac} {{\n    ($m:ident) => {{"
    );
    for (_, r) in &names {
        let _ = writeln!(out, "        $m!($crate::{}::{r});", module_name(package));
    }
    out.push_str("    };\n}\n");
    Ok(out)
}
