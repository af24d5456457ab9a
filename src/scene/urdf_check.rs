//! A pass over the URDF's XML before urdf-rs reads it, for what urdf-rs lets through or
//! reports without saying where: the document itself (empty, truncated, not `<robot>`), names
//! used twice, a moving joint without `<limit>`, and every number the collision check uses
//! (finite and in range), each reported with its line and element.

use super::sane::{check, Quantity};
use roxmltree::{Document, Node};

/// `Ok` when the URDF text passes; otherwise the message, starting with the line at fault.
pub(super) fn precheck(text: &str) -> Result<(), String> {
    if text.trim().is_empty() {
        return Err("the file is empty: a URDF is an XML document whose root is <robot>".into());
    }
    ::xacro::check_xml_nesting(text)?;
    let doc = Document::parse(text).map_err(|e| format!("not well-formed XML: {e}"))?;
    let line = |n: Node| doc.text_pos_at(n.range().start).row;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(format!(
            "line {}: the root element is <{}>, a URDF's is <robot>",
            line(root),
            root.tag_name().name()
        ));
    }
    for tag in ["link", "joint"] {
        let mut seen: Vec<(&str, u32)> = Vec::new();
        for n in root.children().filter(|n| n.has_tag_name(tag)) {
            let Some(name) = n.attribute("name") else {
                return Err(format!("line {}: <{tag}> without a `name`", line(n)));
            };
            if let Some((_, first)) = seen.iter().find(|(s, _)| *s == name) {
                return Err(format!(
                    "line {}: two {tag}s are named `{name}` (the first at line {first})",
                    line(n)
                ));
            }
            seen.push((name, line(n)));
        }
    }
    for joint in root.children().filter(|n| n.has_tag_name("joint")) {
        check_joint(joint, &line)?;
    }
    for link in root.children().filter(|n| n.has_tag_name("link")) {
        let name = link.attribute("name").unwrap_or_default();
        for collision in link.children().filter(|n| n.has_tag_name("collision")) {
            let what = format!("link `{name}` <collision>");
            for child in collision.children().filter(Node::is_element) {
                match child.tag_name().name() {
                    "origin" => check_origin(child, &what, &line)?,
                    "geometry" => check_geometry(child, &what, &line)?,
                    _ => {}
                }
            }
        }
    }
    Ok(())
}

fn check_joint(joint: Node, line: &dyn Fn(Node) -> u32) -> Result<(), String> {
    let name = joint.attribute("name").unwrap_or_default();
    let kind = joint.attribute("type").unwrap_or_default();
    let what = format!("joint `{name}`");
    let angular = matches!(kind, "revolute" | "continuous");
    let position = if angular {
        Quantity::Angle
    } else {
        Quantity::Length
    };
    let limit = joint.children().find(|n| n.has_tag_name("limit"));
    if matches!(kind, "revolute" | "prismatic") && limit.is_none() {
        return Err(format!(
            "line {}: {what} is {kind} but has no <limit>: URDF requires one (lower and upper \
             bound the motion)",
            line(joint)
        ));
    }
    for child in joint.children().filter(Node::is_element) {
        match child.tag_name().name() {
            "origin" => check_origin(child, &what, line)?,
            "axis" => numbers(child, "xyz", 3, Quantity::Factor, &what, line)?,
            "limit" => {
                for attr in ["lower", "upper"] {
                    numbers(child, attr, 1, position, &what, line)?;
                }
                for attr in ["velocity", "effort"] {
                    numbers(child, attr, 1, Quantity::Rate, &what, line)?;
                }
            }
            "mimic" => {
                numbers(child, "multiplier", 1, Quantity::Factor, &what, line)?;
                numbers(child, "offset", 1, position, &what, line)?;
            }
            _ => {}
        }
    }
    Ok(())
}

fn check_origin(origin: Node, what: &str, line: &dyn Fn(Node) -> u32) -> Result<(), String> {
    numbers(origin, "xyz", 3, Quantity::Length, what, line)?;
    numbers(origin, "rpy", 3, Quantity::Angle, what, line)
}

fn check_geometry(geometry: Node, what: &str, line: &dyn Fn(Node) -> u32) -> Result<(), String> {
    for shape in geometry.children().filter(Node::is_element) {
        let (attrs, quantity): (&[(&str, usize)], Quantity) = match shape.tag_name().name() {
            "box" => (&[("size", 3)], Quantity::Size),
            "cylinder" | "capsule" => (&[("radius", 1), ("length", 1)], Quantity::Size),
            "sphere" => (&[("radius", 1)], Quantity::Size),
            "mesh" => (&[("scale", 3)], Quantity::Factor),
            _ => continue,
        };
        for &(attr, count) in attrs {
            numbers(shape, attr, count, quantity, what, line)?;
        }
    }
    Ok(())
}

