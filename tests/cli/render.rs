//! Pictures: sizes, cells landing on the pixels of their colour, determinism, text drawn with
//! the bundled font, and the commands' errors.

use crate::fixture::{run_err, run_ok, s, Fixture};
use cspace::cspace::CSpace;
use cspace::render::{render_slice, Section, SliceOptions, SliceStyle, UNKNOWN};

/// The double turret with a 10-degree step in its task file, and its C-space (with factors).
fn coarse_turret(f: &Fixture) -> (std::path::PathBuf, std::path::PathBuf) {
    let task = f.double_turret();
    let text = std::fs::read_to_string(&task).unwrap();
    std::fs::write(&task, text.replace("step = 2", "step = 10")).unwrap();
    let npz = f.path("dt10.npz");
    run_ok(&["compute", s(&task), "--out", s(&npz), "--quiet"]);
    (task, npz)
}

fn rgb(path: &std::path::Path) -> image::RgbImage {
    image::open(path).unwrap().to_rgb8()
}

#[test]
fn slice_cells_land_on_pixels_of_their_pairs_colour() {
    let f = Fixture::new();
    let (_, npz) = coarse_turret(&f);
    let cspace = CSpace::read_npz(&npz).unwrap();
    // Traverse 2 = 160, elevation 2 = 20: cells 16 and 3 on the 10-degree grid.
    let section = Section::new(&cspace, &[0, 1], &[0, 0, 16, 3]);
    assert!(section.labels.iter().any(|&l| l != 0 && l != UNKNOWN));
    assert!(section.labels.contains(&0));
    for style in [SliceStyle::Circular, SliceStyle::Rectangular] {
        let out = f.path("slice.png");
        let placement = render_slice(
            cspace.meta(),
            &section,
            style,
            &SliceOptions::default(),
            &out,
        )
        .unwrap();
        let image = rgb(&out);
        let layout =
            cspace::render::slice_layout(cspace.meta(), &section, style, &SliceOptions::default());
        assert_eq!(image.dimensions(), layout.size);
        let colour_of = |name: &str| {
            layout
                .colours
                .iter()
                .find(|(n, _)| n == name)
                .unwrap_or_else(|| panic!("{name} is not in the legend"))
                .1
        };
        let (mut occupied, mut free) = (0, 0);
        for i in 0..section.shape[0] {
            for j in 0..section.shape[1] {
                let (t, e) = (i as f64 * 10.0, -10.0 + j as f64 * 10.0);
                // Spokes every 30 degrees and rings at 0, 20, 40, 60 are drawn over cells.
                if style == SliceStyle::Circular && (t % 30.0 == 0.0 || e % 20.0 == 0.0) {
                    continue;
                }
                let (x, y) = placement.pixel(t, e);
                let p = image.get_pixel(x as u32, y as u32).0;
                let label = section.label(&[i, j]);
                if label == 0 {
                    assert_eq!(
                        p,
                        [255, 255, 255],
                        "{style:?}: free cell ({t}, {e}) at ({x}, {y})"
                    );
                    free += 1;
                } else {
                    let c = colour_of(section.name(label));
                    assert_eq!(
                        p,
                        [c.0, c.1, c.2],
                        "{style:?}: cell ({t}, {e}) at ({x}, {y})"
                    );
                    occupied += 1;
                }
            }
        }
        assert!(
            occupied > 5 && free > 5,
            "{style:?}: {occupied} occupied, {free} free"
        );
        // The title is drawn with the bundled font: dark pixels in its band.
        let dark = (0..600)
            .flat_map(|x| (0..40).map(move |y| (x, y)))
            .filter(|&(x, y)| image.get_pixel(x, y).0.iter().all(|&v| v < 100))
            .count();
        assert!(
            dark > 200,
            "{style:?}: {dark} dark pixels in the title band"
        );
    }
}

