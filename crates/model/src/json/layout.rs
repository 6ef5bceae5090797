//! Layout of the JSON this crate writes.
//!
//! serde_json's pretty printer puts every array element on its own line, so a position
//! `[x, y, z]` takes five lines and a solved scene of the trivial model 1.1 MB; with arrays of
//! numbers on one line it is less than half that, and faster to write and to read.

use std::io;

use serde::Serialize;
use serde_json::ser::{CompactFormatter, Formatter};

/// `value` as pretty JSON, indented by two spaces as serde_json's pretty printer does, but
/// with an array's leading numbers on its opening line: `[1.0, 2.5, -3.0]`. From its first
/// element that is not a number on, an array has one element per line, as serde_json
/// writes it. (An array in which numbers come before anything else is the only kind laid
/// out otherwise than by a rewrite of the pretty text; no scene has one.) Written in one
/// pass: a second pass over the pretty text took a solved scene's write a third of its
/// time.
pub fn to_string<T: Serialize + ?Sized>(value: &T) -> serde_json::Result<String> {
    let mut out = Vec::with_capacity(4096);
    let mut ser = serde_json::Serializer::with_formatter(&mut out, InlineNumbers::default());
    value.serialize(&mut ser)?;
    Ok(String::from_utf8(out).expect("serde_json writes UTF-8"))
}

/// How the elements of an open array have been written so far.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Run {
    /// None yet.
    Empty,
    /// Only numbers, on the array's line.
    Numbers,
    /// One element per line (at least one element was not a number).
    Lines,
}

/// An array or object that is open, innermost last: their count is the indentation depth.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Open {
    /// An array, and how its elements run.
    Array(Run),
    /// An object, and whether it has a value yet.
    Object {
        /// Whether a key and value have been written.
        has_value: bool,
    },
}

/// A pretty formatter that decides each array element's separator when it sees the element:
/// `, ` before a number that follows numbers, a new line before anything else.
#[derive(Debug, Default)]
struct InlineNumbers {
    /// The open arrays and objects, outermost first.
    open: Vec<Open>,
    /// Set between `begin_array_value` and the element's first write: whether it is the
    /// first element.
    pending: Option<bool>,
}

impl InlineNumbers {
    fn newline<W: ?Sized + io::Write>(&self, w: &mut W) -> io::Result<()> {
        w.write_all(b"\n")?;
        for _ in 0..self.open.len() {
            w.write_all(b"  ")?;
        }
        Ok(())
    }

    /// Writes the separator of a pending array element that is (`number`) or is not a
    /// number.
    fn element<W: ?Sized + io::Write>(&mut self, w: &mut W, number: bool) -> io::Result<()> {
        let Some(first) = self.pending.take() else {
            return Ok(());
        };
        let Some(Open::Array(run)) = self.open.last_mut() else {
            unreachable!("an element is inside an array");
        };
        if number && *run != Run::Lines {
            *run = Run::Numbers;
            if !first {
                w.write_all(b", ")?;
            }
            Ok(())
        } else {
            *run = Run::Lines;
            if !first {
                w.write_all(b",")?;
            }
            self.newline(w)
        }
    }

    /// Writes `bracket`, opening `open` (after the separator of the element it may be).
    fn begin<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        open: Open,
        bracket: &[u8],
    ) -> io::Result<()> {
        self.element(w, false)?;
        self.open.push(open);
        w.write_all(bracket)
    }

    /// Closes the innermost array or object with `bracket`, on a line of its own when
    /// `on_own_line` says so of what was open.
    fn end<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        bracket: &[u8],
        on_own_line: impl Fn(Open) -> bool,
    ) -> io::Result<()> {
        let open = self.open.pop().expect("an open array or object");
        if on_own_line(open) {
            self.newline(w)?;
        }
        w.write_all(bracket)
    }
}

macro_rules! number_writers {
    ($($name:ident: $t:ty),* $(,)?) => {
        $(
            fn $name<W: ?Sized + io::Write>(&mut self, w: &mut W, value: $t) -> io::Result<()> {
                self.element(w, true)?;
                CompactFormatter.$name(w, value)
            }
        )*
    };
}

