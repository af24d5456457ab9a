//! Zarr stores: one process, shards run as separate processes in any order, a shard killed
//! with SIGKILL and run again — the same bytes as the `.npz` path, file for file.

use crate::fixture::{cspace, run_err, run_ok, s, Fixture};
use std::collections::BTreeMap;
use std::path::Path;

/// The example at traverses of 6° and elevations of 5° (60 x 15 x 60 x 15 cells).
fn example(f: &Fixture) -> String {
    let task = f.double_turret_at(6, 5);
    s(&task).to_string()
}

/// Every file of a store, by its path inside it, with its bytes.
fn files(dir: &Path) -> BTreeMap<String, Vec<u8>> {
    let mut out = BTreeMap::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for entry in std::fs::read_dir(&d).unwrap() {
            let path = entry.unwrap().path();
            if path.is_dir() {
                stack.push(path);
            } else {
                let name = path.strip_prefix(dir).unwrap().display().to_string();
                out.insert(name, std::fs::read(&path).unwrap());
            }
        }
    }
    out
}

/// Fails, naming the first file that differs, unless the two stores hold the same files
/// with the same bytes.
fn assert_same_files(a: &Path, b: &Path) {
    let (fa, fb) = (files(a), files(b));
    let (ka, kb): (Vec<&String>, Vec<&String>) = (fa.keys().collect(), fb.keys().collect());
    assert_eq!(
        ka,
        kb,
        "{} and {} hold different files",
        a.display(),
        b.display()
    );
    if let Some(k) = ka.iter().find(|k| fa[**k] != fb[**k]) {
        panic!("{k} differs between {} and {}", a.display(), b.display());
    }
}

/// `cspace plan` of the example's query on the C-space `c`, with `extra` flags.
fn plan(task: &str, c: &Path, extra: &[&str]) -> String {
    let mut args = vec![
        "plan",
        task,
        "--cspace",
        s(c),
        "--start",
        "42,-10,162,15",
        "--goal",
        "264,0,12,-10",
    ];
    args.extend(extra);
    run_ok(&args)
}

fn occupancy(path: &Path) -> Vec<u8> {
    cspace::store::read(path).unwrap().occupancy().to_vec()
}

#[test]
fn a_store_holds_the_npz_c_space_and_shards_in_any_order_write_the_same_bytes() {
    let f = Fixture::new();
    let task = example(&f);
    let npz = f.path("dt.npz");
    run_ok(&["compute", &task, "--out", s(&npz), "--quiet"]);
    let one = f.path("one.zarr");
    let said = run_ok(&["compute", &task, "--out", s(&one), "--quiet"]);
    assert!(said.contains("wrote"), "{said}");
    let expected = cspace::store::read(&npz).unwrap();
    let stored = cspace::store::read(&one).unwrap();
    assert_eq!(stored.occupancy(), expected.occupancy());
    assert_eq!(stored.factors(), expected.factors());
    assert_eq!(stored.meta().occupied_cells, expected.meta().occupied_cells);
    // Three shards as separate processes, in shuffled order, then --finish.
    let sharded = f.path("sharded.zarr");
    for k in [2, 0, 1] {
        let said = run_ok(&[
            "compute",
            &task,
            "--out",
            s(&sharded),
            "--shard",
            &format!("{k}/3"),
            "--quiet",
        ]);
        assert!(said.contains(&format!("shard {k}/3")), "{said}");
    }
    run_ok(&[
        "compute",
        &task,
        "--out",
        s(&sharded),
        "--finish",
        "--quiet",
    ]);
    assert_same_files(&sharded, &one);
    // A rerun of a finished store does nothing and changes nothing.
    let said = run_ok(&["compute", &task, "--out", s(&one), "--quiet"]);
    assert!(said.contains("ran 0 of"), "{said}");
    assert_same_files(&sharded, &one);
    // The commands that read a C-space read the store as they read the .npz.
    let info = run_ok(&["info", s(&one)]);
    assert_eq!(info, run_ok(&["info", s(&npz)]).replace(s(&npz), s(&one)));
    let q = ["--config", "42,-10,162,15", "--blocking"];
    assert_eq!(
        run_ok(&[&["query", s(&one)][..], &q[..]].concat()),
        run_ok(&[&["query", s(&npz)][..], &q[..]].concat())
    );
    assert_eq!(plan(&task, &one, &[]), plan(&task, &npz, &[]));
    // A blocked start names the same pairs, read from the store's factors at that cell.
    let blocked = |c: &Path| {
        run_err(&[
            "plan",
            &task,
            "--cspace",
            s(c),
            "--start",
            "0,-10,0,-10",
            "--goal",
            "264,0,12,-10",
        ])
    };
    let (from_store, from_npz) = (blocked(&one), blocked(&npz));
    assert!(from_store.contains("in collision ("), "{from_store}");
    assert_eq!(from_store.replace(s(&one), s(&npz)), from_npz);
    let (from_store, from_npz) = (f.path("store.npy"), f.path("npz.npy"));
    run_ok(&["export", s(&one), "--npy", s(&from_store)]);
    run_ok(&["export", s(&npz), "--npy", s(&from_npz)]);
    assert_eq!(
        std::fs::read(&from_store).unwrap(),
        std::fs::read(&from_npz).unwrap()
    );
    let reused = f.path("reused.npz");
    let said = run_ok(&[
        "compute",
        &task,
        "--out",
        s(&reused),
        "--reuse",
        s(&one),
        "--quiet",
    ]);
    assert!(said.contains("reused") || said.contains("took"), "{said}");
    assert_eq!(occupancy(&reused), expected.occupancy());
    let compared = run_ok(&["compare", s(&one), s(&npz)]);
    assert!(
        compared.contains("\n0 of 810000 cells differ"),
        "{compared}"
    );
}

