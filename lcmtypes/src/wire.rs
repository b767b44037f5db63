//! Runtime of the generated encoders and decoders: LCM's wire format.
//!
//! Big-endian integers and IEEE floats; `byte` and `boolean` as one byte; a
//! string as an int32 length that counts the terminating NUL, the UTF-8 bytes,
//! and the NUL. A message is the 8-byte fingerprint followed by the fields in
//! declaration order; nested types have no fingerprint of their own.
//!
//! Decoding is total: every read checks the bytes left, array counts are checked
//! against the bytes left before anything is allocated, and every failure is a
//! [`FieldError`] naming the field (with indices) and the problem.

use std::fmt;

/// What went wrong with one field.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Problem {
    /// The buffer ends before the field does.
    Truncated { needed: usize, left: usize },
    /// An array-size member holds a negative number.
    NegativeCount { count: &'static str, value: i64 },
    /// The array, even with its smallest elements, needs more bytes than are left.
    CountTooLarge { counts: String, min_bytes: u128, left: usize },
    /// A string length below 1 (there is always at least the NUL).
    StringLength { length: i64 },
    /// A string's last byte is not NUL.
    NoNul,
    /// A string holds a NUL byte before its end (other LCM bindings would cut it).
    InteriorNul { at: usize },
    /// A string is not UTF-8.
    NotUtf8 { at: usize },
    /// The fingerprint is not this type's.
    Fingerprint { expected: u64, found: u64 },
    /// Bytes follow the last field.
    TrailingBytes { count: usize },
    /// An array's length does not match its count member (encoding only).
    LengthMismatch { count: &'static str, count_value: i64, length: usize },
    /// A string too long for LCM's int32 length (encoding only).
    StringTooLong { length: usize },
}

impl fmt::Display for Problem {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Problem::Truncated { needed, left } => write!(f, "truncated: needs {needed} bytes, {left} left"),
            Problem::NegativeCount { count, value } => write!(f, "array size {count} is negative ({value})"),
            Problem::CountTooLarge { counts, min_bytes, left } => {
                write!(f, "array size {counts} needs at least {min_bytes} bytes, only {left} left")
            }
            Problem::StringLength { length } => {
                write!(f, "string length {length} is below 1 (no room for the terminating NUL)")
            }
            Problem::NoNul => write!(f, "string is not NUL-terminated"),
            Problem::InteriorNul { at } => write!(f, "string holds a NUL byte at offset {at}"),
            Problem::NotUtf8 { at } => write!(f, "string is not UTF-8 (invalid byte at offset {at})"),
            Problem::Fingerprint { expected, found } => write!(
                f,
                "fingerprint {found:#018x} is not {expected:#018x} (another type, or another version of this type)"
            ),
            Problem::TrailingBytes { count } => write!(f, "{count} bytes left over after the last field"),
            Problem::LengthMismatch { count, count_value, length } => {
                write!(f, "has {length} elements but its size member {count} is {count_value}")
            }
            Problem::StringTooLong { length } => write!(f, "string of {length} bytes is too long for LCM"),
        }
    }
}

/// A problem at a field path such as `arms[1].contacts[0].normal[2]`.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct FieldError {
    pub field: String,
    pub problem: Problem,
}

impl FieldError {
    pub fn new(field: impl Into<String>, problem: Problem) -> Self {
        FieldError { field: field.into(), problem }
    }

    /// The same error, seen from the struct that holds the nested one at `outer`.
    pub fn within(mut self, outer: impl Into<String>) -> Self {
        let mut f = outer.into();
        f.push('.');
        f.push_str(&self.field);
        self.field = f;
        self
    }

    pub fn into_decode_error(self, type_name: &'static str) -> crate::DecodeError {
        crate::DecodeError { type_name, field: self.field, problem: self.problem.to_string() }
    }

    pub fn into_encode_error(self, type_name: &'static str) -> crate::EncodeError {
        crate::EncodeError { type_name, field: self.field, problem: self.problem.to_string() }
    }
}

/// How many more (empty) rows than bytes left an outer array level may have.
pub const ROW_SLACK: u128 = 1024;

/// A cursor over a received buffer.
#[derive(Debug, Clone)]
pub struct Reader<'a> {
    buf: &'a [u8],
    pos: usize,
}

macro_rules! read_be {
    ($name:ident, $t:ty, $n:expr) => {
        pub fn $name(&mut self) -> Result<$t, Problem> {
            let b = self.take($n)?;
            let mut a = [0u8; $n];
            a.copy_from_slice(b);
            Ok(<$t>::from_be_bytes(a))
        }
    };
}

impl<'a> Reader<'a> {
    pub fn new(buf: &'a [u8]) -> Self {
        Reader { buf, pos: 0 }
    }

    pub fn remaining(&self) -> usize {
        self.buf.len() - self.pos
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], Problem> {
        if n > self.remaining() {
            return Err(Problem::Truncated { needed: n, left: self.remaining() });
        }
        let b = &self.buf[self.pos..self.pos + n];
        self.pos += n;
        Ok(b)
    }

