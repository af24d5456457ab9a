//! Property: in a random valid scene, any one number of the task or the URDF replaced by NaN,
//! an infinity or a huge value gives an error, never a scene.

use crate::fixture::Fixture;
use cspace::scene::{LoadOptions, Scene};
use proptest::prelude::*;

/// A valid task and URDF: an arm of two links (a box and a cylinder tipped by a sphere)
/// over a fixed wall, one revolute axis, a continuous joint held in `[joints]`, a mimic.
fn scene_text(p: &Params) -> (String, String) {
    let task = format!(
        "robot = \"robot.urdf\"\nsafe_distance = 0.05\npoint_spacing = 0.05\n\
         [[axis]]\njoint = \"j1\"\nstart = -90\nend = 90\nstep = {}\n\
         [joints]\nj2 = {}\n",
        p.step, p.j2
    );
    let urdf = format!(
        r#"<robot name="arm">
  <link name="base"><collision><geometry><box size="{b} {b} 0.1"/></geometry></collision></link>
  <link name="arm"><collision><origin xyz="{reach} 0 0" rpy="0 0 {yaw}"/><geometry><cylinder radius="{r}" length="0.5"/></geometry></collision></link>
  <link name="tip"><collision><geometry><sphere radius="{r}"/></geometry></collision></link>
  <link name="wall"><collision><origin xyz="0.5 0.5 0"/><geometry><box size="0.1 0.5 0.5"/></geometry></collision></link>
  <link name="slider"/>
  <joint name="j1" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 0 1"/><limit lower="-3.14" upper="3.14" effort="10" velocity="2"/></joint>
  <joint name="j2" type="continuous"><parent link="arm"/><child link="tip"/><origin xyz="0.6 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/></joint>
  <joint name="fix" type="fixed"><parent link="base"/><child link="wall"/><origin xyz="0 0 0.2" rpy="0 0 0"/></joint>
  <joint name="m" type="prismatic"><parent link="tip"/><child link="slider"/><mimic joint="j2" multiplier="0.01" offset="0.1"/><limit lower="-1" upper="1" effort="1" velocity="1"/></joint>
</robot>
"#,
        b = p.base,
        reach = p.reach,
        yaw = p.yaw,
        r = p.radius,
    );
    (task, urdf)
}

#[derive(Debug, Clone)]
struct Params {
    step: f64,
    j2: f64,
    base: f64,
    reach: f64,
    yaw: f64,
    radius: f64,
}

fn params() -> impl Strategy<Value = Params> {
    (
        prop::sample::select(vec![10.0, 15.0, 30.0, 45.0]),
        -170.0..170.0f64,
        0.1..0.4f64,
        0.2..0.4f64,
        -3.0..3.0f64,
        0.03..0.1f64,
    )
        .prop_map(|(step, j2, base, reach, yaw, radius)| Params {
            step,
            j2: j2.round(),
            base: (base * 100.0).round() / 100.0,
            reach: (reach * 100.0).round() / 100.0,
            yaw: (yaw * 10.0).round() / 10.0,
            radius: (radius * 100.0).round() / 100.0,
        })
}

/// The byte ranges of the numbers in `text` (not the digits inside names such as `j1`).
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let bytes = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < bytes.len() {
        let starts = bytes[i].is_ascii_digit()
            || (bytes[i] == b'-' && bytes.get(i + 1).is_some_and(u8::is_ascii_digit));
        let inside_name = i > 0
            && (bytes[i - 1].is_ascii_alphanumeric()
                || bytes[i - 1] == b'_'
                || bytes[i - 1] == b'.');
        if starts && !inside_name {
            let mut j = i + 1;
            while j < bytes.len()
                && (bytes[j].is_ascii_digit() || matches!(bytes[j], b'.' | b'e' | b'-'))
            {
                j += 1;
            }
            out.push((i, j));
            i = j;
        } else {
            i += 1;
        }
    }
    out
}

const BAD: [&str; 5] = ["nan", "inf", "-inf", "1e300", "-1e300"];

proptest! {
    #![proptest_config(ProptestConfig {
        cases: 64,
        rng_seed: proptest::test_runner::RngSeed::Fixed(11),
        failure_persistence: None,
        ..ProptestConfig::default()
    })]

    #[test]
    fn any_number_made_non_finite_or_huge_is_refused(
        p in params(),
        which in any::<prop::sample::Index>(),
        bad in prop::sample::select(BAD.to_vec()),
        in_task in any::<bool>(),
    ) {
        let f = Fixture::new();
        let (task, urdf) = scene_text(&p);
        let load = |task: &str, urdf: &str| {
            f.write("robot.urdf", urdf);
            let path = f.write("task.toml", task);
            Scene::load(&path, &LoadOptions::default())
        };
        prop_assert!(load(&task, &urdf).is_ok(), "the unperturbed scene must load: {:?}", load(&task, &urdf).err());
        let text = if in_task { &task } else { &urdf };
        let spots = numbers(text);
        let (a, b) = spots[which.index(spots.len())];
        let perturbed = format!("{}{bad}{}", &text[..a], &text[b..]);
        let result = if in_task { load(&perturbed, &urdf) } else { load(&task, &perturbed) };
        prop_assert!(
            result.is_err(),
            "`{}` -> `{bad}` was accepted",
            &text[a..b]
        );
    }
}

#[test]
fn the_number_finder_sees_every_number_and_no_name() {
    let spots = numbers("joint = \"j1\"\nstart = -90\nxyz=\"0.5 1e-3 0\" name_2");
    let found: Vec<&str> = spots
        .iter()
        .map(|&(a, b)| &"joint = \"j1\"\nstart = -90\nxyz=\"0.5 1e-3 0\" name_2"[a..b])
        .collect();
    assert_eq!(found, ["-90", "0.5", "1e-3", "0"]);
}