/// The factors (`a--b`, sorted) of the C-space with factors at `path` whose pairs miss one
/// of the first two axes.
fn not_spanning_the_cut(path: &Path) -> Vec<String> {
    let mut names: Vec<String> = cspace::store::read(path)
        .unwrap()
        .meta()
        .factors
        .iter()
        .filter(|f| !(f.axes.contains(&0) && f.axes.contains(&1)))
        .map(|f| format!("{}--{}", f.a, f.b))
        .collect();
    names.sort();
    names
}

/// With the occupancy alone wanted, chunks cutting the first two axes: the pairs spanning
/// them are decided in the occupancy units and store no factor, turret 2's pairs (axes 3
/// and 4) are factor units. One process, shards run twice, and the `.npz` agree.
/// Long because the shard orders it compares share one task and one reference store.
#[test]
fn an_occupancy_only_store_holds_the_npz_occupancy_and_shards_write_the_same_bytes() {
    let f = Fixture::new();
    let task = example(&f);
    let npz = f.path("alone.npz");
    run_ok(&[
        "compute",
        &task,
        "--out",
        s(&npz),
        "--occupancy-only",
        "--quiet",
    ]);
    let with_factors = f.path("dt.npz");
    run_ok(&["compute", &task, "--out", s(&with_factors), "--quiet"]);
    let compute = |store: &Path, extra: &[&str]| {
        let mut args = vec![
            "compute",
            task.as_str(),
            "--out",
            s(store),
            "--occupancy-only",
            "--chunks",
            "1,5,60,15",
            "--quiet",
        ];
        args.extend(extra);
        run_ok(&args)
    };
    let one = f.path("one.zarr");
    let said = compute(&one, &[]);
    assert!(said.contains("wrote"), "{said}");
    let stored = cspace::store::read(&one).unwrap();
    let decided = stored.meta().pairs.len() - not_spanning_the_cut(&with_factors).len();
    assert!(
        said.contains(&format!(
            "occupancy only: {decided} of {} pairs are decided in the occupancy units; the {} \
             others miss an axis that the chunks [1, 5, 60, 15] cut",
            stored.meta().pairs.len(),
            stored.meta().pairs.len() - decided
        )),
        "{said}"
    );
    assert_eq!(stored.occupancy(), occupancy(&npz));
    assert_eq!(stored.occupancy(), occupancy(&with_factors));
    assert!(stored.factors().is_empty() && stored.meta().factors.is_empty());
    let mut factor_arrays: Vec<String> = std::fs::read_dir(one.join("factor"))
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|name| name != "zarr.json")
        .collect();
    factor_arrays.sort();
    assert!(
        !factor_arrays.is_empty() && factor_arrays.len() < stored.meta().pairs.len(),
        "{factor_arrays:?}"
    );
    assert_eq!(factor_arrays, not_spanning_the_cut(&with_factors));
    // Shards in shuffled order: the factor units, then run again, the occupancy units.
    let sharded = f.path("sharded.zarr");
    for k in [1, 0] {
        let said = compute(&sharded, &["--shard", &format!("{k}/2")]);
        assert!(
            said.contains(&format!("shard {k}/2 of the factor units")),
            "{said}"
        );
        if k == 0 {
            assert!(said.contains("the same shards run again"), "{said}");
        }
    }
    for k in [0, 1] {
        let said = compute(&sharded, &["--shard", &format!("{k}/2")]);
        assert!(
            said.contains(&format!("shard {k}/2 of the occupancy units")),
            "{said}"
        );
        assert!(said.contains("ran 90 of its 90 units"), "{said}");
    }
    let said = compute(&sharded, &["--finish"]);
    assert!(said.contains("ran 0 of its 180 units"), "{said}");
    assert_same_files(&sharded, &one);
    let info = run_ok(&["info", s(&one)]);
    assert!(info.contains("computed with --occupancy-only"), "{info}");
    assert_eq!(
        plan(&task, &one, &[]),
        plan(&task, &npz, &[]).replace(s(&npz), s(&one))
    );
    let q = ["--config", "0,-10,0,-10", "--blocking", "--task", &task];
    assert_eq!(
        run_ok(&[&["query", s(&one)][..], &q[..]].concat()),
        run_ok(&[&["query", s(&with_factors)][..], &q[..]].concat())
    );
    // A store is one computation: with and without the occupancy alone are two.
    let err = run_err(&["compute", &task, "--out", s(&one), "--chunks", "1,5,60,15"]);
    assert!(
        err.contains("another computation") && err.contains("occupancy-only true"),
        "{err}"
    );
    let factored = f.path("factored.zarr");
    run_ok(&[
        "compute",
        &task,
        "--out",
        s(&factored),
        "--shard",
        "0/2",
        "--quiet",
    ]);
    let err = run_err(&[
        "compute",
        &task,
        "--out",
        s(&factored),
        "--occupancy-only",
        "--quiet",
    ]);
    assert!(err.contains("occupancy-only false"), "{err}");
}

