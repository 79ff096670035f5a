//! Small helpers over `roxmltree`: positions for errors, attribute and text parsing, and the
//! checks that reject unknown elements and attributes.

use crate::coords::parse_number;
use crate::error::ReadError;
use crate::units::{self, Units};
use roxmltree::{Document, Node};

/// Result of the reader.
pub(crate) type Result<T> = std::result::Result<T, ReadError>;

/// The file being read: its name, the parsed document and the warnings so far.
pub(crate) struct Ctx<'a, 'input> {
    /// File name for messages.
    pub file: &'a str,
    /// The document (entities already expanded by roxmltree).
    pub doc: &'a Document<'input>,
    /// Warnings, in the order they were found.
    pub warnings: Vec<String>,
    /// Units of the input (set from the Header before anything else is read).
    pub units: Units,
}

impl<'a, 'input> Ctx<'a, 'input> {
    /// An error at `node` (or at its attribute `attr` when present), naming both.
    pub fn error(&self, node: Node, attr: Option<&str>, message: impl Into<String>) -> ReadError {
        let pos = attr
            .and_then(|a| node.attribute_node(a))
            .map(|a| a.range().start)
            .unwrap_or_else(|| node.range().start);
        let tp = self.doc.text_pos_at(pos);
        ReadError {
            file: self.file.to_string(),
            line: tp.row,
            column: tp.col,
            element: node
                .is_element()
                .then(|| node.tag_name().name().to_string()),
            attribute: attr.map(str::to_string),
            message: message.into(),
        }
    }

    /// A "not supported yet" error.
    pub fn unsupported(&self, node: Node, attr: Option<&str>, what: impl AsRef<str>) -> ReadError {
        self.error(node, attr, format!("not supported yet: {}", what.as_ref()))
    }

    /// Records a warning at `node`.
    pub fn warn(&mut self, node: Node, attr: Option<&str>, message: impl AsRef<str>) {
        let e = self.error(node, attr, message.as_ref());
        self.warnings.push(e.to_string());
    }

    /// Rejects attributes not in `allowed`.
    pub fn check_attributes(&self, node: Node, allowed: &[&str]) -> Result<()> {
        for a in node.attributes() {
            if !allowed.contains(&a.name()) {
                let expected = if allowed.is_empty() {
                    "it takes no attributes".to_string()
                } else {
                    format!("expected one of {}", allowed.join(", "))
                };
                return Err(self.error(
                    node,
                    Some(a.name()),
                    format!("unknown attribute '{}'; {expected}", a.name()),
                ));
            }
        }
        Ok(())
    }

    /// The element children of `node`; non-blank text between them is an error.
    pub fn children(&self, node: Node<'a, 'input>) -> Result<Vec<Node<'a, 'input>>> {
        let mut out = Vec::new();
        for c in node.children() {
            if c.is_element() {
                out.push(c);
            } else if c.is_text() {
                let t = c.text().unwrap_or("").trim();
                if !t.is_empty() {
                    return Err(self.error(
                        node,
                        None,
                        format!(
                            "unexpected text '{}'; expected only child elements",
                            short(t)
                        ),
                    ));
                }
            }
        }
        Ok(out)
    }

    /// The error for a child element this parent does not accept.
    pub fn unknown_element(&self, child: Node, expected: &[&str]) -> ReadError {
        let parent = child
            .parent_element()
            .map(|p| p.tag_name().name().to_string())
            .unwrap_or_default();
        let list = expected
            .iter()
            .map(|e| format!("<{e}>"))
            .collect::<Vec<_>>()
            .join(", ");
        self.error(
            child,
            None,
            format!(
                "unknown element <{}> in <{parent}>; expected one of {list}",
                child.tag_name().name()
            ),
        )
    }

    /// The element must be empty (`<SkipPostExtrapolation/>`, `<net/>`).
    pub fn expect_empty(&self, node: Node) -> Result<()> {
        self.check_attributes(node, &[])?;
        self.expect_empty_content(node)
    }

    /// The element holds neither child elements nor text (attributes are checked separately).
    pub fn expect_empty_content(&self, node: Node) -> Result<()> {
        if node.children().any(|c| c.is_element()) || !text_of(node).trim().is_empty() {
            return Err(self.error(node, None, "expected an empty element"));
        }
        Ok(())
    }

    /// A required attribute's value.
    pub fn req_attr<'n>(&self, node: Node<'n, 'input>, name: &str) -> Result<&'n str> {
        node.attribute(name)
            .ok_or_else(|| self.error(node, Some(name), "missing required attribute"))
    }

