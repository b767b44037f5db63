//! A C program over lcm-gen's C bindings that fills every struct exactly as the
//! generated Rust `Fill` does (same SplitMix64 stream, same field order, row-major
//! arrays) and prints, per type and seed, the fingerprint and the encoding.
//!
//! Output lines (hex lowercase):
//! - `hash <package.type> <fingerprint as 16 hex digits>`
//! - `enc <package.type> <seed> <hex of chairlift_x_t_encode output>`
//!
//! Run with the argument `decode`, it instead reads lines `<package.type> <hex>`
//! from stdin, decodes each with the C decoder, encodes it again and prints
//! `dec <package.type> <status> <hex>` (status 0 = decoded).

use super::ast::{Dim, Member, Primitive, StructDef, TypeRef};
use super::Schema;
use std::fmt::Write;

/// lcm-gen's C name of a type: `package_name`.
pub fn c_name(package: &str, name: &str) -> String {
    if package.is_empty() {
        name.to_string()
    } else {
        format!("{}_{}", package.replace('.', "_"), name)
    }
}

fn fill_stmt(s: &StructDef, m: &Member, k: usize, lv: &str, all_const: bool) -> String {
    if k == m.dims.len() {
        return match &m.ty {
            TypeRef::Primitive(p) if s.is_count(&m.name) && m.dims.is_empty() => {
                format!("{lv} = ({})rng_count(r);", c_prim(*p))
            }
            TypeRef::Primitive(p) => format!("{lv} = rng_{}(r);", c_fn(*p)),
            TypeRef::Struct { package, name } => format!("fill_{}(&{lv}, r);", c_name(package, name)),
        };
    }
    let size = match &m.dims[k] {
        Dim::Const { size, .. } => size.to_string(),
        Dim::Var { member } => format!("(int)p->{member}"),
    };
    let alloc = if all_const {
        String::new()
    } else {
        format!("{lv} = calloc(({size}) > 0 ? ({size}) : 1, sizeof(*{lv})); ")
    };
    let inner = fill_stmt(s, m, k + 1, &format!("{lv}[i{k}]"), all_const);
    format!("{alloc}for (int i{k} = 0; i{k} < {size}; i{k}++) {{ {inner} }}")
}

fn c_prim(p: Primitive) -> &'static str {
    match p {
        Primitive::Int8 | Primitive::Boolean => "int8_t",
        Primitive::Int16 => "int16_t",
        Primitive::Int32 => "int32_t",
        Primitive::Int64 => "int64_t",
        Primitive::Byte => "uint8_t",
        Primitive::Float => "float",
        Primitive::Double => "double",
        Primitive::String => "char*",
    }
}

fn c_fn(p: Primitive) -> &'static str {
    match p {
        Primitive::Int8 => "i8",
        Primitive::Int16 => "i16",
        Primitive::Int32 => "i32",
        Primitive::Int64 => "i64",
        Primitive::Byte => "u8",
        Primitive::Float => "f32",
        Primitive::Double => "f64",
        Primitive::String => "string",
        Primitive::Boolean => "bool",
    }
}

const PRELUDE: &str = r#"#include <stdint.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

