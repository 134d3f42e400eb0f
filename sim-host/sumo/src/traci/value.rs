//! [`Value`]: TraCI's typed values (a type byte, then the value), parsed into a tree and
//! emitted back.

use crate::traci::error::TraciError;
use crate::traci::reader::Reader;

/// Type bytes of the values this client reads and writes.
pub mod type_byte {
    /// Unsigned byte.
    pub const UBYTE: u8 = 0x07;
    /// Signed byte.
    pub const BYTE: u8 = 0x08;
    /// 32-bit integer.
    pub const INTEGER: u8 = 0x09;
    /// Double.
    pub const DOUBLE: u8 = 0x0B;
    /// String.
    pub const STRING: u8 = 0x0C;
    /// List of strings.
    pub const STRING_LIST: u8 = 0x0E;
    /// Compound: an item count and typed items.
    pub const COMPOUND: u8 = 0x0F;
    /// List of doubles.
    pub const DOUBLE_LIST: u8 = 0x10;
}

/// Deepest compound nesting accepted (SUMO's deepest, a program definition, nests four).
const MAX_DEPTH: usize = 8;

/// One typed value.
#[derive(Clone, Debug, PartialEq)]
pub enum Value {
    /// `0x07`.
    UByte(u8),
    /// `0x08`.
    Byte(i8),
    /// `0x09`.
    Int(i32),
    /// `0x0B`.
    Double(f64),
    /// `0x0C`.
    String(String),
    /// `0x0E`.
    StringList(Vec<String>),
    /// `0x0F`.
    Compound(Vec<Value>),
    /// `0x10`.
    DoubleList(Vec<f64>),
}

impl Value {
    /// Reads a type byte and its value.
    ///
    /// # Errors
    /// [`TraciError::UnknownType`], or the reader's errors, for `what`.
    pub fn read(r: &mut Reader<'_>, what: &'static str) -> Result<Value, TraciError> {
        Value::read_nested(r, what, 0)
    }

    fn read_nested(r: &mut Reader<'_>, what: &'static str, depth: usize) -> Result<Value, TraciError> {
        let t = r.u8(what)?;
        Ok(match t {
            type_byte::UBYTE => Value::UByte(r.u8(what)?),
            type_byte::BYTE => Value::Byte(i8::from_be_bytes([r.u8(what)?])),
            type_byte::INTEGER => Value::Int(r.i32(what)?),
            type_byte::DOUBLE => Value::Double(r.f64(what)?),
            type_byte::STRING => Value::String(r.string(what)?),
            type_byte::STRING_LIST => {
                let n = r.count(what)?;
                let mut items = Vec::with_capacity(n.min(r.remaining() / 4));
                for _ in 0..n {
                    items.push(r.string(what)?);
                }
                Value::StringList(items)
            }
            type_byte::DOUBLE_LIST => {
                let n = r.count(what)?;
                let mut items = Vec::with_capacity(n.min(r.remaining() / 8));
                for _ in 0..n {
                    items.push(r.f64(what)?);
                }
                Value::DoubleList(items)
            }
            type_byte::COMPOUND => {
                if depth >= MAX_DEPTH {
                    return Err(TraciError::Shape {
                        what,
                        detail: format!("compounds nested deeper than {MAX_DEPTH}"),
                    });
                }
                let n = r.count(what)?;
                let mut items = Vec::with_capacity(n.min(r.remaining()));
                for _ in 0..n {
                    items.push(Value::read_nested(r, what, depth + 1)?);
                }
                Value::Compound(items)
            }
            got => return Err(TraciError::UnknownType { what, got }),
        })
    }

    /// The type byte of this value.
    #[must_use]
    pub const fn type_byte(&self) -> u8 {
        match self {
            Value::UByte(_) => type_byte::UBYTE,
            Value::Byte(_) => type_byte::BYTE,
            Value::Int(_) => type_byte::INTEGER,
            Value::Double(_) => type_byte::DOUBLE,
            Value::String(_) => type_byte::STRING,
            Value::StringList(_) => type_byte::STRING_LIST,
            Value::Compound(_) => type_byte::COMPOUND,
            Value::DoubleList(_) => type_byte::DOUBLE_LIST,
        }
    }

    /// Appends the type byte and the value to `out`.
    ///
    /// # Errors
    /// [`TraciError::TooLarge`] for a string or list longer than `i32::MAX`.
    pub fn emit(&self, out: &mut Vec<u8>) -> Result<(), TraciError> {
        out.push(self.type_byte());
        match self {
            Value::UByte(v) => out.push(*v),
            Value::Byte(v) => out.extend_from_slice(&v.to_be_bytes()),
            Value::Int(v) => out.extend_from_slice(&v.to_be_bytes()),
            Value::Double(v) => out.extend_from_slice(&v.to_be_bytes()),
            Value::String(s) => emit_string(s, out)?,
            Value::StringList(items) => {
                emit_count(items.len(), out)?;
                for s in items {
                    emit_string(s, out)?;
                }
            }
            Value::DoubleList(items) => {
                emit_count(items.len(), out)?;
                for v in items {
                    out.extend_from_slice(&v.to_be_bytes());
                }
            }
            Value::Compound(items) => {
                emit_count(items.len(), out)?;
                for v in items {
                    v.emit(out)?;
                }
            }
        }
        Ok(())
    }

