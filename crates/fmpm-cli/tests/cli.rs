//! `fmpm check`, `fmpm run` and `fmpm bench` on a tiny block input (see `common/mod.rs`).

mod common;

use common::{block_input, fmpm, pvd_files, Block, ARCHIVE_STEPS, GLOBAL_ROWS, PARTICLES};
use predicates::prelude::*;
use predicates::str::contains;

#[test]
fn check_prints_a_summary_and_exits_0() {
    let (dir, input) = block_input();
    fmpm()
        .arg("check")
        .arg(&input)
        .assert()
        .success()
        .stdout(contains("2D Plane Strain MPM Analysis"))
        .stdout(contains(format!("particles  {PARTICLES}")))
        .stdout(contains("dt         0.01 ms"))
        .stdout(contains("steps      31"));
    // check writes nothing.
    assert!(!dir.path().join("out").exists());
}

#[test]
fn output_into_a_closed_pipe_ends_the_process_without_a_panic() {
    let (_dir, input) = block_input();
    // A pipe whose reading end is closed before fmpm starts: its first print meets it.
    let (reader, writer) = std::io::pipe().unwrap();
    drop(reader);
    let out = std::process::Command::new(assert_cmd::cargo::cargo_bin("fmpm"))
        .arg("check")
        .arg(&input)
        .stdout(writer)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert_ne!(out.status.code(), Some(101), "{stderr}");
}

#[test]
fn run_writes_the_global_archive_vtk_series_and_log_beside_the_input() {
    let (dir, input) = block_input();
    fmpm()
        .args(["run", "--quiet"])
        .arg(&input)
        .assert()
        .success()
        .stderr(predicate::str::is_empty());
    let out = dir.path().join("out");

    let global = std::fs::read_to_string(out.join("run.global")).unwrap();
    let lines: Vec<&str> = global.lines().collect();
    assert_eq!(lines[0], "#setColor\tblack\tblue\tred");
    assert_eq!(
        lines[1],
        "#setName\t\"velx mat 1\"\t\"Kinetic Energy\"\t\"Strain Energy\""
    );
    assert_eq!(lines.len() - 2, GLOBAL_ROWS, "{global}");
    // KE = ½ ρ A t v² = ½ (1.5e-3 g/mm³)(40 mm²)(1 mm)(1000 mm/s)² = 3e4 nJ = 3e-5 J.
    assert!(
        lines[2].starts_with("0.01\t1.000000e+03\t3.000000e-05\t"),
        "{}",
        lines[2]
    );
    assert!(lines.last().unwrap().starts_with("0.31\t"), "{global}");

    let files = pvd_files(&out.join("run.pvd"));
    let want: Vec<String> = ARCHIVE_STEPS
        .iter()
        .map(|s| format!("run.{s}.vtu"))
        .collect();
    assert_eq!(files, want);
    for f in &files {
        let vtu = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(
            vtu.contains(&format!("NumberOfPoints=\"{PARTICLES}\"")),
            "{f}"
        );
    }

    let log = std::fs::read_to_string(out.join("run.log.txt")).unwrap();
    for want in [
        "10 x 4 mm elastic block moving at constant velocity",
        "Material 1: Block",
        "Expected steps:   31",
        "Ended:            finished",
        "Steps:            31",
        "Update Strains Last",
    ] {
        assert!(log.contains(want), "log lacks {want:?}:\n{log}");
    }
}

#[test]
fn output_dir_holds_every_file() {
    let (dir, input) = block_input();
    let target = dir.path().join("results");
    fmpm()
        .args(["run", "-q", "--threads", "1", "--output"])
        .arg(&target)
        .arg(&input)
        .assert()
        .success();
    for f in [
        "run.global",
        "run.pvd",
        "run.log.txt",
        "run.0.vtu",
        "run.31.vtu",
    ] {
        assert!(target.join("out").join(f).is_file(), "{f}");
    }
    assert!(!dir.path().join("out").exists());
}

#[test]
fn run_reports_banner_progress_and_timers_on_stderr() {
    let (_dir, input) = block_input();
    fmpm()
        .args(["run", "-j", "2"])
        .arg(&input)
        .assert()
        .success()
        .stdout(predicate::str::is_empty())
        .stderr(contains("analysis   2D Plane Strain MPM Analysis"))
        .stderr(contains("method     USAVG (+2nd extrap) / uGIMP"))
        .stderr(contains(format!("particles  {PARTICLES}")))
        .stderr(contains("threads    2"))
        .stderr(contains("steps      31 expected"))
        // Not a terminal: plain progress lines about every 10%.
        .stderr(contains("step 3/31"))
        .stderr(contains("Update Particles"))
        .stderr(contains("particle-updates/s on 2 threads"));
}