typedef struct { uint64_t s; } rng_t;
static uint64_t rng_next(rng_t *r) {
    uint64_t z = (r->s += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return z ^ (z >> 31);
}
static int8_t rng_i8(rng_t *r) { return (int8_t)(uint8_t)rng_next(r); }
static int16_t rng_i16(rng_t *r) { return (int16_t)(uint16_t)rng_next(r); }
static int32_t rng_i32(rng_t *r) { return (int32_t)(uint32_t)rng_next(r); }
static int64_t rng_i64(rng_t *r) { return (int64_t)rng_next(r); }
static uint8_t rng_u8(rng_t *r) { return (uint8_t)rng_next(r); }
static int8_t rng_bool(rng_t *r) { return (int8_t)(rng_next(r) & 1); }
static float rng_f32(rng_t *r) { return (float)((int64_t)(rng_next(r) >> 41) - (1LL << 22)) / 64.0f; }
static double rng_f64(rng_t *r) { return (double)((int64_t)(rng_next(r) >> 11) - (1LL << 52)) / 1024.0; }
static uint64_t rng_count(rng_t *r) { return rng_next(r) % 4; }
static char *rng_string(rng_t *r) {
    uint64_t n = rng_next(r) % 9;
    char *s = malloc(n + 1);
    for (uint64_t i = 0; i < n; i++) s[i] = (char)('a' + rng_next(r) % 26);
    s[n] = 0;
    return s;
}
static void print_hex(const uint8_t *b, int n) {
    for (int i = 0; i < n; i++) printf("%02x", b[i]);
}
static int unhex(const char *h, uint8_t *out, int max) {
    int n = 0;
    while (h[0] && h[1] && n < max) {
        unsigned v;
        if (sscanf(h, "%2x", &v) != 1) break;
        out[n++] = (uint8_t)v;
        h += 2;
    }
    return n;
}
"#;

/// The whole C program for the structs of `schema`, filling with `seeds`.
pub fn program(schema: &Schema, seeds: &[u64]) -> String {
    let mut out = String::new();
    for s in &schema.structs {
        let _ = writeln!(out, "#include \"{}.h\"", c_name(&s.package, &s.name));
    }
    out.push_str(PRELUDE);
    for s in &schema.structs {
        let c = c_name(&s.package, &s.name);
        let _ = writeln!(out, "static void fill_{c}({c} *p, rng_t *r);");
    }
    for s in &schema.structs {
        let c = c_name(&s.package, &s.name);
        let _ = writeln!(out, "static void fill_{c}({c} *p, rng_t *r) {{\n    (void)r;");
        for m in &s.members {
            let all_const = m.dims.iter().all(|d| matches!(d, Dim::Const { .. }));
            let _ = writeln!(out, "    {}", fill_stmt(s, m, 0, &format!("p->{}", m.name), all_const));
        }
        out.push_str("}\n");
    }
    out.push_str("int main(int argc, char **argv) {\n");
    out.push_str("    if (argc > 1 && strcmp(argv[1], \"decode\") == 0) {\n");
    out.push_str("        static char line[1 << 24]; static uint8_t in[1 << 23];\n");
    out.push_str("        while (fgets(line, sizeof line, stdin)) {\n");
    out.push_str("            char *sp = strchr(line, ' '); if (!sp) continue; *sp = 0;\n");
    out.push_str("            int n = unhex(sp + 1, in, sizeof in);\n");
    for s in &schema.structs {
        let c = c_name(&s.package, &s.name);
        let _ = writeln!(
            out,
            "            if (strcmp(line, \"{full}\") == 0) {{ {c} m; memset(&m, 0, sizeof m); \
             int st = {c}_decode(in, 0, n, &m); printf(\"dec {full} %d \", st < 0 ? st : 0); \
             if (st >= 0) {{ int len = {c}_encoded_size(&m); uint8_t *b = malloc(len); {c}_encode(b, 0, len, &m); print_hex(b, len); free(b); {c}_decode_cleanup(&m); }} \
             printf(\"\\n\"); }}",
            full = s.full_name()
        );
    }
    out.push_str("        }\n        return 0;\n    }\n");
    for s in &schema.structs {
        let c = c_name(&s.package, &s.name);
        let full = s.full_name();
        let _ = writeln!(
            out,
            "    printf(\"hash {full} %016llx\\n\", (unsigned long long)__{c}_get_hash());"
        );
        let seed_list: Vec<String> = seeds.iter().map(|s| format!("{s}ULL")).collect();
        let _ = writeln!(
            out,
            "    {{ static const uint64_t seeds[] = {{ {} }}; for (unsigned k = 0; k < sizeof seeds / sizeof seeds[0]; k++) {{ \
             rng_t r = {{ seeds[k] }}; {c} m; memset(&m, 0, sizeof m); fill_{c}(&m, &r); \
             int len = {c}_encoded_size(&m); uint8_t *b = malloc(len); int w = {c}_encode(b, 0, len, &m); \
             if (w != len) {{ fprintf(stderr, \"{full}: encode returned %d, size %d\\n\", w, len); return 1; }} \
             printf(\"enc {full} %llu \", (unsigned long long)seeds[k]); print_hex(b, len); printf(\"\\n\"); free(b); }} }}",
            seed_list.join(", ")
        );
    }
    out.push_str("    return 0;\n}\n");
    out
}
