//! Tokenizer and parser for the LCM type language, with lcm-gen's semantic checks.
//!
//! Grammar (what lcm-gen 1.3/1.4 accepts, minus the deprecated `enum`):
//! ```text
//! file    := { "package" NAME ";" | "struct" NAME "{" { const | member } "}" }
//! const   := "const" CONST_TYPE NAME "=" VALUE { "," NAME "=" VALUE } ";"
//! member  := TYPE NAME { "[" (INT | NAME) "]" } { "," NAME { "[" ... "]" } } ";"
//! ```
//! `//` and `/* */` comments may appear anywhere; the comments right before a
//! struct, constant or member become its documentation.

use super::ast::{ConstDef, ConstValue, Dim, Member, Primitive, StructDef, TypeRef};
use std::fmt;

/// A syntax or semantic error, with the place in the `.lcm` file.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ParseError {
    pub file: String,
    pub line: usize,
    pub column: usize,
    pub message: String,
}

impl fmt::Display for ParseError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}:{}:{}: {}", self.file, self.line, self.column, self.message)
    }
}

impl std::error::Error for ParseError {}

#[derive(Debug, Clone, PartialEq)]
enum Kind {
    Word,
    Punct,
    Comment,
}

#[derive(Debug, Clone)]
struct Token {
    kind: Kind,
    text: String,
    line: usize,
    column: usize,
}

fn is_word_char(c: char) -> bool {
    c.is_ascii_alphanumeric() || matches!(c, '_' | '.' | '-' | '+')
}

/// Split the source into words, single-character punctuation and comments.
fn tokenize(file: &str, src: &str) -> Result<Vec<Token>, ParseError> {
    let chars: Vec<char> = src.chars().collect();
    let mut tokens = Vec::new();
    let (mut i, mut line, mut col) = (0usize, 1usize, 1usize);
    let advance = |i: &mut usize, line: &mut usize, col: &mut usize, c: char| {
        *i += 1;
        if c == '\n' {
            *line += 1;
            *col = 1;
        } else {
            *col += 1;
        }
    };
    while i < chars.len() {
        let c = chars[i];
        let (tl, tc) = (line, col);
        if c.is_whitespace() {
            advance(&mut i, &mut line, &mut col, c);
        } else if c == '/' && chars.get(i + 1) == Some(&'/') {
            let mut text = String::new();
            while i < chars.len() && chars[i] != '\n' {
                text.push(chars[i]);
                let ch = chars[i];
                advance(&mut i, &mut line, &mut col, ch);
            }
            let body = text.trim_start_matches('/').trim().to_string();
            tokens.push(Token { kind: Kind::Comment, text: body, line: tl, column: tc });
        } else if c == '/' && chars.get(i + 1) == Some(&'*') {
            let mut text = String::new();
            advance(&mut i, &mut line, &mut col, '/');
            advance(&mut i, &mut line, &mut col, '*');
            loop {
                if i >= chars.len() {
                    return Err(ParseError {
                        file: file.into(),
                        line: tl,
                        column: tc,
                        message: "comment `/*` is never closed".into(),
                    });
                }
                if chars[i] == '*' && chars.get(i + 1) == Some(&'/') {
                    advance(&mut i, &mut line, &mut col, '*');
                    advance(&mut i, &mut line, &mut col, '/');
                    break;
                }
                text.push(chars[i]);
                let ch = chars[i];
                advance(&mut i, &mut line, &mut col, ch);
            }
            let body = text
                .lines()
                .map(|l| l.trim().trim_start_matches('*').trim())
                .filter(|l| !l.is_empty())
                .collect::<Vec<_>>()
                .join("\n");
            tokens.push(Token { kind: Kind::Comment, text: body, line: tl, column: tc });
        } else if is_word_char(c) {
            let mut text = String::new();
            while i < chars.len() && is_word_char(chars[i]) {
                text.push(chars[i]);
                let ch = chars[i];
                advance(&mut i, &mut line, &mut col, ch);
            }
            tokens.push(Token { kind: Kind::Word, text, line: tl, column: tc });
        } else if matches!(c, '{' | '}' | '[' | ']' | ';' | ',' | '=') {
            advance(&mut i, &mut line, &mut col, c);
            tokens.push(Token { kind: Kind::Punct, text: c.to_string(), line: tl, column: tc });
        } else {
            return Err(ParseError {
                file: file.into(),
                line: tl,
                column: tc,
                message: format!("unexpected character {c:?}"),
            });
        }
    }
    Ok(tokens)
}

