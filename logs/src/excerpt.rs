//! Short, escaped quotes of input text for error messages: a bad cell of any size is quoted by
//! at most [`MAX_CHARS`] characters, control characters and quotes escaped, with its full length
//! named when it was cut.

/// The most characters of an input an error message quotes.
pub const MAX_CHARS: usize = 40;

/// `text` as an error message quotes it: escaped (`\n`, `\u{1b}`, …) and cut after
/// [`MAX_CHARS`] characters with `… (N bytes)` appended.
pub fn excerpt(text: &str) -> String {
    let mut out = String::new();
    let mut chars = text.chars();
    for c in chars.by_ref().take(MAX_CHARS) {
        out.extend(c.escape_debug());
    }
    if chars.next().is_some() {
        out.push_str(&format!("… ({} bytes)", text.len()));
    }
    out
}

/// [`excerpt`] of bytes that may not be UTF-8 (invalid sequences shown as `\xNN`).
pub fn excerpt_bytes(bytes: &[u8]) -> String {
    match std::str::from_utf8(bytes) {
        Ok(s) => excerpt(s),
        Err(_) => {
            let head = &bytes[..bytes.len().min(MAX_CHARS)];
            let mut out: String = head.escape_ascii().to_string();
            if bytes.len() > head.len() {
                out.push_str(&format!("… ({} bytes)", bytes.len()));
            }
            out
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_text_is_quoted_whole_and_long_text_cut() {
        assert_eq!(excerpt("1.0.2"), "1.0.2");
        assert_eq!(excerpt("a\tb\n\u{1b}"), "a\\tb\\n\\u{1b}");
        let big = "9".repeat(1 << 20);
        let e = excerpt(&big);
        assert!(e.len() < 80, "{e}");
        assert!(e.ends_with(&format!("… ({} bytes)", 1 << 20)), "{e}");
        assert_eq!(excerpt_bytes(b"\xb5x"), "\\xb5x");
    }
}
