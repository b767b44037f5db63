//! The LCM fingerprint, exactly as lcm-gen computes it.
//!
//! Base hash (lcmgen.c `lcm_struct_hash`): start at 0x12345678; for every member
//! hash its name, its type name if primitive (not for nested types, so renaming a
//! type keeps the hash), the number of dimensions, and each dimension's mode
//! (0 const, 1 variable) and size text. `hash_update(v, c) = ((v << 8) ^ (v >> 55)) + c`
//! on a signed 64-bit `v` (arithmetic shift) with `c` a signed C `char`; a string
//! is hashed as its length (truncated to a char) and then its bytes.
//!
//! Fingerprint (the generated `_get_hash_recursive`): `base + sum of the recursive
//! hashes of all non-primitive members` (each occurrence; 0 for a type already on
//! the path, which stops cycles), then rotated left by one bit.

use super::ast::{StructDef, TypeRef};

fn hash_update(v: i64, c: i8) -> i64 {
    ((v << 8) ^ (v >> 55)).wrapping_add(c as i64)
}

fn hash_string_update(mut v: i64, s: &str) -> i64 {
    v = hash_update(v, s.len() as u8 as i8);
    for b in s.bytes() {
        v = hash_update(v, b as i8);
    }
    v
}

/// lcm-gen's per-struct base hash.
pub fn base_hash(s: &StructDef) -> u64 {
    let mut v: i64 = 0x12345678;
    for m in &s.members {
        v = hash_string_update(v, &m.name);
        if let TypeRef::Primitive(p) = &m.ty {
            v = hash_string_update(v, p.lcm_name());
        }
        v = hash_update(v, m.dims.len() as u8 as i8);
        for d in &m.dims {
            v = hash_update(v, d.mode() as i8);
            v = hash_string_update(v, d.size_text());
        }
    }
    v as u64
}

/// The fingerprint of `s` as sent on the wire; `lookup` resolves nested types.
/// Returns `Err(type name)` for a nested type `lookup` does not know.
pub fn fingerprint<'a>(
    s: &'a StructDef,
    lookup: &dyn Fn(&str, &str) -> Option<&'a StructDef>,
) -> Result<u64, String> {
    fn rec<'a>(
        s: &'a StructDef,
        lookup: &dyn Fn(&str, &str) -> Option<&'a StructDef>,
        path: &mut Vec<String>,
    ) -> Result<u64, String> {
        let me = s.full_name();
        if path.contains(&me) {
            return Ok(0);
        }
        path.push(me);
        let mut h = base_hash(s);
        for m in &s.members {
            if let TypeRef::Struct { package, name } = &m.ty {
                let inner = lookup(package, name).ok_or_else(|| format!("{package}.{name}"))?;
                h = h.wrapping_add(rec(inner, lookup, path)?);
            }
        }
        path.pop();
        Ok(h.rotate_left(1))
    }
    rec(s, lookup, &mut Vec::new())
}