#[test]
fn a_shard_killed_mid_run_resumes_to_the_same_bytes() {
    let f = Fixture::new();
    let task = example(&f);
    let whole = f.path("whole.zarr");
    let chunks = "1,5,60,15";
    run_ok(&[
        "compute",
        &task,
        "--out",
        s(&whole),
        "--chunks",
        chunks,
        "--quiet",
    ]);
    let killed = f.path("killed.zarr");
    run_ok(&[
        "compute",
        &task,
        "--out",
        s(&killed),
        "--chunks",
        chunks,
        "--shard",
        "0/1",
        "--quiet",
    ]);
    let markers = killed.join(".cspace").join("done");
    let factor_markers = std::fs::read_dir(&markers).unwrap().count();
    let mut child = cspace()
        .args(["compute", &task, "--out", s(&killed), "--finish", "--quiet"])
        .spawn()
        .unwrap();
    // Kill it once it has written some of the 180 occupancy chunks.
    let clock = std::time::Instant::now();
    while std::fs::read_dir(&markers).unwrap().count() < factor_markers + 3 {
        assert!(clock.elapsed().as_secs() < 60, "no occupancy unit finished");
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    // SAFETY: kill(2) on a child this test owns.
    unsafe { libc_kill(child.id() as i32, 9) };
    child.wait().unwrap();
    let at_kill = std::fs::read_dir(&markers).unwrap().count();
    assert!(
        at_kill < factor_markers + 180,
        "the run finished before it was killed; the test proves nothing"
    );
    let unfinished = run_err(&["info", s(&killed)]);
    assert!(unfinished.contains("not finished"), "{unfinished}");
    let said = run_ok(&["compute", &task, "--out", s(&killed), "--finish", "--quiet"]);
    assert!(said.contains("were done already"), "{said}");
    assert_same_files(&killed, &whole);
    assert_eq!(occupancy(&killed), occupancy(&whole));
}

extern "C" {
    #[link_name = "kill"]
    fn libc_kill(pid: i32, signal: i32) -> i32;
}

#[test]
fn bad_store_input_is_refused() {
    let f = Fixture::new();
    let task = example(&f);
    let store = f.path("s.zarr");
    run_ok(&[
        "compute",
        &task,
        "--out",
        s(&store),
        "--shard",
        "0/2",
        "--quiet",
    ]);
    let other = f.wider_task(std::path::Path::new(&task));
    let npz = f.path("dt.npz");
    for (args, says) in [
        (vec!["--shard", "2/2"], "--shard"),
        (vec!["--shard", "1"], "--shard"),
        (vec!["--chunks", "1,2"], "chunk"),
        (vec!["--chunks", "1,2,0,4"], "chunk"),
        (vec!["--engine", "reference"], "fast engine"),
        (vec!["--finish"], "factor units are not done"),
        (vec!["--checkpoint", "cp"], "--checkpoint"),
    ] {
        let mut full = vec!["compute", task.as_str(), "--out", s(&store), "--quiet"];
        full.extend(args.iter().copied());
        let err = run_err(&full);
        assert!(err.contains(says), "{args:?}: {err}");
    }
    let err = run_err(&["compute", s(&other), "--out", s(&store), "--quiet"]);
    assert!(err.contains("another computation"), "{err}");
    let err = run_err(&[
        "compute",
        &task,
        "--out",
        s(&store),
        "--method",
        "surface",
        "--quiet",
    ]);
    assert!(err.contains("another computation"), "{err}");
    let err = run_err(&["compute", &task, "--out", s(&npz), "--shard", "0/2"]);
    assert!(err.contains("Zarr store"), "{err}");
    let err = run_err(&["info", s(&store)]);
    assert!(err.contains("not finished"), "{err}");
    let err = run_err(&["info", s(&f.path("missing.zarr"))]);
    assert!(err.contains("missing.zarr"), "{err}");
    // A damaged chunk is found when the store is read, not trusted.
    run_ok(&["compute", &task, "--out", s(&store), "--quiet"]);
    let chunk = files(&store)
        .keys()
        .find(|k| k.starts_with("occupancy/c"))
        .cloned()
        .unwrap();
    let whole = std::fs::read(store.join(&chunk)).unwrap();
    std::fs::write(store.join(&chunk), b"not zstd").unwrap();
    let err = run_err(&["info", s(&store)]);
    assert!(err.contains("s.zarr"), "{err}");
    std::fs::write(store.join(&chunk), whole).unwrap();
    run_ok(&["info", s(&store)]);
    // Metadata the `.npz` reader refuses is refused in a store too: a zero step.
    let root = store.join("zarr.json");
    let mut doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&root).unwrap()).unwrap();
    doc["attributes"]["cspace_meta"]["axes"][0]["step"] = serde_json::json!(0.0);
    std::fs::write(&root, serde_json::to_vec(&doc).unwrap()).unwrap();
    for command in [
        vec!["info", s(&store)],
        vec!["export", s(&store), "--npy", "x.npy"],
    ] {
        let err = run_err(&command);
        assert!(
            err.contains("cspace_meta") && err.contains("step 0 is not positive"),
            "{command:?}: {err}"
        );
    }
}