#[test]
fn a_malformed_file_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("broken.xml");
    std::fs::write(
        &input,
        "<?xml version='1.0'?>\n<JANFEAInput version='3'>\n  <Header>\n",
    )
    .unwrap();
    for cmd in ["check", "run"] {
        fmpm()
            .arg(cmd)
            .arg(&input)
            .assert()
            .code(2)
            .stderr(contains("Error: "))
            .stderr(contains(input.display().to_string()));
    }
    assert!(!dir.path().join("out").exists());
}

#[test]
fn a_missing_file_exits_2_naming_the_file() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("nowhere.xml");
    fmpm()
        .arg("run")
        .arg(&input)
        .assert()
        .code(2)
        .stderr(contains("Error: "))
        .stderr(contains("nowhere.xml"));
}

#[test]
fn a_model_without_particles_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let text = Block::default().xml().replace(
        r#"<Rect xmin="0" xmax="10" ymin="0" ymax="4"/>"#,
        r#"<Rect xmin="100" xmax="110" ymin="0" ymax="4"/>"#,
    );
    let input = dir.path().join("empty.xml");
    std::fs::write(&input, text).unwrap();
    fmpm()
        .arg("check")
        .arg(&input)
        .assert()
        .code(2)
        .stderr(contains("Error: "))
        .stderr(contains("empty.xml"));
}

#[test]
fn bad_arguments_exit_2() {
    fmpm()
        .args(["run", "--threads", "0", "x.xml"])
        .assert()
        .code(2);
    fmpm().arg("frobnicate").assert().code(2);
}

#[test]
fn a_failed_run_exits_1_and_keeps_readable_archives() {
    // At 1e5 mm/s the block reaches the grid's border cells within a few steps; more than 1%
    // of the particles leaving stops the run.
    let dir = tempfile::tempdir().unwrap();
    let block = Block {
        vx: 1e5,
        xmax: 12.0,
        ..Block::default()
    };
    let input = block.write(dir.path(), "leaves.xml");
    fmpm()
        .args(["run", "-q"])
        .arg(&input)
        .assert()
        .code(1)
        .stderr(contains("Error: "))
        .stderr(contains("left the grid"));
    let out = dir.path().join("out");
    let global = std::fs::read_to_string(out.join("run.global")).unwrap();
    assert!(global.starts_with("#setColor\tblack\tblue\tred\n#setName\t"));
    assert!(global.ends_with('\n'), "the last row is complete");
    let files = pvd_files(&out.join("run.pvd"));
    assert_eq!(files[0], "run.0.vtu");
    for f in &files {
        let vtu = std::fs::read_to_string(out.join(f)).unwrap();
        assert!(vtu.trim_end().ends_with("</VTKFile>"), "{f} is complete");
    }
    let log = std::fs::read_to_string(out.join("run.log.txt")).unwrap();
    assert!(log.contains("Ended:            ERROR: "), "{log}");
}

/// The "µs per step" of each (method, threads) block of `fmpm bench`'s output.
fn bench_steps(stdout: &str) -> std::collections::HashMap<(String, usize), f64> {
    let mut steps = std::collections::HashMap::new();
    let mut current = None;
    for line in stdout.lines() {
        if let Some(rest) = line.strip_prefix("== ") {
            let (_, tail) = rest.rsplit_once(" with ").unwrap();
            let (method, tail) = tail.split_once(", ").unwrap();
            let threads = tail.split_once(' ').unwrap().0.parse().unwrap();
            current = Some((method.to_string(), threads));
        } else if let Some(head) = line.strip_suffix(" µs per step") {
            let value = head.rsplit_once(", ").unwrap().1.parse().unwrap();
            steps.insert(current.clone().unwrap(), value);
        }
    }
    steps
}

/// The number before the first 'x' after `label` in the part of `stdout` that follows
/// `section`.
fn ratio_after(stdout: &str, section: &str, label: &str) -> f64 {
    let missing = |what: &str| format!("no '{what}' in\n{stdout}");
    let tail = &stdout[stdout
        .find(section)
        .unwrap_or_else(|| panic!("{}", missing(section)))..];
    let at = tail
        .find(label)
        .unwrap_or_else(|| panic!("{}", missing(label)));
    let rest = tail[at + label.len()..].trim_start();
    rest[..rest.find('x').unwrap()].trim().parse().unwrap()
}