struct Parser<'a> {
    file: &'a str,
    tokens: Vec<Token>,
    pos: usize,
    /// Comments seen since the last declaration: documentation of the next one.
    pending_doc: Vec<String>,
}

/// Is `s` a legal member or type name: `[A-Za-z_][A-Za-z0-9_]*`.
pub fn is_legal_name(s: &str) -> bool {
    let mut c = s.chars();
    matches!(c.next(), Some(ch) if ch.is_ascii_alphabetic() || ch == '_')
        && c.all(|ch| ch.is_ascii_alphanumeric() || ch == '_')
}

/// Parse an integer the way C's `strtoll(s, &end, 0)` does (sign, `0x` hex,
/// leading `0` octal), requiring the whole string to be consumed.
pub fn parse_c_integer(s: &str) -> Option<i128> {
    let (neg, body) = match s.as_bytes().first()? {
        b'-' => (true, &s[1..]),
        b'+' => (false, &s[1..]),
        _ => (false, s),
    };
    let (radix, digits) = if let Some(h) = body.strip_prefix("0x").or_else(|| body.strip_prefix("0X")) {
        (16, h)
    } else if body.len() > 1 && body.starts_with('0') {
        (8, &body[1..])
    } else {
        (10, body)
    };
    if digits.is_empty() {
        return None;
    }
    let v = i128::from_str_radix(digits, radix).ok()?;
    Some(if neg { -v } else { v })
}

impl<'a> Parser<'a> {
    fn error_at(&self, tok: Option<&Token>, message: impl Into<String>) -> ParseError {
        let (line, column) = match tok.or_else(|| self.tokens.last()) {
            Some(t) => (t.line, t.column),
            None => (1, 1),
        };
        ParseError { file: self.file.into(), line, column, message: message.into() }
    }

    /// Skip comments, remembering them as documentation when `keep`.
    fn skip_comments(&mut self, keep: bool) {
        while let Some(t) = self.tokens.get(self.pos) {
            if t.kind != Kind::Comment {
                break;
            }
            if keep {
                self.pending_doc.push(t.text.clone());
            }
            self.pos += 1;
        }
    }

    fn take_doc(&mut self) -> Option<String> {
        if self.pending_doc.is_empty() {
            None
        } else {
            Some(std::mem::take(&mut self.pending_doc).join("\n"))
        }
    }

    fn peek(&mut self) -> Option<&Token> {
        self.skip_comments(false);
        self.tokens.get(self.pos)
    }

    fn next(&mut self, what: &str) -> Result<Token, ParseError> {
        self.skip_comments(false);
        match self.tokens.get(self.pos) {
            Some(t) => {
                self.pos += 1;
                Ok(t.clone())
            }
            None => Err(self.error_at(None, format!("end of file, expected {what}"))),
        }
    }

    fn try_consume(&mut self, text: &str) -> bool {
        if matches!(self.peek(), Some(t) if t.text == text) {
            self.pos += 1;
            true
        } else {
            false
        }
    }

    fn require(&mut self, text: &str) -> Result<(), ParseError> {
        let t = self.next(&format!("`{text}`"))?;
        if t.text == text {
            Ok(())
        } else {
            Err(self.error_at(Some(&t), format!("expected `{text}`, found `{}`", t.text)))
        }
    }