    read_be!(i8, i8, 1);
    read_be!(u8, u8, 1);
    read_be!(i16, i16, 2);
    read_be!(i32, i32, 4);
    read_be!(i64, i64, 8);
    read_be!(u64, u64, 8);
    read_be!(f32, f32, 4);
    read_be!(f64, f64, 8);

    /// LCM booleans are one byte; like the other LCM bindings, non-zero is true.
    pub fn bool(&mut self) -> Result<bool, Problem> {
        Ok(self.u8()? != 0)
    }

    pub fn string(&mut self) -> Result<String, Problem> {
        let len = self.i32()?;
        if len < 1 {
            return Err(Problem::StringLength { length: len as i64 });
        }
        let bytes = self.take(len as usize)?;
        let (body, last) = bytes.split_at(bytes.len() - 1);
        if last != [0] {
            return Err(Problem::NoNul);
        }
        if let Some(at) = body.iter().position(|&b| b == 0) {
            return Err(Problem::InteriorNul { at });
        }
        match std::str::from_utf8(body) {
            Ok(s) => Ok(s.to_string()),
            Err(e) => Err(Problem::NotUtf8 { at: e.valid_up_to() }),
        }
    }

    /// Before allocating an array with dimensions `dims` (name, value) whose
    /// elements take at least `elem_min` bytes: no size is negative, the
    /// smallest total size does not exceed the bytes left, and the number of
    /// rows at every outer nesting level (each an allocated `Vec`, even when
    /// empty) exceeds the bytes left by at most [`ROW_SLACK`]. This bounds
    /// every allocation by the buffer size.
    pub fn check_array(&self, dims: &[(&'static str, i64)], elem_min: usize) -> Result<(), Problem> {
        let left = self.remaining();
        let mut product: u128 = 1;
        let mut rows_ok = true;
        for (k, &(name, value)) in dims.iter().enumerate() {
            if value < 0 {
                return Err(Problem::NegativeCount { count: name, value });
            }
            product = product.saturating_mul(value as u128);
            if k + 1 < dims.len() && product > left as u128 + ROW_SLACK {
                rows_ok = false;
            }
        }
        let min_bytes = product.saturating_mul(elem_min.max(1) as u128);
        if !rows_ok || min_bytes > left as u128 {
            let counts = dims.iter().map(|(n, v)| format!("{n} = {v}")).collect::<Vec<_>>().join(" x ");
            return Err(Problem::CountTooLarge { counts, min_bytes, left });
        }
        Ok(())
    }
}

/// Decode a whole message: fingerprint, body, nothing left over.
pub fn decode_message<T>(
    buf: &[u8],
    type_name: &'static str,
    fingerprint: u64,
    body: impl FnOnce(&mut Reader<'_>) -> Result<T, FieldError>,
) -> Result<T, crate::DecodeError> {
    let mut r = Reader::new(buf);
    let found = r.u64().map_err(|p| FieldError::new("(fingerprint)", p).into_decode_error(type_name))?;
    if found != fingerprint {
        return Err(FieldError::new("(fingerprint)", Problem::Fingerprint { expected: fingerprint, found })
            .into_decode_error(type_name));
    }
    let v = body(&mut r).map_err(|e| e.into_decode_error(type_name))?;
    if r.remaining() != 0 {
        return Err(FieldError::new("(end)", Problem::TrailingBytes { count: r.remaining() }).into_decode_error(type_name));
    }
    Ok(v)
}

macro_rules! put_be {
    ($name:ident, $t:ty) => {
        pub fn $name(buf: &mut Vec<u8>, v: $t) {
            buf.extend_from_slice(&v.to_be_bytes());
        }
    };
}
put_be!(put_i8, i8);
put_be!(put_u8, u8);
put_be!(put_i16, i16);
put_be!(put_i32, i32);
put_be!(put_i64, i64);
put_be!(put_f32, f32);
put_be!(put_f64, f64);

pub fn put_bool(buf: &mut Vec<u8>, v: bool) {
    buf.push(v as u8);
}

/// Callers validate first (`check_string`), so the length fits.
pub fn put_string(buf: &mut Vec<u8>, s: &str) {
    put_i32(buf, (s.len() + 1) as i32);
    buf.extend_from_slice(s.as_bytes());
    buf.push(0);
}

/// A string LCM can carry: no NUL byte, length + 1 fits in int32.
pub fn check_string(s: &str) -> Result<(), Problem> {
    if s.len() >= i32::MAX as usize {
        return Err(Problem::StringTooLong { length: s.len() });
    }
    match s.bytes().position(|b| b == 0) {
        Some(at) => Err(Problem::InteriorNul { at }),
        None => Ok(()),
    }
}

/// An array's length must equal its size member.
pub fn check_len(length: usize, count: &'static str, count_value: i64) -> Result<(), Problem> {
    if count_value < 0 || count_value as u128 != length as u128 {
        Err(Problem::LengthMismatch { count, count_value, length })
    } else {
        Ok(())
    }
}