/// Runs `fmpm bench` with `options` and methods FLIP and FMPM(2) on one and two threads on the
/// block input; checks that stdout holds every one of `expected` and that no archive was
/// written, and returns stdout.
fn bench_both_methods_and_thread_counts(options: &[&str], expected: &[&str]) -> String {
    let (dir, input) = block_input();
    let methods = ["-m", "flip", "-m", "fmpm:2", "-j", "1", "-j", "2"];
    let out = fmpm()
        .arg("bench")
        .args(options)
        .args(methods)
        .arg(&input)
        .assert()
        .success();
    let stdout = String::from_utf8(out.get_output().stdout.clone()).unwrap();
    for expected in expected {
        assert!(stdout.contains(expected), "no '{expected}' in\n{stdout}");
    }
    // Benchmarks write no archives.
    assert!(!dir.path().join("out").exists());
    stdout
}

#[test]
fn bench_compares_methods_and_thread_counts_from_the_same_rounds() {
    let expected = [
        "Update Strains Last",
        "particle-updates/s",
        "bytes per particle",
        "cost per step relative to FLIP, 1 thread(s):",
        "cost per step relative to FLIP, 2 thread(s):",
        "% of a FLIP step per order above 1",
        "speed-up over 1 thread(s), same rounds:",
        "peak resident memory of the process",
    ];
    let stdout = bench_both_methods_and_thread_counts(&["-s", "3", "-r", "2"], &expected);
    // Every method ran on every thread count, and the ratios are those of the step times shown.
    let steps = bench_steps(&stdout);
    assert_eq!(steps.len(), 4, "{stdout}");
    let step = |m: &str, j: usize| steps[&(m.to_string(), j)];
    let fmpm_cost = ratio_after(&stdout, "relative to FLIP, 1 thread(s):", "fmpm:2");
    assert!(
        (fmpm_cost - step("fmpm:2", 1) / step("flip", 1)).abs() < 0.01 * fmpm_cost,
        "{stdout}"
    );
    let speed_up = ratio_after(&stdout, "speed-up over 1", "flip       2 threads:");
    assert!(
        (speed_up - step("flip", 1) / step("flip", 2)).abs() < 0.01 * speed_up,
        "{stdout}"
    );
}

#[test]
fn bench_interleaved_steps_every_run_in_turn_and_pairs_their_steps() {
    let expected = [
        "stepped in turn alongside the others",
        "the median of the step-by-step ratios, their quartiles in brackets",
        "cost per step relative to FLIP, 2 thread(s):",
        "speed-up over 1 thread(s), same rounds:",
    ];
    let stdout = bench_both_methods_and_thread_counts(&["-i", "-s", "4"], &expected);
    // Four runs, each timed over the three steps after its first.
    assert_eq!(bench_steps(&stdout).len(), 4, "{stdout}");
    assert_eq!(
        stdout.matches("3 steps after the first").count(),
        4,
        "{stdout}"
    );
    // Each ratio lies within its quartiles.
    for line in stdout.lines().filter(|l| l.contains("x [")) {
        let number = |s: &str| s.trim().parse::<f64>().unwrap();
        let (head, tail) = line.split_once("x [").unwrap();
        let value = number(head.rsplit(' ').next().unwrap());
        let (low, rest) = tail.split_once(", ").unwrap();
        let high = rest.split_once(']').unwrap().0;
        assert!(number(low) <= value && value <= number(high), "{line}");
    }
}

#[test]
fn bench_interleaved_needs_two_steps_and_no_repeat() {
    let (_dir, input) = block_input();
    for (options, message) in [
        (["-i", "-s", "1"], "--steps of at least 2"),
        (["-i", "-r", "2"], "--repeat"),
    ] {
        fmpm()
            .arg("bench")
            .args(options)
            .arg(&input)
            .assert()
            .code(2)
            .stderr(contains(message));
    }
}

#[test]
fn bench_names_a_bad_method() {
    let (_dir, input) = block_input();
    fmpm()
        .args(["bench", "-s", "1", "-m", "fmpm:two"])
        .arg(&input)
        .assert()
        .code(2)
        .stderr(contains("--method fmpm:two"));
}
