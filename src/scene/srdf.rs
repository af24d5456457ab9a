//! SRDF files the MoveIt way: `<disable_collisions>`, `<disable_default_collisions>` with
//! `<enable_collisions>` exceptions, and `<virtual_joint>` (accepted: the robot's root stays
//! where the URDF puts it, which is what a fixed virtual joint to `world` means), and the
//! named `<group_state>`s, which MoveIt users take as starts and which are checked for
//! collision. Elements that do not bear on collision (groups, end effectors, passive joints)
//! are counted by name for `info`. An SRDF may itself be xacro.

use crate::{Error, Result};
use std::collections::BTreeMap;
use std::path::Path;

/// What an SRDF says about collisions.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Srdf {
    /// `<disable_collisions link1 link2>`, in file order.
    pub disabled: Vec<[String; 2]>,
    /// `<disable_default_collisions link>`: every pair with this link is off...
    pub default_disabled: Vec<String>,
    /// ...except these `<enable_collisions link1 link2>`.
    pub enabled: Vec<[String; 2]>,
    /// `<virtual_joint>` entries: name, type, child link.
    pub virtual_joints: Vec<[String; 3]>,
    /// Other elements, by tag, with how often they occur.
    pub ignored: BTreeMap<String, usize>,
    /// Entries naming links the robot lacks, skipped (as MoveIt skips them, with a
    /// warning): an SRDF for a whole robot read for part of it, each as its element shows.
    pub skipped: Vec<String>,
    /// `<group_state>` entries, in file order.
    pub states: Vec<NamedState>,
}

/// A `<group_state name group>`: joint values (radians or metres, as the URDF's) by name.
#[derive(Debug, Clone, PartialEq)]
pub struct NamedState {
    /// Its name (`home`).
    pub name: String,
    /// The group it is a state of.
    pub group: String,
    /// `(joint, value)` in file order.
    pub joints: Vec<(String, f64)>,
}

impl Srdf {
    /// Adds what `other` says.
    pub fn extend(&mut self, other: Srdf) {
        self.disabled.extend(other.disabled);
        self.default_disabled.extend(other.default_disabled);
        self.enabled.extend(other.enabled);
        self.virtual_joints.extend(other.virtual_joints);
        self.states.extend(other.states);
        for (k, n) in other.ignored {
            *self.ignored.entry(k).or_default() += n;
        }
        self.skipped.extend(other.skipped);
    }

    /// The same without the entries that name a link `known` does not know, each recorded
    /// in `skipped`. Skipping never disables a pair the file would not: a disable of an
    /// absent link disables nothing, and an enable of one enables no pair that exists.
    pub fn known_links_only(mut self, known: impl Fn(&str) -> bool) -> Srdf {
        let mut skipped = Vec::new();
        self.disabled.retain(|[a, b]| {
            let keep = known(a) && known(b);
            if !keep {
                skipped.push(format!("<disable_collisions link1=\"{a}\" link2=\"{b}\">"));
            }
            keep
        });
        self.default_disabled.retain(|a| {
            let keep = known(a);
            if !keep {
                skipped.push(format!("<disable_default_collisions link=\"{a}\">"));
            }
            keep
        });
        self.enabled.retain(|[a, b]| {
            let keep = known(a) && known(b);
            if !keep {
                skipped.push(format!("<enable_collisions link1=\"{a}\" link2=\"{b}\">"));
            }
            keep
        });
        self.virtual_joints.retain(|[name, _, child]| {
            let keep = known(child);
            if !keep {
                skipped.push(format!(
                    "<virtual_joint name=\"{name}\" child_link=\"{child}\">"
                ));
            }
            keep
        });
        self.skipped.extend(skipped);
        self
    }

    /// The same with `prefix` put before every link name (a robot composed with a prefix).
    pub fn prefixed(mut self, prefix: &str) -> Srdf {
        if prefix.is_empty() {
            return self;
        }
        let p = |s: &mut String| s.insert_str(0, prefix);
        self.disabled.iter_mut().flatten().for_each(p);
        self.default_disabled.iter_mut().for_each(p);
        self.enabled.iter_mut().flatten().for_each(p);
        for [_, _, child] in &mut self.virtual_joints {
            p(child);
        }
        for state in &mut self.states {
            state.joints.iter_mut().for_each(|(joint, _)| p(joint));
        }
        self
    }

    /// Whether the pair `a`–`b` is not checked.
    pub fn disables(&self, a: &str, b: &str) -> bool {
        let is = |[x, y]: &[String; 2]| (x == a && y == b) || (x == b && y == a);
        if self.disabled.iter().any(is) {
            return true;
        }
        let by_default = self.default_disabled.iter().any(|l| l == a || l == b);
        by_default && !self.enabled.iter().any(is)
    }
}

