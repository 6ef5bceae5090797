//! Layout of the JSON this crate writes.
//!
//! serde_json's pretty printer puts every array element on its own line, so a position
//! `[x, y, z]` takes five lines and a solved scene of the trivial model 1.1 MB; with arrays of
//! numbers on one line it is less than half that, and faster to write and to read.

/// `pretty` (JSON as serde_json's pretty printer writes it) with every array whose elements
/// are all numbers on one line, `[1.0, 2.5, -3.0]`. Strings are copied unchanged, whatever
/// they hold; the result parses to the same document.
pub fn inline_number_arrays(pretty: &str) -> String {
    let bytes = pretty.as_bytes();
    let mut out = String::with_capacity(pretty.len());
    // Start of the text not yet copied to `out`.
    let mut copied = 0;
    let mut i = 0;
    let mut in_string = false;
    while i < bytes.len() {
        let b = bytes[i];
        if in_string {
            match b {
                b'\\' => i += 1,
                b'"' => in_string = false,
                _ => {}
            }
            i += 1;
            continue;
        }
        match b {
            b'"' => in_string = true,
            b'[' => {
                if let Some((end, numbers)) = number_array(pretty, i) {
                    out.push_str(&pretty[copied..i]);
                    out.push('[');
                    out.push_str(&numbers.join(", "));
                    out.push(']');
                    i = end + 1;
                    copied = i;
                    continue;
                }
            }
            _ => {}
        }
        i += 1;
    }
    out.push_str(&pretty[copied..]);
    out
}

/// If the array opening at byte `open` of `text` holds only numbers (at least one), the index of
/// its closing bracket and its numbers' text.
fn number_array(text: &str, open: usize) -> Option<(usize, Vec<&str>)> {
    let bytes = text.as_bytes();
    let mut numbers = Vec::new();
    let mut i = open + 1;
    loop {
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        let start = i;
        while i < bytes.len() && matches!(bytes[i], b'0'..=b'9' | b'-' | b'+' | b'.' | b'e' | b'E')
        {
            i += 1;
        }
        if i == start {
            return None;
        }
        numbers.push(&text[start..i]);
        while i < bytes.len() && bytes[i].is_ascii_whitespace() {
            i += 1;
        }
        match bytes.get(i)? {
            b',' => i += 1,
            b']' => return Some((i, numbers)),
            _ => return None,
        }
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
            "nested": [[1, 2], [3, 4]],
            "mixed": [1, "two", 3],
            "objects": [{"a": [0.25]}, {"b": "x [1, 2] \" ["}],
            "text": "[1,\n 2]",
        });
        let pretty = serde_json::to_string_pretty(&value).unwrap();
        let inline = inline_number_arrays(&pretty);
        assert!(
            inline.contains("\"position\": [1.5, -2.0, 3e-7]"),
            "{inline}"
        );
        assert!(
            inline.contains("[1, 2]") && inline.contains("[3, 4]"),
            "{inline}"
        );
        assert!(inline.contains("\"a\": [0.25]"), "{inline}");
        // A string's brackets are not touched; a mixed array keeps its lines.
        assert!(inline.contains(r#""x [1, 2] \" [""#), "{inline}");
        assert!(inline.contains("\"two\",\n"), "{inline}");
        let back: serde_json::Value = serde_json::from_str(&inline).unwrap();
        assert_eq!(back, value);
        assert!(inline.len() < pretty.len());
    }
}
