//! YAML documents (xacro's `load_yaml`, MoveIt's `joint_limits.yaml`), parsed by saphyr.

use saphyr::{LoadableYamlNode, Yaml};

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
}
