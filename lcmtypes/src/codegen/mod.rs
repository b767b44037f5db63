//! Code generation from `.lcm` files: a parser for the LCM type language, the
//! lcm-gen fingerprint, and emitters.
//!
//! This module is compiled twice: by `build.rs` (through `#[path]`), which
//! generates the Rust types at build time, and as `lcmtypes::codegen`, so tests
//! can parse the same files and generate the C fill program for the
//! compatibility tests. It depends on nothing outside `std`.
//!
//! - [`parse`]: tokenizer and parser with lcm-gen's semantic checks → [`ast`].
//! - [`hash`]: base hash and recursive fingerprint, bit for bit as lcm-gen.
//! - [`rust`]: Rust structs, constants, encode/decode/validate/fill.
//! - [`c_fill`]: a C program that fills lcm-gen's C structs exactly as the
//!   generated Rust `Fill` does, encodes them with lcm-gen's C encoders and
//!   prints the bytes (used by the compatibility tests).
#![allow(dead_code, unused_imports)]

pub mod ast;
pub mod c_fill;
pub mod hash;
pub mod parse;
pub mod rust;

pub use ast::{ConstDef, ConstValue, Dim, Member, Primitive, StructDef, TypeRef};
pub use parse::{parse_source, ParseError};

use std::fmt;
use std::path::{Path, PathBuf};

/// Anything that stops code generation; names the file, type or member.
#[derive(Debug)]
pub enum CodegenError {
    Io { path: PathBuf, error: std::io::Error },
    Parse(ParseError),
    UnknownType { file: String, struct_name: String, member: String, type_name: String },
    DuplicateStruct { name: String, files: (String, String) },
    Recursive { struct_name: String },
    Unsupported { what: String },
}

impl fmt::Display for CodegenError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            CodegenError::Io { path, error } => write!(f, "{}: {error}", path.display()),
            CodegenError::Parse(e) => write!(f, "{e}"),
            CodegenError::UnknownType { file, struct_name, member, type_name } => {
                write!(f, "{file}: {struct_name}.{member}: unknown type `{type_name}` (no .lcm file defines it)")
            }
            CodegenError::DuplicateStruct { name, files } => {
                write!(f, "type `{name}` is defined in both {} and {}", files.0, files.1)
            }
            CodegenError::Recursive { struct_name } => {
                write!(f, "{struct_name}: recursive types are not supported by the Rust generator")
            }
            CodegenError::Unsupported { what } => write!(f, "{what}"),
        }
    }
}

impl std::error::Error for CodegenError {}

impl From<ParseError> for CodegenError {
    fn from(e: ParseError) -> Self {
        CodegenError::Parse(e)
    }
}

/// A set of types parsed from `.lcm` files, with all nested types resolved.
#[derive(Debug, Clone)]
pub struct Schema {
    pub structs: Vec<StructDef>,
    /// The source text of each struct's file, by index of `structs`.
    pub sources: Vec<String>,
}

impl Schema {
    /// Parse every `*.lcm` file directly inside `dir` (sorted by name).
    pub fn load_dir(dir: &Path) -> Result<Schema, CodegenError> {
        let mut files: Vec<PathBuf> = std::fs::read_dir(dir)
            .map_err(|error| CodegenError::Io { path: dir.into(), error })?
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| p.extension().is_some_and(|x| x == "lcm"))
            .collect();
        files.sort();
        Schema::load_files(&files)
    }

    pub fn load_files(files: &[PathBuf]) -> Result<Schema, CodegenError> {
        let mut sources = Vec::new();
        for path in files {
            let text = std::fs::read_to_string(path).map_err(|error| CodegenError::Io { path: path.clone(), error })?;
            sources.push((path.display().to_string(), text));
        }
        Schema::from_sources(&sources)
    }

    /// Parse `(file name, text)` pairs and resolve the nested types.
    pub fn from_sources(sources: &[(String, String)]) -> Result<Schema, CodegenError> {
        let mut structs: Vec<StructDef> = Vec::new();
        let mut texts = Vec::new();
        for (file, text) in sources {
            for s in parse_source(file, text)? {
                if let Some(o) = structs.iter().find(|o| o.full_name() == s.full_name()) {
                    return Err(CodegenError::DuplicateStruct {
                        name: s.full_name(),
                        files: (o.file.clone(), s.file.clone()),
                    });
                }
                structs.push(s);
                texts.push(text.clone());
            }
        }
        let schema = Schema { structs, sources: texts };
        for s in &schema.structs {
            for m in &s.members {
                if let TypeRef::Struct { package, name } = &m.ty {
                    if schema.lookup(package, name).is_none() {
                        return Err(CodegenError::UnknownType {
                            file: s.file.clone(),
                            struct_name: s.full_name(),
                            member: m.name.clone(),
                            type_name: if package.is_empty() { name.clone() } else { format!("{package}.{name}") },
                        });
                    }
                }
            }
        }
        Ok(schema)
    }

    pub fn lookup(&self, package: &str, name: &str) -> Option<&StructDef> {
        self.structs.iter().find(|s| s.package == package && s.name == name)
    }

    /// The fingerprint lcm-gen gives `s` (all nested types are resolved at load).
    pub fn fingerprint(&self, s: &StructDef) -> u64 {
        hash::fingerprint(s, &|p, n| self.lookup(p, n)).unwrap_or_else(|missing| {
            unreachable!("Schema::from_sources resolved every nested type, {missing} missing")
        })
    }

    /// Does `s` contain itself, directly or through other types?
    pub fn is_recursive(&self, s: &StructDef) -> bool {
        fn reaches(schema: &Schema, from: &StructDef, target: &str, seen: &mut Vec<String>) -> bool {
            for m in &from.members {
                if let TypeRef::Struct { package, name } = &m.ty {
                    let full = format!("{package}.{name}");
                    if full == target {
                        return true;
                    }
                    if seen.contains(&full) {
                        continue;
                    }
                    seen.push(full);
                    if let Some(inner) = schema.lookup(package, name) {
                        if reaches(schema, inner, target, seen) {
                            return true;
                        }
                    }
                }
            }
            false
        }
        reaches(self, s, &s.full_name(), &mut Vec::new())
    }

    /// Smallest encoded size of `s` without the fingerprint, bytes (empty
    /// variable arrays, empty strings). Not defined for recursive types.
    pub fn min_body_size(&self, s: &StructDef) -> usize {
        s.members
            .iter()
            .map(|m| {
                if m.dims.iter().any(|d| matches!(d, Dim::Var { .. })) {
                    return 0;
                }
                let n: usize = m.dims.iter().map(|d| if let Dim::Const { size, .. } = d { *size } else { 0 }).product();
                n * self.element_min_size(&m.ty)
            })
            .sum()
    }

    /// Smallest encoded size of one element of type `ty`, bytes.
    pub fn element_min_size(&self, ty: &TypeRef) -> usize {
        match ty {
            TypeRef::Primitive(p) => p.min_encoded_size(),
            TypeRef::Struct { package, name } => self.lookup(package, name).map_or(0, |s| self.min_body_size(s)),
        }
    }

    /// Structs of one package, in load order.
    pub fn package<'a>(&'a self, package: &'a str) -> impl Iterator<Item = &'a StructDef> + 'a {
        self.structs.iter().filter(move |s| s.package == package)
    }
}
