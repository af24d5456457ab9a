//! A guard run before an XML text is parsed: roxmltree's tokenizer recurses once per open
//! element, so 200,000 nested elements overflow the stack (an abort, not an error) before
//! any limit of ours can see them. The scan is a loop over the bytes.

/// Elements nested deeper than this are refused; real descriptions, SRDFs and Collada files
/// nest a few tens, and the expansion of 250 levels fits in a spawned thread's 2 MiB stack.
pub const MAX_XML_NESTING: usize = 250;

/// Elements nested deeper than [`MAX_XML_NESTING`], from `line`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TooDeep {
    /// The line (from 1) of the element past the limit.
    pub line: u32,
}

impl std::fmt::Display for TooDeep {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "line {}: elements nest deeper than {MAX_XML_NESTING}",
            self.line
        )
    }
}

impl From<TooDeep> for String {
    fn from(e: TooDeep) -> String {
        e.to_string()
    }
}

/// Refuses `text` when its elements nest deeper than [`MAX_XML_NESTING`], naming the line.
/// Comments, CDATA sections, processing instructions, the document type (with its internal
/// subset) and quoted attribute values are skipped; a text that is not XML is left to the
/// parser to refuse.
pub fn check_xml_nesting(text: &str) -> Result<(), TooDeep> {
    let bytes = text.as_bytes();
    let mut depth = 0usize;
    let mut i = 0;
    let skip_past = |from: usize, end: &[u8]| -> usize {
        bytes[from..]
            .windows(end.len())
            .position(|w| w == end)
            .map_or(bytes.len(), |p| from + p + end.len())
    };
    while i < bytes.len() {
        if bytes[i] != b'<' {
            i += 1;
            continue;
        }
        let rest = &bytes[i..];
        if rest.starts_with(b"<!--") {
            i = skip_past(i + 4, b"-->");
        } else if rest.starts_with(b"<![CDATA[") {
            i = skip_past(i + 9, b"]]>");
        } else if rest.starts_with(b"<?") {
            i = skip_past(i + 2, b"?>");
        } else if rest.starts_with(b"<!") {
            // A declaration; its internal subset in brackets may hold '>'.
            let mut j = i + 2;
            let mut brackets = 0usize;
            while j < bytes.len() {
                match bytes[j] {
                    b'[' => brackets += 1,
                    b']' => brackets = brackets.saturating_sub(1),
                    b'>' if brackets == 0 => break,
                    _ => {}
                }
                j += 1;
            }
            i = j + 1;
        } else if rest.starts_with(b"</") {
            depth = depth.saturating_sub(1);
            i = skip_past(i + 2, b">");
        } else {
            // A start tag: to its '>' outside quotes; "/>" closes it at once.
            let mut j = i + 1;
            let mut quote = None;
            while j < bytes.len() {
                match (quote, bytes[j]) {
                    (None, q @ (b'"' | b'\'')) => quote = Some(q),
                    (Some(q), c) if c == q => quote = None,
                    (None, b'>') => break,
                    _ => {}
                }
                j += 1;
            }
            let empty = j > 0 && j < bytes.len() && bytes[j - 1] == b'/';
            if !empty {
                depth += 1;
                if depth > MAX_XML_NESTING {
                    let line = 1 + bytes[..i].iter().filter(|&&b| b == b'\n').count();
                    return Err(TooDeep {
                        line: u32::try_from(line).unwrap_or(u32::MAX),
                    });
                }
            }
            i = j + 1;
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn deep_nesting_is_refused_before_parsing_and_real_documents_pass() {
        let deep = format!("<a>{}{}</a>", "<b>".repeat(200_000), "</b>".repeat(200_000));
        let err = check_xml_nesting(&deep).unwrap_err().to_string();
        assert!(
            err.contains("line 1") && err.contains("deeper than 250"),
            "{err}"
        );
        let at_limit = format!("{}{}", "<b>".repeat(250), "</b>".repeat(250));
        assert!(check_xml_nesting(&at_limit).is_ok());
        let tricky = "<?xml version=\"1.0\"?>\n<!DOCTYPE r [<!ENTITY e \"<x>\">]>\n\
                      <r a=\"<b>\" c='>'><!-- <d> --><![CDATA[<e>]]><f/><g></g></r>";
        assert!(check_xml_nesting(tricky).is_ok());
        let closed = format!("<r>{}</r>", "<x/>".repeat(10_000));
        assert!(check_xml_nesting(&closed).is_ok());
    }
}