/// A store edited between its runs is refused, not computed into a wrong C-space: a factor
/// chunk re-encoded (its count kept) before the occupancy units read it, and a plan whose
/// chunks were edited (the units would have written 7,638 occupied cells for 12,621).
#[test]
fn a_store_edited_between_its_units_is_refused() {
    let f = Fixture::new();
    let task = example(&f);
    let store = f.path("s.zarr");
    let store_arg = s(&store).to_string();
    let compute = |extra: &[&'static str]| -> Vec<String> {
        let mut args = vec![
            "compute".to_string(),
            task.clone(),
            "--out".into(),
            store_arg.clone(),
            "--quiet".into(),
        ];
        args.extend(extra.iter().map(|a| a.to_string()));
        args
    };
    run_ok(&refs(&compute(&["--shard", "0/1"])));
    let factors: Vec<String> = std::fs::read_dir(store.join("factor"))
        .unwrap()
        .filter_map(|e| {
            let e = e.unwrap();
            e.file_type()
                .unwrap()
                .is_dir()
                .then(|| e.file_name().into_string().unwrap())
        })
        .collect();
    let rolled = factors
        .iter()
        .map(|name| roll_chunk(&store, &format!("/factor/{name}"), &[0, 0]))
        .find(|&changed| changed > 0);
    assert!(
        rolled.is_some(),
        "some factor's first slab holds occupied cells"
    );
    let err = run_err(&refs(&compute(&["--finish"])));
    assert!(err.contains("content hash differs"), "{err}");
    assert!(
        !store.join(".cspace/done/or-0.json").exists(),
        "no occupancy unit ran on the altered factor"
    );
    std::fs::remove_dir_all(&store).unwrap();
    run_ok(&refs(&compute(&["--shard", "0/1"])));
    let plan = store.join(".cspace").join("plan.json");
    let mut doc: serde_json::Value =
        serde_json::from_slice(&std::fs::read(&plan).unwrap()).unwrap();
    for chunks in [
        serde_json::json!([1, 1, 60, 15]),
        serde_json::json!([0, 1, 1, 1]),
        serde_json::json!([1]),
    ] {
        doc["chunks"] = chunks.clone();
        std::fs::write(&plan, serde_json::to_vec(&doc).unwrap()).unwrap();
        let err = run_err(&refs(&compute(&[])));
        assert!(err.contains("the plan was edited"), "{chunks}: {err}");
    }
}