/// Long because it renders every kind of picture once and checks each, sharing one C-space.
#[test]
fn pictures_are_deterministic_and_the_commands_make_them() {
    let f = Fixture::new();
    let (task, npz) = coarse_turret(&f);
    let path = f.path("path.csv");
    let profile = f.path("profile.csv");
    run_ok(&[
        "plan",
        s(&task),
        "--cspace",
        s(&npz),
        "--start",
        "40,-10,160,20",
        "--goal",
        "260,0,10,-10",
        "--out",
        s(&path),
        "--profile",
        s(&profile),
    ]);
    let twice = |args: &[&str], out: &std::path::Path| -> Vec<u8> {
        let mut full: Vec<&str> = args.to_vec();
        full.extend(["--out", s(out)]);
        run_ok(&full);
        let first = std::fs::read(out).unwrap();
        run_ok(&full);
        let second = std::fs::read(out).unwrap();
        assert_eq!(first, second, "{args:?}: the same picture twice");
        first
    };
    let slice = f.path("slice.png");
    twice(
        &[
            "render",
            "slice",
            s(&npz),
            "--axes",
            "1,2",
            "--at",
            "3=160,4=20",
            "--path",
            s(&path),
        ],
        &slice,
    );
    let svg = twice(
        &[
            "render",
            "slice",
            s(&npz),
            "--axes",
            "3,4",
            "--at",
            "1=260,2=0",
        ],
        &f.path("slice.svg"),
    );
    assert!(String::from_utf8(svg).unwrap().contains("<svg"));
    let sheet = f.path("sheet.png");
    twice(
        &[
            "render",
            "volume",
            s(&npz),
            "--axes",
            "1,2,3",
            "--grid",
            "4=-10,0,10,20",
        ],
        &sheet,
    );
    let image = rgb(&sheet);
    // Two by two tiles, and the legend beside them as wide as its labels.
    let (w, h) = image.dimensions();
    assert!(
        w > 2 * 720 + 60 && w < 2 * 720 + 400 && h == 2 * 620,
        "{w}x{h}"
    );
    let coloured = image
        .pixels()
        .filter(|p| {
            let [r, g, b] = p.0;
            r.max(g).max(b) - r.min(g).min(b) > 40
        })
        .count();
    assert!(coloured > 20_000, "{coloured} coloured voxel pixels");
    let scene = f.path("scene.png");
    twice(
        &["render", "scene", s(&task), "--config", "40,-10,160,16"],
        &scene,
    );
    let (w, h) = rgb(&scene).dimensions();
    assert!(
        w > 2 * 640 + 100 && w < 2 * 640 + 400 && h == 2 * 520,
        "{w}x{h}"
    );
    let said = run_ok(&[
        "render",
        "scene",
        s(&task),
        "--config",
        "40,-10,160,16",
        "--out",
        s(&scene),
    ]);
    assert!(said.contains("closest pair g1-o4"), "{said}");
    let meshes = twice(
        &[
            "render",
            "scene",
            s(&task),
            "--config",
            "40,-10,160,16",
            "--meshes",
        ],
        &f.path("meshes.png"),
    );
    assert_ne!(
        meshes,
        std::fs::read(&scene).unwrap(),
        "surfaces, not points"
    );
    twice(
        &[
            "render",
            "clearance",
            s(&task),
            s(&path),
            "--resolution",
            "2",
        ],
        &f.path("clearance.png"),
    );
    twice(&["render", "profile", s(&profile)], &f.path("profile.png"));
}

#[test]
fn render_errors_name_what_is_wrong() {
    let f = Fixture::new();
    let (_, npz) = coarse_turret(&f);
    let out = f.path("x.png");
    let err = run_err(&[
        "render",
        "slice",
        s(&npz),
        "--axes",
        "1,2",
        "--at",
        "3=160",
        "--out",
        s(&out),
    ]);
    assert!(err.contains("4=elevation2"), "{err}");
    let err = run_err(&[
        "render",
        "slice",
        s(&npz),
        "--axes",
        "1,2",
        "--at",
        "3=165,4=20",
        "--out",
        s(&out),
    ]);
    assert!(err.contains("not on the grid"), "{err}");
    let err = run_err(&[
        "render",
        "slice",
        s(&npz),
        "--axes",
        "1,1",
        "--at",
        "3=160,4=20",
        "--out",
        s(&out),
    ]);
    assert!(err.contains("different axes"), "{err}");
    let err = run_err(&[
        "render",
        "volume",
        s(&npz),
        "--axes",
        "1,2,3",
        "--at",
        "4=20",
        "--out",
        s(&f.path("v.svg")),
    ]);
    assert!(err.contains(".png"), "{err}");
    let err = run_err(&[
        "render",
        "slice",
        s(&npz),
        "--axes",
        "1,2",
        "--at",
        "3=160,4=20",
        "--out",
        s(&f.path("x.jpg")),
    ]);
    assert!(err.contains(".png or .svg"), "{err}");
    assert!(!out.exists());
}

