//! MoveIt's `joint_limits.yaml` (`joint_limits: NAME: {has_velocity_limits, max_velocity,
//! has_acceleration_limits, max_acceleration}`), named by the task's `joint_limits`: it
//! overrides the description's velocity limits and adds acceleration limits, which time
//! costs and motion profiles use unless the command line gives others. Keys may hold
//! `$(arg NAME)`, as panda_moveit_config's do (MoveIt loads the file with substitution);
//! they take the task's xacro arguments.

use super::sane::MAX_RATE;
use crate::{Error, Result};
use saphyr::{Scalar, Yaml};
use std::collections::BTreeMap;
use std::path::Path;

/// One joint's limits from the file, in radians or metres per second (squared).
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct JointLimits {
    /// `max_velocity`, when `has_velocity_limits` (or the value alone) is given.
    pub velocity: Option<f64>,
    /// `max_acceleration`, when `has_acceleration_limits` (or the value alone) is given.
    pub acceleration: Option<f64>,
}

fn error(path: &Path, message: String) -> Error {
    Error::TaskField {
        path: path.into(),
        field: "joint_limits".into(),
        message,
    }
}

/// `$(arg NAME)` replaced by the argument's value.
fn substitute(path: &Path, key: &str, args: &[(String, String)]) -> Result<String> {
    let mut out = String::new();
    let mut rest = key;
    while let Some(at) = rest.find("$(") {
        out.push_str(&rest[..at]);
        let end = rest[at..]
            .find(')')
            .ok_or_else(|| error(path, format!("key `{key}`: unterminated `$(`")))?;
        let words: Vec<&str> = rest[at + 2..at + end].split_whitespace().collect();
        let ["arg", name] = words.as_slice() else {
            return Err(error(
                path,
                format!("key `{key}`: only $(arg NAME) is substituted"),
            ));
        };
        let value = args.iter().rev().find(|(k, _)| k == name).ok_or_else(|| {
            error(
                path,
                format!("key `{key}` needs the xacro argument `{name}`: give it in xacro_args"),
            )
        })?;
        out.push_str(&value.1);
        rest = &rest[at + end + 1..];
    }
    out.push_str(rest);
    Ok(out)
}

fn number(value: Option<&Yaml>) -> Option<f64> {
    match value? {
        Yaml::Value(Scalar::Integer(i)) => Some(*i as f64),
        Yaml::Value(Scalar::FloatingPoint(f)) => Some(**f),
        _ => None,
    }
}

fn flag(value: Option<&Yaml>) -> Option<bool> {
    match value? {
        Yaml::Value(Scalar::Boolean(b)) => Some(*b),
        _ => None,
    }
}

/// The limits in `path`, by joint name.
pub fn read(path: &Path, args: &[(String, String)]) -> Result<BTreeMap<String, JointLimits>> {
    let text = crate::files::read_text(path)?;
    let documents =
        ::xacro::yaml::parse(&text).map_err(|e| error(path, format!("not YAML: {e}")))?;
    let root = documents
        .into_iter()
        .next()
        .unwrap_or(Yaml::Value(Scalar::Null));
    let Some(joints) = root.as_mapping_get("joint_limits") else {
        return Err(error(path, "no `joint_limits:` mapping".into()));
    };
    let Yaml::Mapping(joints) = joints else {
        return Err(error(
            path,
            "`joint_limits` is not a mapping of joints".into(),
        ));
    };
    let mut out = BTreeMap::new();
    for (key, entry) in joints {
        let Some(key) = key.as_str() else {
            return Err(error(path, "a joint name is not a string".into()));
        };
        let name = substitute(path, key, args)?;
        let Yaml::Mapping(fields) = entry else {
            return Err(error(path, format!("joint `{name}`: not a mapping")));
        };
        let field = |f: &'static str| fields.get(&Yaml::value_from_str(f));
        let mut limits = JointLimits::default();
        for (slot, has, max) in [
            (&mut limits.velocity, "has_velocity_limits", "max_velocity"),
            (
                &mut limits.acceleration,
                "has_acceleration_limits",
                "max_acceleration",
            ),
        ] {
            let enabled = match field(has) {
                None => field(max).is_some(),
                Some(_) => flag(field(has)).ok_or_else(|| {
                    error(
                        path,
                        format!("joint `{name}`: `{has}` is not true or false"),
                    )
                })?,
            };
            if !enabled {
                continue;
            }
            let value = number(field(max)).ok_or_else(|| {
                error(
                    path,
                    format!("joint `{name}`: `{has}` is true but `{max}` is not a number"),
                )
            })?;
            if !(value.is_finite() && value > 0.0 && value <= MAX_RATE) {
                return Err(error(
                    path,
                    format!("joint `{name}`: `{max}` = {value} is not a positive rate of at most {MAX_RATE}"),
                ));
            }
            *slot = Some(value);
        }
        out.insert(name, limits);
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn moveit_joint_limits_with_substituted_names() {
        let dir = tempfile::tempdir().unwrap();
        let path = dir.path().join("joint_limits.yaml");
        std::fs::write(
            &path,
            "default_velocity_scaling_factor: 0.1\njoint_limits:\n  $(arg arm_id)_joint1:\n    \
             has_velocity_limits: true\n    max_velocity: 2.175\n    has_acceleration_limits: true\n    \
             max_acceleration: 3\n  finger:\n    has_velocity_limits: false\n    max_velocity: 0.1\n    \
             has_acceleration_limits: false\n    max_acceleration: 0\n",
        )
        .unwrap();
        let args = [("arm_id".to_string(), "fr3".to_string())];
        let limits = read(&path, &args).unwrap();
        assert_eq!(
            limits["fr3_joint1"],
            JointLimits {
                velocity: Some(2.175),
                acceleration: Some(3.0)
            }
        );
        assert_eq!(limits["finger"], JointLimits::default());
        let err = read(&path, &[]).unwrap_err().to_string();
        assert!(err.contains("needs the xacro argument `arm_id`"), "{err}");
        std::fs::write(
            &path,
            "joint_limits:\n  j:\n    has_acceleration_limits: true\n    max_acceleration: -1\n",
        )
        .unwrap();
        let err = read(&path, &[]).unwrap_err().to_string();
        assert!(
            err.contains("`max_acceleration` = -1 is not a positive rate"),
            "{err}"
        );
        std::fs::write(
            &path,
            "joint_limits:\n  j:\n    has_velocity_limits: true\n    max_velocity: .nan\n",
        )
        .unwrap();
        let err = read(&path, &[]).unwrap_err().to_string();
        assert!(err.contains("`max_velocity` = NaN"), "{err}");
    }
}
