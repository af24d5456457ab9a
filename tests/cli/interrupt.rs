//! Interrupted commands: `kill -9` at random moments and a rerun that resumes from the
//! checkpoint to the same bytes; Ctrl-C (SIGINT) and SIGTERM removing temporaries; a reader
//! that closes the pipe early.

use crate::fixture::{cspace, run_ok, s, Fixture};
use rand::{RngExt, SeedableRng};
use std::path::Path;
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn leftovers(dir: &Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .unwrap()
        .flatten()
        .map(|e| e.file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp") || n.ends_with(".partial"))
        .collect()
}

#[test]
fn compute_killed_at_random_moments_resumes_to_the_same_bytes() {
    let f = Fixture::new();
    let task = f.double_turret();
    let whole = f.path("whole.npz");
    let clock = Instant::now();
    run_ok(&["compute", s(&task), "--out", s(&whole), "--quiet"]);
    let full = clock.elapsed();
    let out = f.path("resumed.npz");
    let checkpoint = f.path(".resumed.npz.checkpoint");
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(10);
    let mut kills = 0;
    let mut resumed_runs = 0;
    while kills < 20 {
        let at = full.mul_f64(rng.random_range(0.05..0.45));
        let mut child = cspace()
            .args(["compute", s(&task), "--out", s(&out), "--quiet"])
            .stdout(Stdio::piped())
            .spawn()
            .unwrap();
        std::thread::sleep(at);
        if child.try_wait().unwrap().is_some() {
            // Finished before the kill: the checkpoint had done most of the work.
            break;
        }
        child.kill().unwrap();
        child.wait().unwrap();
        kills += 1;
        assert!(!out.exists(), "a killed run must not leave an output");
        let saved = std::fs::read_dir(&checkpoint).map_or(0, |d| {
            d.flatten()
                .filter(|e| e.file_name().to_string_lossy().ends_with(".factor"))
                .count()
        });
        resumed_runs += usize::from(saved > 0);
    }
    let done = run_ok(&["compute", s(&task), "--out", s(&out)]);
    assert!(
        done.contains("resumed") || kills == 0,
        "the final run resumed nothing after {kills} kills: {done}"
    );
    eprintln!("{kills} kills over a compute of {full:?}, {resumed_runs} with factors saved");
    assert!(kills >= 8, "only {kills} runs were killed mid-way");
    assert!(
        resumed_runs >= 2,
        "only {resumed_runs} kills left factors to resume"
    );
    assert_eq!(
        std::fs::read(&whole).unwrap(),
        std::fs::read(&out).unwrap(),
        "the resumed C-space differs from the uninterrupted one"
    );
    assert!(
        !checkpoint.exists(),
        "the checkpoint is removed once the output is written"
    );
    assert!(
        leftovers(f.dir.path()).is_empty(),
        "{:?}",
        leftovers(f.dir.path())
    );
}

/// Sends `signal` to a compute of the example half-way and checks that it says so, exits
/// with 130 and leaves no temporary behind.
fn interrupted_by(signal: &str) {
    let f = Fixture::new();
    let task = f.double_turret();
    let out = f.path("dt.npz");
    let child = cspace()
        .args([
            "compute",
            s(&task),
            "--out",
            s(&out),
            "--method",
            "surface",
            "--quiet",
        ])
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    std::thread::sleep(Duration::from_millis(1500));
    let sent = Command::new("kill")
        .args([signal, &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let result = child.wait_with_output().unwrap();
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(130), "{signal}: {stderr}");
    assert!(stderr.contains("interrupted"), "{stderr}");
    assert!(!out.exists());
    assert!(
        leftovers(f.dir.path()).is_empty(),
        "{:?}",
        leftovers(f.dir.path())
    );
    let checkpoint = f.path(".dt.npz.checkpoint");
    assert!(
        leftovers(&checkpoint).is_empty(),
        "{:?}",
        leftovers(&checkpoint)
    );
}

#[test]
fn ctrl_c_and_sigterm_remove_temporaries_and_exit_130() {
    interrupted_by("-INT");
    interrupted_by("-TERM");
}

#[test]
fn a_reader_that_stops_early_ends_the_command_quietly() {
    let f = Fixture::new();
    let task = f.double_turret();
    let out = Command::new("sh")
        .arg("-c")
        .arg(format!(
            "\"{}\" info \"{}\" | head -c 10 > /dev/null",
            env!("CARGO_BIN_EXE_cspace"),
            s(&task)
        ))
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        !stderr.contains("panicked") && stderr.is_empty(),
        "{stderr}"
    );
    // The writer itself: stdout closed before it prints.
    let mut child = cspace()
        .args(["info", s(&task)])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    drop(child.stdout.take());
    let status = child.wait().unwrap();
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_ne!(status.code(), Some(101), "exit 101 is a panic");
}
