//! The reader's error: where in the file, which element and attribute, and what was wrong.

use std::fmt;

/// Why an input file could not be read.
///
/// Every error names the file and, when known, the line and column (1-based), the element and
/// the attribute; the message says what was expected and what was found. Errors that are not
/// tied to a place in the file (I/O) have line 0.
///
/// Displayed as `{file}:{line}:{column}: <{element}> attribute '{attribute}': {message}`, leaving
/// out the parts that are unknown.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{}{message}", location(.file, *.line, *.column, .element, .attribute))]
pub struct ReadError {
    /// The file name as given to the reader.
    pub file: String,
    /// Line, 1-based (0 when the error has no place in the file).
    pub line: u32,
    /// Column, 1-based (0 when unknown).
    pub column: u32,
    /// The element the error is about, without angle brackets.
    pub element: Option<String>,
    /// The attribute the error is about.
    pub attribute: Option<String>,
    /// What was wrong: what was expected and what was found.
    pub message: String,
}

impl ReadError {
    /// An error with no place in the file (I/O).
    pub(crate) fn without_position(file: &str, message: impl Into<String>) -> Self {
        ReadError {
            file: file.to_string(),
            line: 0,
            column: 0,
            element: None,
            attribute: None,
            message: message.into(),
        }
    }
}

/// The `file:line:column: <element> attribute 'a': ` prefix of a message.
fn location(
    file: &str,
    line: u32,
    column: u32,
    element: &Option<String>,
    attribute: &Option<String>,
) -> String {
    let mut s = String::new();
    use fmt::Write;
    // Writing to a String cannot fail.
    let _ = write!(s, "{file}");
    if line > 0 {
        let _ = write!(s, ":{line}:{column}");
    }
    s.push_str(": ");
    if let Some(e) = element {
        let _ = write!(s, "<{e}> ");
    }
    if let Some(a) = attribute {
        let _ = write!(s, "attribute '{a}': ");
    } else if element.is_some() {
        // "<Grid> : msg" reads badly; keep the colon next to the element.
        s.pop();
        s.push_str(": ");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn display_shows_every_known_part() {
        let e = ReadError {
            file: "in.xml".into(),
            line: 12,
            column: 5,
            element: Some("Grid".into()),
            attribute: Some("xmin".into()),
            message: "expected a number, found 'abc'".into(),
        };
        assert_eq!(
            e.to_string(),
            "in.xml:12:5: <Grid> attribute 'xmin': expected a number, found 'abc'"
        );
    }

    #[test]
    fn display_leaves_out_unknown_parts() {
        let mut e = ReadError::without_position("in.xml", "No such file");
        assert_eq!(e.to_string(), "in.xml: No such file");
        e.line = 3;
        e.column = 1;
        e.element = Some("Body".into());
        assert_eq!(e.to_string(), "in.xml:3:1: <Body>: No such file");
    }
}
