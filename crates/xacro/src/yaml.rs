//! YAML documents (xacro's `load_yaml`, MoveIt's `joint_limits.yaml`), parsed by saphyr.

use saphyr::{LoadableYamlNode, Yaml};
use saphyr_parser::{Event, Parser};
use std::collections::HashMap;

/// The most nodes a text may expand to, aliases counted as the nodes they copy: saphyr
/// clones an anchored node at each alias, so nine levels of ten aliases (a "billion laughs"
/// document of 500 bytes) would build 10^9 nodes. ROS's YAML files hold a few thousand.
const MAX_NODES: u64 = 1_000_000;

/// Refuses a text whose nodes, aliases expanded, exceed [`MAX_NODES`], reading its events
/// only (nothing is built; saphyr's parser bounds the nesting itself).
fn check_expansion(text: &str) -> Result<(), String> {
    let mut anchors: HashMap<usize, u64> = HashMap::new();
    // Per open collection: its anchor and the nodes under it so far.
    let mut open: Vec<(usize, u64)> = Vec::new();
    let mut total: u64 = 0;
    for event in Parser::new_from_str(text) {
        let (event, span) = event.map_err(|e| e.to_string())?;
        let line = span.start.line();
        let (anchor, nodes) = match event {
            Event::SequenceStart(anchor, _) | Event::MappingStart(anchor, _) => {
                open.push((anchor, 1));
                continue;
            }
            Event::SequenceEnd | Event::MappingEnd => match open.pop() {
                Some(closed) => closed,
                None => continue,
            },
            Event::Scalar(_, _, anchor, _) => (anchor, 1),
            Event::Alias(id) => (0, anchors.get(&id).copied().unwrap_or(1)),
            _ => continue,
        };
        if anchor > 0 {
            anchors.insert(anchor, nodes);
        }
        match open.last_mut() {
            Some((_, under)) => *under = under.saturating_add(nodes),
            None => total = total.saturating_add(nodes),
        }
        let pending: u64 = open.iter().map(|(_, n)| *n).fold(0, u64::saturating_add);
        if total.saturating_add(pending) > MAX_NODES {
            return Err(format!(
                "line {line}: the document expands to more than {MAX_NODES} nodes (are aliases \
                 copying aliases?)"
            ));
        }
    }
    Ok(())
}

/// The documents in `text`. Directive lines (`%YAML`, `%TAG`, or any `%` line) are refused
/// before parsing: saphyr 0.0.12 loops without end on an unknown directive at the end of
/// the text (found by fuzzing), and ROS's YAML files use none.
pub fn parse(text: &str) -> Result<Vec<Yaml<'static>>, String> {
    if let Some((i, _)) = text.lines().enumerate().find(|(_, l)| l.starts_with('%')) {
        return Err(format!(
            "line {}: YAML directives (`%...`) are not supported",
            i + 1
        ));
    }
    check_expansion(text)?;
    Yaml::load_from_str(text).map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    #[test]
    fn a_directive_is_refused_not_parsed() {
        let err = super::parse("a: 1\n%j1acr").unwrap_err();
        assert!(
            err.contains("line 2") && err.contains("directives"),
            "{err}"
        );
        assert_eq!(super::parse("a: [1, 2]\n").unwrap().len(), 1);
    }

    #[test]
    fn aliases_that_copy_aliases_are_refused_before_they_are_built() {
        let mut bomb = String::from("a: &a [x, x, x, x, x, x, x, x, x, x]\n");
        for (prev, name) in "abcdefgh".chars().zip("bcdefghi".chars()) {
            let refs = vec![format!("*{prev}"); 10].join(", ");
            bomb += &format!("{name}: &{name} [{refs}]\n");
        }
        let err = super::parse(&bomb).unwrap_err();
        assert!(err.contains("more than 1000000 nodes"), "{err}");
        // A few aliases, as ROS files use them, are fine and expanded.
        let ok = super::parse("d: &d {v: 1.0}\nj1: *d\nj2: *d\n").unwrap();
        assert_eq!(ok[0]["j2"]["v"].as_floating_point(), Some(1.0));
        let deep = format!("{}{}", "[".repeat(300), "]".repeat(300));
        let err = super::parse(&deep).unwrap_err();
        assert!(err.contains("recursion limit exceeded"), "{err}");
    }
}
