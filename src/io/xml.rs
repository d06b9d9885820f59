//! How deep an XML text nests its elements, found by one scan of its bytes before any parser
//! sees it. urdf-rs, xacro-rs, roxmltree (0.20 recurses once per element) and mesh-loader's
//! COLLADA reader all recurse per level: a file nested 20,000 deep overflows their stack and
//! aborts the process, which no error handling can catch.

use std::path::Path;

use super::InputError;
use crate::limits::MAX_XML_DEPTH;

/// Where a text first nests deeper than allowed: the element's name and its line (1-based).
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct TooDeep {
    pub element: String,
    pub line: u64,
}

/// The first element of `text` nested deeper than `max` elements, if any. Comments, CDATA,
/// processing instructions, the DOCTYPE (with its internal subset) and quoted attribute
/// values are skipped, so a `<` or `>` inside them counts for nothing. A text that is not
/// well-formed is scanned as far as it goes: its parser reports what is wrong with it.
pub fn too_deep(text: &str, max: usize) -> Option<TooDeep> {
    let bytes = text.as_bytes();
    let find = |from: usize, pattern: &[u8]| {
        bytes
            .get(from..)?
            .windows(pattern.len())
            .position(|w| w == pattern)
            .map(|at| from + at + pattern.len())
    };
    let mut depth = 0usize;
    let mut i = 0;
    while let Some(at) = bytes.get(i..)?.iter().position(|&b| b == b'<') {
        let start = i + at;
        let rest = &bytes[start..];
        i = if rest.starts_with(b"<!--") {
            find(start + 4, b"-->")?
        } else if rest.starts_with(b"<![CDATA[") {
            find(start + 9, b"]]>")?
        } else if rest.starts_with(b"<?") {
            find(start + 2, b"?>")?
        } else if rest.starts_with(b"<!") {
            declaration_end(bytes, start + 2)?
        } else {
            let end = tag_end(bytes, start + 1)?;
            if rest.starts_with(b"</") {
                depth = depth.saturating_sub(1);
            } else if bytes[end - 2] != b'/' {
                depth += 1;
                if depth > max {
                    let name: String = text[start + 1..end - 1]
                        .split(|c: char| c.is_whitespace() || c == '/' || c == '>')
                        .next()
                        .unwrap_or_default()
                        .to_string();
                    let line = 1 + bytes[..start].iter().filter(|&&b| b == b'\n').count();
                    return Some(TooDeep {
                        element: name,
                        line: line as u64,
                    });
                }
            }
            end
        };
    }
    None
}

/// The index after the `>` that ends a tag whose name starts at `from`, skipping quoted
/// attribute values.
fn tag_end(bytes: &[u8], from: usize) -> Option<usize> {
    let mut quote = None;
    for (at, &b) in bytes.get(from..)?.iter().enumerate() {
        match (quote, b) {
            (None, b'"' | b'\'') => quote = Some(b),
            (Some(q), _) if b == q => quote = None,
            (None, b'>') => return Some(from + at + 1),
            _ => {}
        }
    }
    None
}

/// The index after the `>` that ends a `<!...>` declaration, skipping its internal subset
/// (`[...]`) and quoted strings.
fn declaration_end(bytes: &[u8], from: usize) -> Option<usize> {
    let mut quote = None;
    let mut subset = 0usize;
    for (at, &b) in bytes.get(from..)?.iter().enumerate() {
        match (quote, b) {
            (None, b'"' | b'\'') => quote = Some(b),
            (Some(q), _) if b == q => quote = None,
            (None, b'[') => subset += 1,
            (None, b']') => subset = subset.saturating_sub(1),
            (None, b'>') if subset == 0 => return Some(from + at + 1),
            _ => {}
        }
    }
    None
}

/// Refuses `text` (the file at `path`) when it nests deeper than [`MAX_XML_DEPTH`] elements.
pub fn check_xml_depth(text: &str, path: &Path) -> Result<(), InputError> {
    match too_deep(text, MAX_XML_DEPTH) {
        None => Ok(()),
        Some(TooDeep { element, line }) => Err(InputError::new(
            path,
            format!("<{element}> is nested more than {MAX_XML_DEPTH} elements deep"),
            "real descriptions nest a few elements deep: check the file",
        )
        .at_line(line)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn nested(depth: usize) -> String {
        format!(
            "<a>{}{}</a>",
            "<b x='>'>".repeat(depth - 1),
            "</b>".repeat(depth - 1)
        )
    }

    #[test]
    fn the_depth_counts_open_elements_only() {
        assert_eq!(too_deep(&nested(5), 5), None);
        let deep = too_deep(&nested(6), 5).expect("six deep");
        assert_eq!((deep.element.as_str(), deep.line), ("b", 1));
        // Closed and empty elements do not add up.
        let flat = "<r>".to_string() + &"<e/><f></f>".repeat(1000) + "</r>";
        assert_eq!(too_deep(&flat, 2), None);
    }

    #[test]
    fn markup_that_is_not_an_element_is_skipped() {
        let text = "<?xml version=\"1.0\"?>\n<!DOCTYPE r [<!ENTITY e \"<a><a>\">]>\n\
                    <!-- <a><a><a> -->\n<r a=\"<a>\" b='/>'><![CDATA[<a><a><a>]]><s/>\n<t>\n</t></r>";
        assert_eq!(too_deep(text, 2), None);
        let deep = too_deep(text, 1).expect("t is two deep");
        assert_eq!((deep.element.as_str(), deep.line), ("t", 5));
    }

    #[test]
    fn unfinished_markup_ends_the_scan() {
        assert_eq!(too_deep("<a><b><!-- <c><d>", 2), None);
        assert_eq!(too_deep("<a><b x='", 1), None);
    }
}
