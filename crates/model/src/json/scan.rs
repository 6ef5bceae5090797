//! A scan of a JSON document's top-level object that finds its entries without parsing
//! their values: how a scene's read finds the keys it keeps but does not know, after the
//! typed parse (a second parse with serde_json took that read a third of its time).

/// The entries of the top-level object of `text`, as (key with its quotes, value), both
/// slices of `text`, in document order; `None` if `text` is not an object. `text` must be
/// valid JSON (e.g. already parsed): the scan follows only strings and brackets.
pub(crate) fn top_level_entries(text: &str) -> Option<Vec<(&str, &str)>> {
    let b = text.as_bytes();
    let mut i = skip_space(b, 0);
    if b.get(i) != Some(&b'{') {
        return None;
    }
    i += 1;
    let mut entries = Vec::new();
    loop {
        i = skip_space(b, i);
        match b.get(i)? {
            b'}' => return Some(entries),
            b',' => i = skip_space(b, i + 1),
            _ => {}
        }
        let key_end = string_end(b, i)?;
        let key = &text[i..key_end];
        i = skip_space(b, key_end);
        if b.get(i) != Some(&b':') {
            return None;
        }
        let start = skip_space(b, i + 1);
        i = value_end(b, start)?;
        entries.push((key, &text[start..i]));
    }
}

fn skip_space(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// The index just past the string that opens at `i`.
fn string_end(b: &[u8], i: usize) -> Option<usize> {
    if b.get(i) != Some(&b'"') {
        return None;
    }
    let mut j = i + 1;
    while j < b.len() {
        match b[j] {
            b'\\' => j += 2,
            b'"' => return Some(j + 1),
            _ => j += 1,
        }
    }
    None
}

/// The index just past the value that starts at `i`.
fn value_end(b: &[u8], i: usize) -> Option<usize> {
    match b.get(i)? {
        b'"' => string_end(b, i),
        b'[' | b'{' => {
            let mut depth = 0usize;
            let mut j = i;
            while j < b.len() {
                match b[j] {
                    b'"' => {
                        j = string_end(b, j)?;
                        continue;
                    }
                    b'[' | b'{' => depth += 1,
                    b']' | b'}' => {
                        depth -= 1;
                        if depth == 0 {
                            return Some(j + 1);
                        }
                    }
                    _ => {}
                }
                j += 1;
            }
            None
        }
        _ => {
            let mut j = i;
            while j < b.len() && !matches!(b[j], b',' | b'}' | b']') && !b[j].is_ascii_whitespace()
            {
                j += 1;
            }
            Some(j)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_entries_are_those_serde_json_finds() {
        let text = r#" { "a" : [1, {"x": "]}\""}, [2]], "b\"c": "{[", "d": -1.5e3,
            "e": {"f": {}}, "g": null, "h": true , "i": [] } "#;
        let entries = top_level_entries(text).unwrap();
        let parsed: serde_json::Map<String, serde_json::Value> =
            serde_json::from_str(text).unwrap();
        assert_eq!(entries.len(), parsed.len());
        for ((key, value), (k, v)) in entries.iter().zip(&parsed) {
            assert_eq!(&serde_json::from_str::<String>(key).unwrap(), k);
            assert_eq!(
                &serde_json::from_str::<serde_json::Value>(value).unwrap(),
                v
            );
        }
        assert_eq!(top_level_entries("{}").unwrap(), vec![]);
        assert_eq!(top_level_entries("[1]"), None);
    }
}