    /// The integer, or [`TraciError::WrongType`] naming `what`.
    ///
    /// # Errors
    /// [`TraciError::WrongType`].
    pub fn as_int(&self, what: &'static str) -> Result<i32, TraciError> {
        match self {
            Value::Int(v) => Ok(*v),
            other => Err(wrong(what, type_byte::INTEGER, other)),
        }
    }

    /// The double, or [`TraciError::WrongType`] naming `what`.
    ///
    /// # Errors
    /// [`TraciError::WrongType`].
    pub fn as_double(&self, what: &'static str) -> Result<f64, TraciError> {
        match self {
            Value::Double(v) => Ok(*v),
            other => Err(wrong(what, type_byte::DOUBLE, other)),
        }
    }

    /// The string, or [`TraciError::WrongType`] naming `what`.
    ///
    /// # Errors
    /// [`TraciError::WrongType`].
    pub fn as_str(&self, what: &'static str) -> Result<&str, TraciError> {
        match self {
            Value::String(v) => Ok(v),
            other => Err(wrong(what, type_byte::STRING, other)),
        }
    }

    /// The string list, or [`TraciError::WrongType`] naming `what`.
    ///
    /// # Errors
    /// [`TraciError::WrongType`].
    pub fn as_string_list(&self, what: &'static str) -> Result<&[String], TraciError> {
        match self {
            Value::StringList(v) => Ok(v),
            other => Err(wrong(what, type_byte::STRING_LIST, other)),
        }
    }

    /// The compound's items, or [`TraciError::WrongType`] naming `what`.
    ///
    /// # Errors
    /// [`TraciError::WrongType`].
    pub fn as_compound(&self, what: &'static str) -> Result<&[Value], TraciError> {
        match self {
            Value::Compound(v) => Ok(v),
            other => Err(wrong(what, type_byte::COMPOUND, other)),
        }
    }
}

fn wrong(what: &'static str, expected: u8, got: &Value) -> TraciError {
    TraciError::WrongType { what, expected, got: got.type_byte() }
}

/// Appends an `i32` count.
///
/// # Errors
/// [`TraciError::TooLarge`] past `i32::MAX`.
pub fn emit_count(n: usize, out: &mut Vec<u8>) -> Result<(), TraciError> {
    let n = i32::try_from(n).map_err(|_| TraciError::TooLarge(n))?;
    out.extend_from_slice(&n.to_be_bytes());
    Ok(())
}

/// Appends an untyped string (an `i32` length and the bytes), as object ids are written.
///
/// # Errors
/// [`TraciError::TooLarge`] past `i32::MAX` bytes.
pub fn emit_string(s: &str, out: &mut Vec<u8>) -> Result<(), TraciError> {
    emit_count(s.len(), out)?;
    out.extend_from_slice(s.as_bytes());
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_value_reads_back_what_it_emits() {
        let v = Value::Compound(vec![
            Value::Int(16),
            Value::StringList(vec!["B2B1_0".into(), "B1A1_0".into(), ":B1_0_0".into()]),
            Value::Double(42.0),
            Value::String("GGrr".into()),
            Value::UByte(7),
            Value::Byte(-1),
            Value::DoubleList(vec![1.5, -2.0]),
        ]);
        let mut bytes = Vec::new();
        assert!(v.emit(&mut bytes).is_ok());
        let mut r = Reader::new(&bytes);
        assert_eq!(Value::read(&mut r, "test").ok(), Some(v));
        assert_eq!(r.remaining(), 0);
    }

    #[test]
    fn an_unknown_type_byte_is_named() {
        let mut r = Reader::new(&[0x42, 0, 0]);
        assert!(matches!(Value::read(&mut r, "state"), Err(TraciError::UnknownType { got: 0x42, .. })));
    }

    #[test]
    fn a_compound_claiming_more_items_than_it_holds_is_a_short_read() {
        let mut r = Reader::new(&[0x0F, 0, 0, 0, 3, 0x09, 0, 0, 0, 1]);
        assert!(matches!(Value::read(&mut r, "links"), Err(TraciError::ShortRead { .. })));
    }

    #[test]
    fn a_wrong_type_names_both_type_bytes() {
        let err = Value::Double(1.0).as_int("vehicle number");
        assert!(matches!(err, Err(TraciError::WrongType { expected: 0x09, got: 0x0B, .. })));
    }

    #[test]
    fn compounds_nested_without_end_are_refused() {
        let mut bytes = Vec::new();
        for _ in 0..20 {
            bytes.extend_from_slice(&[0x0F, 0, 0, 0, 1]);
        }
        let mut r = Reader::new(&bytes);
        assert!(matches!(Value::read(&mut r, "deep"), Err(TraciError::Shape { .. })));
    }
}
