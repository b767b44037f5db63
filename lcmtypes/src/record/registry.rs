//! The types a recorder can name: fingerprint → full name and `.lcm` text.

use std::collections::BTreeMap;

use crate::Message;

/// One known LCM type.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TypeInfo {
    /// `package.type`, e.g. `chairlift.pose_t`.
    pub name: String,
    pub fingerprint: u64,
    /// The `.lcm` text defining the type (and, after it, the types it nests).
    pub schema: String,
}

impl TypeInfo {
    pub fn of<M: Message>(schema: &str) -> Self {
        TypeInfo { name: M::NAME.to_string(), fingerprint: M::FINGERPRINT, schema: schema.to_string() }
    }
}

/// Known types by fingerprint.
#[derive(Debug, Clone, Default)]
pub struct TypeRegistry {
    by_fingerprint: BTreeMap<u64, TypeInfo>,
}

impl TypeRegistry {
    pub fn new() -> Self {
        Self::default()
    }

    /// Every type of package `chairlift` ([`crate::TYPES`]).
    pub fn chairlift() -> Self {
        Self::from_generated(crate::TYPES)
    }

    /// Generated types; each schema is the type's `.lcm` text followed by the
    /// texts of the types it nests (transitively), so the schema alone is enough
    /// to generate a decoder (`lcm-gen` accepts the concatenation).
    pub fn from_generated(types: &[crate::TypeInfo]) -> Self {
        let nested: BTreeMap<&str, Vec<String>> = types.iter().map(|t| (t.name, nested_type_names(t))).collect();
        let source: BTreeMap<&str, &str> = types.iter().map(|t| (t.name, t.lcm_source)).collect();
        let mut registry = Self::new();
        for t in types {
            let mut schema = t.lcm_source.to_string();
            let mut seen = vec![t.name.to_string()];
            let mut todo: std::collections::VecDeque<String> = nested[t.name].iter().cloned().collect();
            while let Some(name) = todo.pop_front() {
                if seen.contains(&name) {
                    continue;
                }
                if let Some(src) = source.get(name.as_str()) {
                    schema.push_str(&format!("\n// ---- nested type {name}\n"));
                    schema.push_str(src);
                    todo.extend(nested[name.as_str()].iter().cloned());
                }
                seen.push(name);
            }
            registry.insert(TypeInfo { name: t.name.to_string(), fingerprint: t.fingerprint, schema });
        }
        registry
    }

    pub fn with(mut self, info: TypeInfo) -> Self {
        self.insert(info);
        self
    }

    pub fn insert(&mut self, info: TypeInfo) {
        self.by_fingerprint.insert(info.fingerprint, info);
    }

    pub fn get(&self, fingerprint: u64) -> Option<&TypeInfo> {
        self.by_fingerprint.get(&fingerprint)
    }

    pub fn len(&self) -> usize {
        self.by_fingerprint.len()
    }

    pub fn is_empty(&self) -> bool {
        self.by_fingerprint.is_empty()
    }

    pub fn iter(&self) -> impl Iterator<Item = &TypeInfo> {
        self.by_fingerprint.values()
    }
}

/// Full names of the struct types `t`'s members use, in member order.
fn nested_type_names(t: &crate::TypeInfo) -> Vec<String> {
    let Ok(structs) = crate::codegen::parse_source(t.name, t.lcm_source) else {
        return Vec::new(); // the build already parsed it; cannot happen for generated types
    };
    let mut out = Vec::new();
    for s in structs.iter().filter(|s| s.full_name() == t.name) {
        for m in &s.members {
            if let crate::codegen::TypeRef::Struct { package, name } = &m.ty {
                let pkg = if package.is_empty() { &s.package } else { package };
                let full = if pkg.is_empty() { name.clone() } else { format!("{pkg}.{name}") };
                if !out.contains(&full) {
                    out.push(full);
                }
            }
        }
    }
    out
}