    /// An optional number attribute.
    pub fn attr_f64(&self, node: Node, name: &str) -> Result<Option<f64>> {
        match node.attribute(name) {
            None => Ok(None),
            Some(v) => parse_number(v).map(Some).ok_or_else(|| {
                self.error(node, Some(name), format!("expected a number, found '{v}'"))
            }),
        }
    }

    /// A required number attribute.
    pub fn req_f64(&self, node: Node, name: &str) -> Result<f64> {
        self.attr_f64(node, name)?
            .ok_or_else(|| self.error(node, Some(name), "missing required attribute (a number)"))
    }

    /// An optional integer attribute.
    pub fn attr_int(&self, node: Node, name: &str) -> Result<Option<i64>> {
        match node.attribute(name) {
            None => Ok(None),
            Some(v) => v.trim().parse::<i64>().map(Some).map_err(|_| {
                self.error(
                    node,
                    Some(name),
                    format!("expected an integer, found '{v}'"),
                )
            }),
        }
    }

    /// The text of a value element (no child elements allowed).
    pub fn text(&self, node: Node) -> Result<String> {
        if let Some(c) = node.children().find(|c| c.is_element()) {
            return Err(self.error(
                c,
                None,
                format!(
                    "unexpected element inside <{}>, which holds a value",
                    node.tag_name().name()
                ),
            ));
        }
        Ok(text_of(node))
    }

    /// A number element (`<MaxTime>20</MaxTime>`), with no attributes beyond `allowed`.
    pub fn text_f64(&self, node: Node, allowed: &[&str]) -> Result<f64> {
        self.check_attributes(node, allowed)?;
        let t = self.text(node)?;
        parse_number(&t).ok_or_else(|| {
            self.error(
                node,
                None,
                format!("expected a number, found '{}'", short(t.trim())),
            )
        })
    }

    /// An integer element (`<MPMMethod>2</MPMMethod>`).
    pub fn text_int(&self, node: Node) -> Result<i64> {
        self.check_attributes(node, &[])?;
        let t = self.text(node)?;
        t.trim().parse::<i64>().map_err(|_| {
            self.error(
                node,
                None,
                format!("expected an integer, found '{}'", short(t.trim())),
            )
        })
    }

    /// The factor of a length `units` attribute (to mm); 1 without one.
    pub fn length_scale(&mut self, node: Node) -> Result<f64> {
        let Some(u) = node.attribute("units") else {
            return Ok(1.0);
        };
        let f = units::length_unit(u.trim()).ok_or_else(|| {
            self.error(
                node,
                Some("units"),
                format!(
                    "unknown length unit '{u}'; expected one of {}",
                    units::LENGTH_UNITS
                ),
            )
        })?;
        if let Some(cs) = &self.units.consistent {
            if cs.length != "mm" {
                let msg = format!(
                    "units='{u}' converts to mm, as in NairnMPM, but the consistent length unit is '{}'",
                    cs.length
                );
                self.warn(node, Some("units"), msg);
            }
        }
        Ok(f)
    }

    /// The factor of a time `units` attribute (to seconds); 1 (seconds) without one.
    pub fn time_scale(&mut self, node: Node) -> Result<f64> {
        let Some(u) = node.attribute("units") else {
            return Ok(1.0);
        };
        let f = units::time_unit(u.trim()).ok_or_else(|| {
            self.error(
                node,
                Some("units"),
                format!(
                    "unknown time unit '{u}'; expected one of {}",
                    units::TIME_UNITS
                ),
            )
        })?;
        if let Some(cs) = &self.units.consistent {
            if cs.time != "s" && f != 1.0 {
                let msg = format!(
                    "units='{u}' converts to seconds, as in NairnMPM, but the consistent time unit is '{}'",
                    cs.time
                );
                self.warn(node, Some("units"), msg);
            }
        }
        Ok(f)
    }
}

/// All text inside an element (entities expanded), concatenated.
pub(crate) fn text_of(node: Node) -> String {
    node.children()
        .filter(|c| c.is_text())
        .filter_map(|c| c.text())
        .collect()
}

/// The element's name.
pub(crate) fn name<'n>(node: Node<'n, '_>) -> &'n str {
    node.tag_name().name()
}

/// Text shortened for a message.
fn short(t: &str) -> String {
    let mut s: String = t.chars().take(40).collect();
    if t.chars().count() > 40 {
        s.push_str("...");
    }
    s
}