    fn name(&mut self, what: &str) -> Result<Token, ParseError> {
        let t = self.next(what)?;
        if t.kind == Kind::Word && is_legal_name(&t.text) {
            Ok(t)
        } else {
            Err(self.error_at(Some(&t), format!("invalid {what} `{}`: must match [A-Za-z_][A-Za-z0-9_]*", t.text)))
        }
    }

    fn parse_file(&mut self) -> Result<Vec<StructDef>, ParseError> {
        let mut package = String::new();
        let mut structs = Vec::new();
        loop {
            self.pending_doc.clear();
            self.skip_comments(true);
            let Some(t) = self.tokens.get(self.pos).cloned() else { break };
            self.pos += 1;
            match t.text.as_str() {
                "package" => {
                    let p = self.next("package name")?;
                    if !p.text.split('.').all(is_legal_name) {
                        return Err(self.error_at(Some(&p), format!("invalid package name `{}`", p.text)));
                    }
                    package = p.text;
                    self.require(";")?;
                }
                "struct" => {
                    let doc = self.take_doc();
                    let s = self.parse_struct(&package, doc)?;
                    if structs.iter().any(|o: &StructDef| o.name == s.name) {
                        return Err(self.error_at(Some(&t), format!("struct `{}` defined twice", s.name)));
                    }
                    structs.push(s);
                }
                "enum" => return Err(self.error_at(Some(&t), "`enum` is deprecated in LCM and not supported")),
                other => return Err(self.error_at(Some(&t), format!("expected `package` or `struct`, found `{other}`"))),
            }
        }
        Ok(structs)
    }

    fn parse_struct(&mut self, package: &str, doc: Option<String>) -> Result<StructDef, ParseError> {
        let name = self.name("struct name")?;
        let mut s = StructDef {
            package: package.to_string(),
            name: name.text,
            doc,
            file: self.file.to_string(),
            constants: Vec::new(),
            members: Vec::new(),
        };
        self.require("{")?;
        loop {
            self.pending_doc.clear();
            self.skip_comments(true);
            if self.try_consume("}") {
                break;
            }
            if self.try_consume("struct") || self.try_consume("enum") {
                let t = self.tokens.get(self.pos - 1).cloned();
                return Err(self.error_at(t.as_ref(), "nested struct or enum declarations are not supported"));
            }
            if self.try_consume("const") {
                self.parse_const(&mut s)?;
            } else {
                self.parse_member(&mut s)?;
            }
        }
        Ok(s)
    }

    fn check_unique(&self, s: &StructDef, t: &Token) -> Result<(), ParseError> {
        if s.members.iter().any(|m| m.name == t.text) || s.constants.iter().any(|c| c.name == t.text) {
            Err(self.error_at(Some(t), format!("duplicate member name `{}`", t.text)))
        } else {
            Ok(())
        }
    }

    fn parse_const(&mut self, s: &mut StructDef) -> Result<(), ParseError> {
        let ty_tok = self.next("constant type")?;
        let ty = match Primitive::from_name(&ty_tok.text) {
            Some(p) if p.is_legal_const_type() => p,
            _ => return Err(self.error_at(Some(&ty_tok), format!("invalid type for const: `{}`", ty_tok.text))),
        };
        loop {
            let doc = self.take_doc();
            let name = self.name("constant name")?;
            self.check_unique(s, &name)?;
            self.require("=")?;
            let v = self.next("constant value")?;
            let value = match ty {
                Primitive::Float | Primitive::Double => {
                    let f: f64 = v
                        .text
                        .parse()
                        .map_err(|_| self.error_at(Some(&v), format!("expected floating point value, found `{}`", v.text)))?;
                    if ty == Primitive::Float && f.is_finite() && f.abs() > f32::MAX as f64 {
                        return Err(self.error_at(Some(&v), "floating point value out of range for float"));
                    }
                    ConstValue::Float(f)
                }
                _ => {
                    let i = parse_c_integer(&v.text)
                        .ok_or_else(|| self.error_at(Some(&v), format!("expected integer value, found `{}`", v.text)))?;
                    let (lo, hi) = ty.int_range().expect("integer const type");
                    if i < lo || i > hi {
                        return Err(self.error_at(Some(&v), format!("integer value {i} out of range for {}", ty.lcm_name())));
                    }
                    ConstValue::Int(i as i64)
                }
            };
            s.constants.push(ConstDef { ty, name: name.text, value, text: v.text, doc });
            if !self.try_consume(",") {
                break;
            }
        }
        self.require(";")
    }