/// Checks attribute `attr` of `node`, when present: `count` sane numbers of `quantity`.
fn numbers(
    node: Node,
    attr: &str,
    count: usize,
    quantity: Quantity,
    what: &str,
    line: &dyn Fn(Node) -> u32,
) -> Result<(), String> {
    let Some(text) = node.attribute(attr) else {
        return Ok(());
    };
    let at = || {
        format!(
            "line {}: {what} <{} {attr}=\"{text}\">",
            line(node),
            node.tag_name().name()
        )
    };
    let values: Vec<&str> = text.split_whitespace().collect();
    if values.len() != count {
        return Err(format!(
            "{}: {count} number{} expected, found {}",
            at(),
            if count == 1 { "" } else { "s" },
            values.len()
        ));
    }
    for v in values {
        let x: f64 = v
            .parse()
            .map_err(|_| format!("{}: `{v}` is not a number", at()))?;
        check(x, quantity).map_err(|e| format!("{}: {e}", at()))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn robot(body: &str) -> String {
        format!("<robot name=\"r\">\n<link name=\"a\"/>\n<link name=\"b\"/>\n{body}\n</robot>")
    }

    #[test]
    fn documents_that_are_not_urdf_are_named() {
        assert!(precheck("").unwrap_err().contains("empty"));
        assert!(precheck("<robot name=\"r\"><link name=")
            .unwrap_err()
            .contains("not well-formed XML"));
        assert!(precheck("hello").unwrap_err().contains("not well-formed"));
        let e = precheck("<sdf version=\"1.6\"/>").unwrap_err();
        assert!(e.contains("line 1") && e.contains("<sdf>"), "{e}");
    }

    #[test]
    fn names_used_twice_are_named_with_both_lines() {
        let e = precheck(&robot("<link name=\"a\"/>")).unwrap_err();
        assert!(
            e.contains("two links are named `a`") && e.contains("line 2"),
            "{e}"
        );
        let j = "<joint name=\"j\" type=\"fixed\"><parent link=\"a\"/><child link=\"b\"/></joint>";
        let e = precheck(&robot(&format!("{j}\n{j}"))).unwrap_err();
        assert!(e.contains("two joints are named `j`"), "{e}");
    }

    #[test]
    fn non_finite_and_huge_numbers_are_located() {
        let joint = |inner: &str| {
            robot(&format!(
                "<joint name=\"j\" type=\"revolute\"><parent link=\"a\"/><child link=\"b\"/>\
                 {inner}</joint>"
            ))
        };
        let limit = "<limit lower=\"-1\" upper=\"1\" effort=\"1\" velocity=\"1\"/>";
        assert!(precheck(&joint(limit)).is_ok());
        for (inner, needle) in [
            ("<origin xyz=\"0 NaN 0.1\"/>", "NaN is not a finite"),
            ("<origin rpy=\"0 0 inf\"/>", "inf is not a finite"),
            ("<origin xyz=\"1e300 0 0\"/>", "outside"),
            ("<origin xyz=\"0 0\"/>", "3 numbers expected"),
            ("<mimic joint=\"k\" multiplier=\"NaN\"/>", "multiplier"),
            ("<mimic joint=\"k\" offset=\"-inf\"/>", "offset"),
            ("<axis xyz=\"0 0 x\"/>", "`x` is not a number"),
        ] {
            let e = precheck(&joint(&format!("{limit}{inner}"))).unwrap_err();
            assert!(
                e.contains(needle) && e.contains("joint `j`") && e.contains("line 4"),
                "{inner}: {e}"
            );
        }
        let e = precheck(&joint("")).unwrap_err();
        assert!(e.contains("has no <limit>"), "{e}");
        let link = |geometry: &str| {
            format!(
                "<robot name=\"r\"><link name=\"a\"><collision>\n{geometry}</collision></link>\
                 </robot>"
            )
        };
        for geometry in [
            "<origin xyz=\"0 0 NaN\"/>",
            "<geometry><box size=\"1 1 inf\"/></geometry>",
            "<geometry><sphere radius=\"0\"/></geometry>",
            "<geometry><cylinder radius=\"1\" length=\"1e9\"/></geometry>",
            "<geometry><mesh filename=\"m.stl\" scale=\"1 1 NaN\"/></geometry>",
        ] {
            let e = precheck(&link(geometry)).unwrap_err();
            assert!(
                e.contains("link `a` <collision>") && e.contains("line 2"),
                "{geometry}: {e}"
            );
        }
    }
}