fn refs(args: &[String]) -> Vec<&str> {
    args.iter().map(String::as_str).collect()
}

/// The example computed into a store of 180 small chunks (1 x 5 x 60 x 15 cells), and as
/// a `.npz`.
fn small_chunks(f: &Fixture) -> (String, std::path::PathBuf, std::path::PathBuf) {
    let task = example(f);
    let npz = f.path("dt.npz");
    run_ok(&["compute", &task, "--out", s(&npz), "--quiet"]);
    let store = f.path("small.zarr");
    run_ok(&[
        "compute",
        &task,
        "--out",
        s(&store),
        "--chunks",
        "1,5,60,15",
        "--quiet",
    ]);
    (task, npz, store)
}

#[test]
fn a_store_read_a_few_chunks_at_a_time_answers_as_the_npz() {
    let f = Fixture::new();
    let (task, npz, store) = small_chunks(&f);
    // Caches of 3 chunks and of 1 (4,500 cells, 568 bytes as bits) for a search that
    // crosses many of them.
    let from_npz = plan(&task, &npz, &[]);
    assert!(from_npz.contains("found:"), "{from_npz}");
    assert_eq!(plan(&task, &store, &["--chunk-cache", "0.002"]), from_npz);
    assert_eq!(plan(&task, &store, &["--chunk-cache", "0.0001"]), from_npz);
    for (kind, axes, at) in [("slice", "1,3", "2=0,4=5"), ("volume", "1,2,3", "4=5")] {
        let picture = |c: &Path, name: &str| {
            let out = f.path(name);
            run_ok(&[
                "render",
                kind,
                s(c),
                "--axes",
                axes,
                "--at",
                at,
                "--out",
                s(&out),
            ]);
            std::fs::read(out).unwrap()
        };
        assert!(
            picture(&store, &format!("{kind}-store.png"))
                == picture(&npz, &format!("{kind}-npz.png")),
            "render {kind} of the store differs from the .npz's"
        );
    }
    let info = run_ok(&["info", s(&store)]);
    assert_eq!(info, run_ok(&["info", s(&npz)]).replace(s(&npz), s(&store)));
    let other = f.path("other.zarr");
    run_ok(&["compute", &task, "--out", s(&other), "--quiet"]);
    let compared = run_ok(&["compare", s(&store), s(&other)]);
    assert!(
        compared.contains("\n0 of 810000 cells differ"),
        "{compared}"
    );
    let compared = run_ok(&["compare", s(&npz), s(&store)]);
    assert!(
        compared.contains("\n0 of 810000 cells differ"),
        "{compared}"
    );
    let (a, b) = (f.path("store.npy"), f.path("npz.npy"));
    run_ok(&["export", s(&store), "--npy", s(&a)]);
    run_ok(&["export", s(&npz), "--npy", s(&b)]);
    assert!(std::fs::read(&a).unwrap() == std::fs::read(&b).unwrap());
    let page = |c: &Path, name: &str| {
        let out = f.path(name);
        run_ok(&[
            "view",
            &task,
            "--cspace",
            s(c),
            "--export",
            s(&out),
            "--sections",
            "1,3:2,4",
        ]);
        std::fs::read(out).unwrap()
    };
    assert!(
        page(&store, "store.html") == page(&npz, "npz.html"),
        "the viewer's page of the store differs from the .npz's"
    );
}

/// The occupancy chunk file of the store's occupancy unit `or-<chunk>` (chunk grid 60 x 3).
fn chunk_file(store: &Path, chunk: usize) -> std::path::PathBuf {
    store
        .join("occupancy")
        .join("c")
        .join((chunk / 3).to_string())
        .join((chunk % 3).to_string())
        .join("0")
        .join("0")
}