impl Formatter for InlineNumbers {
    number_writers!(
        write_i8: i8, write_i16: i16, write_i32: i32, write_i64: i64, write_i128: i128,
        write_u8: u8, write_u16: u16, write_u32: u32, write_u64: u64, write_u128: u128,
        write_f32: f32, write_f64: f64, write_number_str: &str,
    );

    fn write_null<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.element(w, false)?;
        CompactFormatter.write_null(w)
    }

    fn write_bool<W: ?Sized + io::Write>(&mut self, w: &mut W, value: bool) -> io::Result<()> {
        self.element(w, false)?;
        CompactFormatter.write_bool(w, value)
    }

    fn begin_string<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.element(w, false)?;
        CompactFormatter.begin_string(w)
    }

    fn write_raw_fragment<W: ?Sized + io::Write>(&mut self, w: &mut W, f: &str) -> io::Result<()> {
        self.element(w, false)?;
        w.write_all(f.as_bytes())
    }

    fn begin_array<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.begin(w, Open::Array(Run::Empty), b"[")
    }

    fn begin_array_value<W: ?Sized + io::Write>(
        &mut self,
        _w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        self.pending = Some(first);
        Ok(())
    }

    fn end_array_value<W: ?Sized + io::Write>(&mut self, _w: &mut W) -> io::Result<()> {
        Ok(())
    }

    fn end_array<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.end(w, b"]", |open| open == Open::Array(Run::Lines))
    }

    fn begin_object<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.begin(w, Open::Object { has_value: false }, b"{")
    }

    fn begin_object_key<W: ?Sized + io::Write>(
        &mut self,
        w: &mut W,
        first: bool,
    ) -> io::Result<()> {
        if !first {
            w.write_all(b",")?;
        }
        self.newline(w)
    }

    fn begin_object_value<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        w.write_all(b": ")
    }

    fn end_object_value<W: ?Sized + io::Write>(&mut self, _w: &mut W) -> io::Result<()> {
        if let Some(Open::Object { has_value }) = self.open.last_mut() {
            *has_value = true;
        }
        Ok(())
    }

    fn end_object<W: ?Sized + io::Write>(&mut self, w: &mut W) -> io::Result<()> {
        self.end(w, b"}", |open| open == Open::Object { has_value: true })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn number_arrays_go_on_one_line_and_the_document_is_unchanged() {
        let value = serde_json::json!({
            "position": [1.5, -2.0, 3e-7],
            "empty": [],
            "empty_object": {},
            "nested": [[1, 2], [3, 4]],
            "mixed": ["one", 2, 3],
            "objects": [{"a": [0.25]}, {"b": "x [1, 2] \" ["}],
            "text": "[1,\n 2]",
            "flags": [true, null],
        });
        let text = to_string(&value).unwrap();
        assert!(text.contains("\"position\": [1.5, -2.0, 3e-7]"), "{text}");
        assert!(text.contains("\"empty\": []"), "{text}");
        assert!(text.contains("\"empty_object\": {}"), "{text}");
        assert!(text.contains("[1, 2]") && text.contains("[3, 4]"), "{text}");
        assert!(text.contains("\"a\": [0.25]"), "{text}");
        // A string's brackets are written as they are; an array that is not all numbers
        // has one element per line.
        assert!(text.contains(r#""x [1, 2] \" [""#), "{text}");
        assert!(text.contains("\"one\",\n"), "{text}");
        assert!(text.contains("true,\n"), "{text}");
        let back: serde_json::Value = serde_json::from_str(&text).unwrap();
        assert_eq!(back, value);
    }

    #[test]
    fn without_number_arrays_it_is_serde_jsons_pretty_printer() {
        let value = serde_json::json!({
            "a": {"b": {"c": "d"}, "e": []},
            "f": [{"g": null}, "h", [], {}],
            "i": "j",
        });
        assert_eq!(
            to_string(&value).unwrap(),
            serde_json::to_string_pretty(&value).unwrap()
        );
    }
}
