//! A minimal indenting XML writer for the exporters: elements with attributes, nothing else.

use crate::math::Vec3;
use std::fmt::Write;

/// An XML document being written, two spaces of indent per level.
#[derive(Debug, Default)]
pub struct Xml {
    text: String,
    open: Vec<String>,
}

/// Escapes an attribute value (`&`, `<`, `>`, `"`, `'`).
pub fn escape(value: &str) -> String {
    let mut s = String::with_capacity(value.len());
    for c in value.chars() {
        match c {
            '&' => s.push_str("&amp;"),
            '<' => s.push_str("&lt;"),
            '>' => s.push_str("&gt;"),
            '"' => s.push_str("&quot;"),
            '\'' => s.push_str("&apos;"),
            c => s.push(c),
        }
    }
    s
}

/// A float in its shortest round-trip form (`1`, `0.25`, `1e-7`).
pub fn num(v: f32) -> String {
    if v == 0.0 { "0".into() } else { format!("{v}") }
}

/// Three floats separated by commas (Mitsuba's `rgb` / `point` syntax).
pub fn vec3(v: Vec3) -> String {
    format!("{}, {}, {}", num(v.x), num(v.y), num(v.z))
}

impl Xml {
    /// A document starting with the XML declaration.
    pub fn new() -> Self {
        Self {
            text: "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n".into(),
            open: Vec::new(),
        }
    }

    fn start(&mut self, tag: &str, attrs: &[(&str, &str)]) {
        for _ in 0..self.open.len() {
            self.text.push_str("  ");
        }
        self.text.push('<');
        self.text.push_str(tag);
        for (k, v) in attrs {
            let _ = write!(self.text, " {k}=\"{}\"", escape(v));
        }
    }

    /// Opens `<tag attrs>`; close it with [`Xml::close`].
    pub fn open(&mut self, tag: &str, attrs: &[(&str, &str)]) {
        self.start(tag, attrs);
        self.text.push_str(">\n");
        self.open.push(tag.to_string());
    }

    /// Writes an empty element `<tag attrs/>`.
    pub fn leaf(&mut self, tag: &str, attrs: &[(&str, &str)]) {
        self.start(tag, attrs);
        self.text.push_str("/>\n");
    }

    /// Writes `<!-- text -->` (the text must not contain `--`).
    pub fn comment(&mut self, text: &str) {
        for _ in 0..self.open.len() {
            self.text.push_str("  ");
        }
        let _ = writeln!(self.text, "<!-- {} -->", text.replace("--", "- -"));
    }

    /// Closes the innermost open element.
    pub fn close(&mut self) {
        let tag = self.open.pop().expect("close without open: a programming error");
        for _ in 0..self.open.len() {
            self.text.push_str("  ");
        }
        let _ = writeln!(self.text, "</{tag}>");
    }

    /// A typed Mitsuba property `<kind name="name" value="value"/>`.
    pub fn prop(&mut self, kind: &str, name: &str, value: &str) {
        self.leaf(kind, &[("name", name), ("value", value)]);
    }

    /// The finished document (every element closed).
    pub fn finish(self) -> String {
        assert!(self.open.is_empty(), "unclosed elements: {:?}", self.open);
        self.text
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn writes_nested_escaped_elements() {
        let mut x = Xml::new();
        x.open("scene", &[("version", "3.0.0")]);
        x.prop("string", "filename", "a&b\"c");
        x.close();
        let s = x.finish();
        assert!(
            s.contains("<scene version=\"3.0.0\">\n  <string name=\"filename\" value=\"a&amp;b&quot;c\"/>\n</scene>\n")
        );
        assert_eq!(num(0.25), "0.25");
        assert_eq!(vec3(Vec3::new(1.0, 0.5, 2.0)), "1, 0.5, 2");
    }
}
