//! The parsed form of `.lcm` files.

/// LCM's primitive types.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Primitive {
    Int8,
    Int16,
    Int32,
    Int64,
    Byte,
    Float,
    Double,
    String,
    Boolean,
}

impl Primitive {
    pub const ALL: [Primitive; 9] = [
        Primitive::Int8,
        Primitive::Int16,
        Primitive::Int32,
        Primitive::Int64,
        Primitive::Byte,
        Primitive::Float,
        Primitive::Double,
        Primitive::String,
        Primitive::Boolean,
    ];

    pub fn from_name(s: &str) -> Option<Primitive> {
        Primitive::ALL.into_iter().find(|p| p.lcm_name() == s)
    }

    /// The name in the LCM type language (the one hashed into fingerprints).
    pub fn lcm_name(self) -> &'static str {
        match self {
            Primitive::Int8 => "int8_t",
            Primitive::Int16 => "int16_t",
            Primitive::Int32 => "int32_t",
            Primitive::Int64 => "int64_t",
            Primitive::Byte => "byte",
            Primitive::Float => "float",
            Primitive::Double => "double",
            Primitive::String => "string",
            Primitive::Boolean => "boolean",
        }
    }

    /// Types a `const` may have (lcm-gen's `lcm_is_legal_const_type`).
    pub fn is_legal_const_type(self) -> bool {
        matches!(
            self,
            Primitive::Int8 | Primitive::Int16 | Primitive::Int32 | Primitive::Int64 | Primitive::Float | Primitive::Double
        )
    }

    /// Types an array-size member may have (lcm-gen's `lcm_is_array_dimension_type`).
    pub fn is_array_dimension_type(self) -> bool {
        matches!(self, Primitive::Int8 | Primitive::Int16 | Primitive::Int32 | Primitive::Int64)
    }

    pub fn int_range(self) -> Option<(i128, i128)> {
        match self {
            Primitive::Int8 => Some((i8::MIN as i128, i8::MAX as i128)),
            Primitive::Int16 => Some((i16::MIN as i128, i16::MAX as i128)),
            Primitive::Int32 => Some((i32::MIN as i128, i32::MAX as i128)),
            Primitive::Int64 => Some((i64::MIN as i128, i64::MAX as i128)),
            _ => None,
        }
    }

    /// Encoded size in bytes; strings: the minimum (length prefix and NUL).
    pub fn min_encoded_size(self) -> usize {
        match self {
            Primitive::Int8 | Primitive::Byte | Primitive::Boolean => 1,
            Primitive::Int16 => 2,
            Primitive::Int32 | Primitive::Float => 4,
            Primitive::Int64 | Primitive::Double => 8,
            Primitive::String => 5,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Eq)]
pub enum TypeRef {
    Primitive(Primitive),
    Struct { package: String, name: String },
}

/// One array dimension.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Dim {
    /// Fixed size; `text` is the size as written (hashed by lcm-gen).
    Const { text: String, size: usize },
    /// Size given by an earlier integer member.
    Var { member: String },
}

impl Dim {
    /// lcm-gen's `LCM_CONST` = 0, `LCM_VAR` = 1.
    pub fn mode(&self) -> u8 {
        match self {
            Dim::Const { .. } => 0,
            Dim::Var { .. } => 1,
        }
    }
    pub fn size_text(&self) -> &str {
        match self {
            Dim::Const { text, .. } => text,
            Dim::Var { member } => member,
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub enum ConstValue {
    Int(i64),
    Float(f64),
}

#[derive(Debug, Clone, PartialEq)]
pub struct ConstDef {
    pub ty: Primitive,
    pub name: String,
    pub value: ConstValue,
    /// The value as written.
    pub text: String,
    pub doc: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    pub name: String,
    pub ty: TypeRef,
    pub dims: Vec<Dim>,
    pub doc: Option<String>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct StructDef {
    pub package: String,
    pub name: String,
    pub doc: Option<String>,
    /// The file it came from (for messages).
    pub file: String,
    pub constants: Vec<ConstDef>,
    pub members: Vec<Member>,
}

impl StructDef {
    /// `package.name`, or `name` without a package.
    pub fn full_name(&self) -> String {
        if self.package.is_empty() {
            self.name.clone()
        } else {
            format!("{}.{}", self.package, self.name)
        }
    }

    /// Members used as the size of some array of this struct.
    pub fn is_count(&self, member: &str) -> bool {
        self.members
            .iter()
            .any(|m| m.dims.iter().any(|d| matches!(d, Dim::Var { member: c } if c == member)))
    }
}
