//! Muscle activation patterns: which of the experiment's muscles pull (at the load) and
//! which are off.

use std::fmt;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};

/// The most muscles a pattern can switch (2^8 = 256 patterns).
pub const MAX_MUSCLES: usize = 8;

/// One activation pattern of `n` muscles, written as '1' (on, at the load) or '0' (off) per
/// muscle in the experiment's order: `"1011"` has the first, third and fourth on. The
/// first muscle is the most significant bit of [`Pattern::bits`] (as [`super::is_on`]
/// numbers them).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct Pattern {
    bits: u32,
    muscles: u8,
}

impl Pattern {
    /// The pattern `bits` of `muscles` muscles; `None` when `muscles` is 0 or more than
    /// [`MAX_MUSCLES`] or `bits` has a bit beyond them.
    pub fn new(bits: u32, muscles: usize) -> Option<Pattern> {
        (1..=MAX_MUSCLES)
            .contains(&muscles)
            .then_some(())
            .filter(|_| bits >> muscles == 0)
            .map(|_| Pattern {
                bits,
                muscles: muscles as u8,
            })
    }

    /// The pattern with every one of `muscles` muscles on (the full loading).
    pub fn all_on(muscles: usize) -> Option<Pattern> {
        Pattern::new((1u32 << muscles.min(31)) - 1, muscles)
    }

    /// The bits, the first muscle the most significant.
    pub fn bits(self) -> u32 {
        self.bits
    }

    /// How many muscles the pattern switches.
    pub fn muscles(self) -> usize {
        self.muscles as usize
    }

    /// Whether muscle `i` (0 the first) is on.
    pub fn is_on(self, i: usize) -> bool {
        i < self.muscles() && super::is_on(self.bits, self.muscles(), i)
    }

    /// Whether every muscle is on (the full-loading pattern).
    pub fn is_all_on(self) -> bool {
        self.bits.count_ones() as usize == self.muscles()
    }
}

impl fmt::Display for Pattern {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&super::pattern_name(self.bits, self.muscles()))
    }
}

/// Why a text is not a pattern.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{text:?} is not a muscle pattern (1 to {MAX_MUSCLES} characters, each '0' or '1')")]
pub struct PatternParseError {
    /// The text.
    pub text: String,
}

impl FromStr for Pattern {
    type Err = PatternParseError;

    fn from_str(s: &str) -> Result<Pattern, PatternParseError> {
        let err = || PatternParseError { text: s.into() };
        if s.is_empty() || s.len() > MAX_MUSCLES {
            return Err(err());
        }
        let mut bits = 0u32;
        for c in s.chars() {
            bits = (bits << 1)
                | match c {
                    '1' => 1,
                    '0' => 0,
                    _ => return Err(err()),
                };
        }
        Pattern::new(bits, s.len()).ok_or_else(err)
    }
}

impl Serialize for Pattern {
    fn serialize<S: Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        s.collect_str(self)
    }
}

impl<'de> Deserialize<'de> for Pattern {
    fn deserialize<D: Deserializer<'de>>(d: D) -> Result<Pattern, D::Error> {
        let text = String::deserialize(d)?;
        text.parse().map_err(serde::de::Error::custom)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_pattern_prints_and_parses_as_its_bits() {
        let p: Pattern = "1011".parse().unwrap();
        assert_eq!((p.bits(), p.muscles()), (0b1011, 4));
        assert_eq!(p.to_string(), "1011");
        assert_eq!(
            (0..4).map(|i| p.is_on(i)).collect::<Vec<_>>(),
            [true, false, true, true]
        );
        assert!(!p.is_all_on());
        assert!(Pattern::all_on(4).unwrap().is_all_on());
        assert_eq!(Pattern::all_on(4).unwrap().to_string(), "1111");
        assert_eq!(Pattern::new(0, 4).unwrap().to_string(), "0000");
        for bad in ["", "10a1", "101010101", "2"] {
            assert!(bad.parse::<Pattern>().is_err(), "{bad}");
        }
        assert_eq!(Pattern::new(0b10000, 4), None);
        assert_eq!(serde_json::to_string(&p).unwrap(), "\"1011\"");
        assert_eq!(serde_json::from_str::<Pattern>("\"1011\"").unwrap(), p);
    }
}
