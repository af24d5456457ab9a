//! The document as XML: read into the owned tree with files and lines, and written back out.

use super::*;

pub(super) fn qualified(node: roxmltree::Node, namespace: Option<&str>, local: &str) -> String {
    match namespace {
        Some(XACRO_NS) => format!("xacro:{local}"),
        Some(uri) => match node.lookup_prefix(uri) {
            Some(prefix) => format!("{prefix}:{local}"),
            None => local.to_string(),
        },
        None => local.to_string(),
    }
}

pub(super) fn convert(
    document: &roxmltree::Document,
    node: roxmltree::Node,
    file: &Rc<Path>,
) -> Element {
    let name = qualified(node, node.tag_name().namespace(), node.tag_name().name());
    let attrs = node
        .attributes()
        .map(|a| {
            (
                qualified(node, a.namespace(), a.name()),
                a.value().to_string(),
            )
        })
        .collect();
    let children = node
        .children()
        .filter_map(|child| match child.node_type() {
            roxmltree::NodeType::Element => {
                Some(Node::Element(Rc::new(convert(document, child, file))))
            }
            roxmltree::NodeType::Text => Some(Node::Text(child.text().unwrap_or("").to_string())),
            roxmltree::NodeType::Comment => {
                Some(Node::Comment(child.text().unwrap_or("").to_string()))
            }
            _ => None,
        })
        .collect();
    let line = document.text_pos_at(node.range().start).row;
    Element {
        name,
        attrs,
        children,
        file: file.clone(),
        line,
    }
}

pub(super) fn escape(text: &str, attribute: bool) -> String {
    let mut out = String::with_capacity(text.len());
    for c in text.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' if attribute => out.push_str("&quot;"),
            '\n' if attribute => out.push_str("&#10;"),
            c => out.push(c),
        }
    }
    out
}

/// Writes `element` indented by two spaces a level; text that is only white space is
/// dropped (the indentation replaces it), other text is kept as written.
pub(super) fn write_element(
    element: &Element,
    namespaces: &[(String, String)],
    depth: usize,
    out: &mut String,
) {
    let indent = "  ".repeat(depth);
    out.push_str(&format!("{indent}<{}", element.name));
    let declarations = if depth == 0 { namespaces } else { &[] };
    for (k, v) in element.attrs.iter().chain(declarations) {
        out.push_str(&format!(" {k}=\"{}\"", escape(v, true)));
    }
    let meaningful: Vec<&Node> = element
        .children
        .iter()
        .filter(|n| !matches!(n, Node::Text(t) if t.trim().is_empty()))
        .collect();
    if meaningful.is_empty() {
        out.push_str("/>\n");
        return;
    }
    if meaningful.iter().all(|n| matches!(n, Node::Text(_))) {
        let text: String = meaningful
            .iter()
            .map(|n| {
                if let Node::Text(t) = n {
                    t.as_str()
                } else {
                    ""
                }
            })
            .collect();
        out.push_str(&format!(">{}</{}>\n", escape(&text, false), element.name));
        return;
    }
    out.push_str(">\n");
    for child in meaningful {
        match child {
            Node::Element(e) => write_element(e, namespaces, depth + 1, out),
            Node::Text(t) => out.push_str(&format!("{indent}  {}\n", escape(t.trim(), false))),
            Node::Comment(c) => {
                out.push_str(&format!("{indent}  <!--{}-->\n", c.replace("--", "- -")))
            }
        }
    }
    out.push_str(&format!("{indent}</{}>\n", element.name));
}