    fn parse_member(&mut self, s: &mut StructDef) -> Result<(), ParseError> {
        let doc = self.take_doc();
        let ty_tok = self.next("type name")?;
        if ty_tok.kind != Kind::Word || !ty_tok.text.split('.').all(is_legal_name) {
            return Err(self.error_at(Some(&ty_tok), format!("invalid type name `{}`", ty_tok.text)));
        }
        let ty = match Primitive::from_name(&ty_tok.text) {
            Some(p) => TypeRef::Primitive(p),
            None => match ty_tok.text.rsplit_once('.') {
                Some((pkg, name)) => TypeRef::Struct { package: pkg.to_string(), name: name.to_string() },
                None => TypeRef::Struct { package: s.package.clone(), name: ty_tok.text.clone() },
            },
        };
        loop {
            let name = self.name("member name")?;
            self.check_unique(s, &name)?;
            let mut dims = Vec::new();
            while self.try_consume("[") {
                let d = self.next("array size")?;
                if d.text == "]" {
                    return Err(self.error_at(Some(&d), "array sizes must be declared either as a constant or variable"));
                }
                if d.text.starts_with(|c: char| c.is_ascii_digit()) {
                    let n = parse_c_integer(&d.text)
                        .ok_or_else(|| self.error_at(Some(&d), format!("invalid array size `{}`", d.text)))?;
                    if n <= 0 || n > i32::MAX as i128 {
                        return Err(self.error_at(Some(&d), "constant array size must be > 0 and fit in int32"));
                    }
                    dims.push(Dim::Const { text: d.text.clone(), size: n as usize });
                } else if let Some(c) = s.constants.iter().find(|c| c.name == d.text) {
                    // Newer lcm-gen resolves a constant name to its literal text.
                    match (c.ty.is_array_dimension_type(), &c.value) {
                        (true, ConstValue::Int(n)) if *n > 0 && *n <= i32::MAX as i64 => {
                            dims.push(Dim::Const { text: c.text.clone(), size: *n as usize })
                        }
                        _ => return Err(self.error_at(Some(&d), format!("array dimension `{}` must be a positive integer constant", d.text))),
                    }
                } else {
                    if !is_legal_name(&d.text) {
                        return Err(self.error_at(Some(&d), format!("invalid array size variable name `{}`", d.text)));
                    }
                    let Some(count) = s.members.iter().find(|m| m.name == d.text) else {
                        return Err(self.error_at(
                            Some(&d),
                            format!("unknown variable array index `{}`: index variables must be declared before the array", d.text),
                        ));
                    };
                    let integer = matches!(count.ty, TypeRef::Primitive(p) if p.is_array_dimension_type());
                    if !count.dims.is_empty() || !integer {
                        return Err(self.error_at(Some(&d), format!("array dimension `{}` must be a scalar integer member", d.text)));
                    }
                    dims.push(Dim::Var { member: d.text.clone() });
                }
                self.require("]")?;
            }
            s.members.push(Member { name: name.text, ty: ty.clone(), dims, doc: doc.clone() });
            if !self.try_consume(",") {
                break;
            }
        }
        self.require(";")
    }
}

/// Parse one `.lcm` source; `file` names it in errors.
pub fn parse_source(file: &str, src: &str) -> Result<Vec<StructDef>, ParseError> {
    let tokens = tokenize(file, src)?;
    let mut p = Parser { file, tokens, pos: 0, pending_doc: Vec::new() };
    p.parse_file()
}
