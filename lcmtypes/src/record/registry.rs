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