/// A C-space without factors is drawn with its pairs when given its task: the same picture
/// as the file with factors; without the task, its occupied cells have no pair.
#[test]
fn a_file_without_factors_is_drawn_with_its_pairs_from_the_task() {
    let f = Fixture::new();
    let (task, npz) = coarse_turret(&f);
    let alone = f.path("alone.npz");
    run_ok(&[
        "compute",
        s(&task),
        "--out",
        s(&alone),
        "--occupancy-only",
        "--quiet",
    ]);
    let draw = |file: &std::path::Path, what: &str, extra: &[&str]| {
        let (axes, at, name) = match what {
            "slice" => ("1,3", "2=0,4=20", "s.svg"),
            _ => ("1,2,3", "4=20", "v.png"),
        };
        let out = f.path(&format!(
            "{}-{name}",
            file.file_stem().unwrap().to_str().unwrap()
        ));
        let args = [
            "render",
            what,
            s(file),
            "--axes",
            axes,
            "--at",
            at,
            "--out",
            s(&out),
        ];
        run_ok(&[&args[..], extra].concat());
        let bytes = std::fs::read(&out).unwrap();
        std::fs::remove_file(&out).unwrap();
        bytes
    };
    for what in ["slice", "volume"] {
        let with_factors = draw(&npz, what, &[]);
        assert_eq!(
            draw(&alone, what, &["--task", s(&task)]),
            with_factors,
            "{what}"
        );
        assert_ne!(draw(&alone, what, &[]), with_factors, "{what}");
    }
    let other = f.wider_task(&task);
    let out = f.path("o.svg");
    let err = run_err(&[
        "render",
        "slice",
        s(&alone),
        "--axes",
        "1,3",
        "--at",
        "2=0,4=20",
        "--out",
        s(&out),
        "--task",
        s(&other),
    ]);
    assert!(err.contains("computed for another task"), "{err}");
    assert!(!out.exists());
}

/// The whole case study at full density: about two minutes on 2 cores, so it runs with
/// `cargo test -- --ignored` rather than in every test run.
#[test]
#[ignore = "two minutes: the full case study (cargo test -- --ignored)"]
fn reproduce_writes_the_report_with_every_figure() {
    let f = Fixture::new();
    let out = f.path("report");
    run_ok(&["reproduce", "--out", s(&out), "--spacings", "5,2"]);
    let readme = std::fs::read_to_string(out.join("README.md")).unwrap();
    for needle in [
        "Table II",
        "179 h",
        "298.5 min",
        "2414.5 min",
        "identical 3-D C-spaces",
        "plain, 2-D + 2-D | 180 steps",
        "certified, n-D A* | 75 steps",
        "`cspace reproduce` took",
    ] {
        assert!(readme.contains(needle), "{needle} missing:\n{readme}");
    }
    for figure in [
        "fig04_point_clouds_at_start.png",
        "fig15_scene_at_start.png",
        "fig16_volumes.png",
        "fig17_volumes.png",
        "fig18_first_pair.png",
        "fig19_second_pair.png",
        "fig20_profiles.png",
        "fig21_clearance.png",
    ] {
        assert!(readme.contains(figure), "{figure} not in the report");
        let image = rgb(&out.join("figures").join(figure));
        assert!(image.width() >= 1000 && image.height() >= 600, "{figure}");
    }
}