/// Parses SRDF text; `path` names it in errors.
pub fn parse(text: &str, path: &Path) -> Result<Srdf> {
    let bad = |message: String| Error::Srdf {
        path: path.into(),
        message,
    };
    ::xacro::check_xml_nesting(text).map_err(|e| bad(e.into()))?;
    let doc =
        roxmltree::Document::parse(text).map_err(|e| bad(format!("not well-formed XML: {e}")))?;
    let root = doc.root_element();
    if root.tag_name().name() != "robot" {
        return Err(bad(format!(
            "the root element is <{}>, an SRDF's is <robot>",
            root.tag_name().name()
        )));
    }
    let mut srdf = Srdf::default();
    for n in root.children().filter(|n| n.is_element()) {
        let tag = n.tag_name().name();
        let attr = |name: &str| {
            n.attribute(name).map(str::to_owned).ok_or_else(|| {
                bad(format!(
                    "line {}: <{tag}> without `{name}`",
                    doc.text_pos_at(n.range().start).row
                ))
            })
        };
        match tag {
            "disable_collisions" => srdf.disabled.push([attr("link1")?, attr("link2")?]),
            "enable_collisions" => srdf.enabled.push([attr("link1")?, attr("link2")?]),
            "disable_default_collisions" => srdf.default_disabled.push(attr("link")?),
            "virtual_joint" => {
                srdf.virtual_joints
                    .push([attr("name")?, attr("type")?, attr("child_link")?])
            }
            "group_state" => {
                let mut joints = Vec::new();
                for j in n.children().filter(|c| c.has_tag_name("joint")) {
                    let line = doc.text_pos_at(j.range().start).row;
                    let (Some(joint), Some(value)) = (j.attribute("name"), j.attribute("value"))
                    else {
                        return Err(bad(format!(
                            "line {line}: a <joint> of <group_state> without `name` or `value`"
                        )));
                    };
                    // A joint of several values (planar, floating) is no joint an axis
                    // drives: such a state is kept, that joint left out.
                    let values: Vec<&str> = value.split_whitespace().collect();
                    if values.len() != 1 {
                        continue;
                    }
                    let value: f64 = values[0].parse().ok().filter(|v: &f64| v.is_finite()).ok_or_else(
                        || bad(format!("line {line}: joint `{joint}` value `{value}` is not a finite number")),
                    )?;
                    joints.push((joint.to_string(), value));
                }
                srdf.states.push(NamedState {
                    name: attr("name")?,
                    group: attr("group")?,
                    joints,
                });
            }
            other => *srdf.ignored.entry(other.to_string()).or_default() += 1,
        }
    }
    Ok(srdf)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_disabled_links_and_their_exceptions() {
        let text = r#"<robot name="r">
            <group name="arm"><chain base_link="a" tip_link="c"/></group>
            <virtual_joint name="v" type="fixed" parent_frame="world" child_link="a"/>
            <disable_collisions link1="a" link2="b" reason="Adjacent"/>
            <disable_default_collisions link="c_sc"/>
            <enable_collisions link1="a" link2="c_sc"/>
        </robot>"#;
        let s = parse(text, Path::new("r.srdf")).unwrap();
        assert!(s.disables("b", "a"));
        assert!(s.disables("c_sc", "b"));
        assert!(!s.disables("c_sc", "a"), "enabled again");
        assert!(!s.disables("a", "d"));
        assert_eq!(s.ignored.get("group"), Some(&1));
        assert!(s.states.is_empty());
        let states = parse(
            r#"<robot name="r">
            <group_state name="home" group="arm">
                <joint name="j1" value="0.5"/><joint name="base" value="0 0 0"/>
            </group_state>
            </robot>"#,
            Path::new("r.srdf"),
        )
        .unwrap()
        .prefixed("left_");
        assert_eq!(
            states.states,
            vec![NamedState {
                name: "home".into(),
                group: "arm".into(),
                joints: vec![("left_j1".into(), 0.5)],
            }]
        );
        let e = parse(
            r#"<robot><group_state name="x" group="a"><joint name="j" value="nan"/></group_state></robot>"#,
            Path::new("r.srdf"),
        )
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("line 1") && e.contains("not a finite number"),
            "{e}"
        );
        assert_eq!(s.virtual_joints.len(), 1);
        let e = parse(
            "<robot><disable_default_collisions/></robot>",
            Path::new("r.srdf"),
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("line 1") && e.contains("without `link`"), "{e}");
    }
}