/// The chunk indices of occupancy chunk `chunk` of a [`small_chunks`] store.
fn chunk_indices(chunk: usize) -> Vec<u64> {
    vec![(chunk / 3) as u64, (chunk % 3) as u64, 0, 0]
}

/// Re-encodes chunk `indices` of `array` in `store` rolled by one cell (the count of
/// occupied cells kept, the cells moved), as a forger or a faulty copy would; returns the
/// number of cells that changed.
fn roll_chunk(store: &Path, array: &str, indices: &[u64]) -> usize {
    let storage = std::sync::Arc::new(zarrs::filesystem::FilesystemStore::new(store).unwrap());
    let array = zarrs::array::Array::open(storage, array).unwrap();
    let mut cells: Vec<u8> = array.retrieve_chunk(indices).unwrap();
    let before = cells.clone();
    cells.rotate_right(1);
    let changed = cells.iter().zip(&before).filter(|(a, b)| a != b).count();
    array.store_chunk(indices, cells).unwrap();
    changed
}

/// The first occupancy unit whose chunk holds occupied cells.
fn occupied_chunk(store: &Path) -> usize {
    (0..180)
        .find(|k| {
            let marker = store
                .join(".cspace")
                .join("done")
                .join(format!("or-{k}.json"));
            let done: serde_json::Value =
                serde_json::from_slice(&std::fs::read(marker).unwrap()).unwrap();
            done["occupied_cells"].as_u64().unwrap() > 0
        })
        .expect("the example has occupied cells")
}

#[test]
fn an_altered_store_is_refused_wherever_it_is_read() {
    let f = Fixture::new();
    let (task, npz, store) = small_chunks(&f);
    let chunk = occupied_chunk(&store);
    // A config in that chunk: traverse 1 at index chunk / 3, elevation 1 at 5 * (chunk % 3).
    let axes = cspace::store::read(&npz).unwrap().meta().axes.clone();
    let config = format!(
        "{},{},0,-10",
        axes[0].value(chunk / 3),
        axes[1].value(5 * (chunk % 3))
    );
    for bad in ["--chunk-cache=0", "--chunk-cache=-1", "--chunk-cache=nan"] {
        let err = run_err(&[
            "plan",
            &task,
            "--cspace",
            s(&store),
            "--start",
            "42,-10,162,15",
            "--goal",
            "264,0,12,-10",
            bad,
        ]);
        assert!(err.contains("--chunk-cache"), "{bad}: {err}");
    }
    // A chunk file gone reads as Zarr's fill value, all free: its unit's record refuses it.
    let file = chunk_file(&store, chunk);
    let kept = std::fs::read(&file).unwrap();
    std::fs::remove_file(&file).unwrap();
    let readers: Vec<Vec<String>> = vec![
        vec!["info".into(), s(&store).into()],
        vec![
            "query".into(),
            s(&store).into(),
            "--config".into(),
            config.clone(),
        ],
        vec![
            "export".into(),
            s(&store).into(),
            "--npy".into(),
            s(&f.path("o.npy")).into(),
        ],
        vec!["compare".into(), s(&npz).into(), s(&store).into()],
        vec![
            "plan".into(),
            task.clone(),
            "--cspace".into(),
            s(&store).into(),
            "--start".into(),
            config.clone(),
            "--goal".into(),
            "264,0,12,-10".into(),
        ],
    ];
    for args in &readers {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let err = run_err(&args);
        assert!(err.contains("was altered"), "{args:?}: {err}");
    }
    std::fs::write(&file, &kept).unwrap();
    run_ok(&["info", s(&store)]);
    // The chunk re-encoded rolled by one cell holds as many occupied cells, others: its
    // unit's content hash refuses it (the counts alone let every reader but info take it).
    let rolled = roll_chunk(&store, "/occupancy", &chunk_indices(chunk));
    assert!(rolled > 0, "the roll moves occupied cells");
    for args in &readers {
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        let err = run_err(&args);
        assert!(err.contains("content hash differs"), "{args:?}: {err}");
    }
    std::fs::write(&file, &kept).unwrap();
    run_ok(&["info", s(&store)]);
    // A store copied without its unit records cannot have its chunks checked.
    let bare = f.path("bare.zarr");
    run_ok(&["compute", &task, "--out", s(&bare), "--quiet"]);
    std::fs::remove_dir_all(bare.join(".cspace")).unwrap();
    let err = run_err(&["info", s(&bare)]);
    assert!(err.contains("no unit records"), "{err}");
}