/// A robot of many bodies with long names (a humanoid's count): its slice's legend grows to
/// hold every label, no text leaves the picture, and no two pairs share a colour.
#[test]
fn a_many_bodied_robot_s_slice_keeps_its_labels_inside_and_its_colours_apart() {
    let f = Fixture::new();
    let mut links = String::new();
    let mut joints = String::new();
    for (arm, side, x) in [("j1", "left", 0.35), ("j2", "right", -0.35)] {
        links.push_str(&format!(
            "<link name=\"{side}_upper_arm_link\"><collision><origin xyz=\"0.2 0 0\"/>\
             <geometry><box size=\"0.4 0.04 0.04\"/></geometry></collision></link>\n"
        ));
        joints.push_str(&format!(
            "<joint name=\"{arm}\" type=\"revolute\"><parent link=\"torso\"/>\
             <child link=\"{side}_upper_arm_link\"/><origin xyz=\"{x} 0 0\"/><axis xyz=\"0 0 1\"/>\
             <limit lower=\"-3.1416\" upper=\"3.1416\" effort=\"1\" velocity=\"1\"/></joint>\n"
        ));
        for k in 0..30 {
            let name = format!("{side}_gripper_finger_segment_link_{k}");
            links.push_str(&format!(
                "<link name=\"{name}\"><collision><geometry><sphere radius=\"0.02\"/></geometry>\
                 </collision></link>\n"
            ));
            joints.push_str(&format!(
                "<joint name=\"fix_{name}\" type=\"fixed\"><parent link=\"{side}_upper_arm_link\"/>\
                 <child link=\"{name}\"/><origin xyz=\"{} 0.05 0\"/></joint>\n",
                0.05 + 0.012 * k as f64
            ));
        }
    }
    f.write(
        "many/robot.urdf",
        &format!("<robot name=\"many\"><link name=\"torso\"/>\n{links}{joints}</robot>\n"),
    );
    let task = f.write(
        "many/task.toml",
        "robot = \"robot.urdf\"\nsafe_distance = 0.01\npoint_spacing = 0.01\n\
         [[axis]]\njoint = \"j1\"\nstart = -180\nend = 175\nstep = 5\n\
         [[axis]]\njoint = \"j2\"\nstart = -180\nend = 175\nstep = 5\n",
    );
    let npz = f.path("many.npz");
    run_ok(&["compute", s(&task), "--out", s(&npz), "--quiet"]);
    let cspace = CSpace::read_npz(&npz).unwrap();
    let section = Section::new(&cspace, &[0, 1], &[0, 0]);
    let layout = cspace::render::slice_layout(
        cspace.meta(),
        &section,
        SliceStyle::Auto,
        &SliceOptions::default(),
    );
    assert!(layout.colours.len() > 20, "{} pairs", layout.colours.len());
    for (k, (name, colour)) in layout.colours.iter().enumerate() {
        assert!(
            !layout.colours[..k].iter().any(|(_, c)| c == colour),
            "{name} shares its colour"
        );
    }
    let (w, h) = layout.size;
    for (text, [x0, y0, x1, y1]) in &layout.texts {
        assert!(
            *x0 >= 0 && *y0 >= 0 && *x1 <= w as i32 && *y1 <= h as i32,
            "{text} at {x0},{y0}..{x1},{y1} leaves the {w}x{h} picture"
        );
    }
    assert!(
        layout
            .texts
            .iter()
            .any(|(t, _)| t.starts_with("left_gripper_finger_segment_link_")
                && t.contains("--right_gripper_finger_segment_link_")),
        "long names are shown whole when they fit: {:?}",
        layout.texts
    );
    // The picture drawn is that size.
    let png = f.path("many.png");
    run_ok(&[
        "render",
        "slice",
        s(&npz),
        "--axes",
        "1,2",
        "--out",
        s(&png),
    ]);
    let bytes = std::fs::read(&png).unwrap();
    let (pw, ph) = (
        u32::from_be_bytes(bytes[16..20].try_into().unwrap()),
        u32::from_be_bytes(bytes[20..24].try_into().unwrap()),
    );
    assert_eq!((pw, ph), layout.size);
}
