//! `fmpm plot` on small global archives written here.

use std::path::{Path, PathBuf};

use predicates::str::contains;

fn fmpm() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("fmpm").expect("the fmpm binary is built")
}

/// A global archive in NairnMPM's format: a decaying, oscillating kinetic energy and the strain
/// energy that makes up the rest; `phase` shifts the oscillation between files.
fn write_global(dir: &Path, name: &str, phase: f64) -> PathBuf {
    let mut text = String::from(
        "#setColor\tblack\tblue\tred\n\
         #setName\t\"velx mat 1\"\t\"Kinetic Energy\"\t\"Strain Energy\"\n",
    );
    for i in 0..200 {
        let t = 0.05 * (i + 1) as f64;
        let ke = 6.7e-3 * (0.5 + 0.5 * (1.3 * t + phase).cos()) * (-0.05 * t).exp();
        let se = 6.7e-3 - ke;
        let v = 2500.0 * (1.3 * t + phase).cos();
        text.push_str(&format!("{t}\t{v:e}\t{ke:e}\t{se:e}\n"));
    }
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// Width and height from a PNG's IHDR chunk (bytes 16..24, big-endian).
fn png_size(bytes: &[u8]) -> (u32, u32) {
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let word = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    (word(16), word(20))
}

#[test]
fn plot_writes_a_png_of_the_requested_size_with_lines_and_text() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_global(dir.path(), "flip.global", 0.0);
    let b = write_global(dir.path(), "fmpm4.global", 0.7);
    let out = dir.path().join("plots/energy.png");
    fmpm()
        .arg("plot")
        .arg(&a)
        .arg(&b)
        .args(["--column", "Kinetic Energy", "--column", "Strain Energy"])
        .args([
            "--label",
            "FLIP",
            "--title",
            "Energies",
            "--x-label",
            "time (ms)",
        ])
        .args(["--width", "900", "--height", "700", "-o"])
        .arg(&out)
        .assert()
        .success();
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(png_size(&bytes), (900, 700));
    // A blank white 900 x 700 PNG compresses to about 3 kB; axes, labels and six lines add
    // tens of kB.
    assert!(bytes.len() > 20_000, "{} bytes: blank?", bytes.len());
}

#[test]
fn plot_defaults_to_1200_by_800_and_one_panel() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_global(dir.path(), "run.global", 0.0);
    let out = dir.path().join("ke.png");
    fmpm()
        .arg("plot")
        .arg(&a)
        .args(["-c", "velx mat 1", "-o"])
        .arg(&out)
        .assert()
        .success();
    let bytes = std::fs::read(&out).unwrap();
    assert_eq!(png_size(&bytes), (1200, 800));
    assert!(bytes.len() > 15_000, "{} bytes: blank?", bytes.len());
}

#[test]
fn plot_of_a_missing_column_exits_2_naming_it_and_the_columns_there() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_global(dir.path(), "a.global", 0.0);
    let out = dir.path().join("x.png");
    fmpm()
        .arg("plot")
        .arg(&a)
        .args(["--column", "Kinetic Energy", "--column", "sxx", "-o"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(contains("has no column \"sxx\""))
        .stderr(contains(
            "its columns are: \"velx mat 1\", \"Kinetic Energy\", \"Strain Energy\"",
        ));
    assert!(!out.exists());
}

#[test]
fn plot_of_a_missing_or_empty_file_exits_2() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("x.png");
    let missing = dir.path().join("nothing.global");
    fmpm()
        .arg("plot")
        .arg(&missing)
        .args(["-c", "Kinetic Energy", "-o"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(contains("cannot read"))
        .stderr(contains("nothing.global"));

    let empty = dir.path().join("empty.global");
    std::fs::write(&empty, "").unwrap();
    fmpm()
        .arg("plot")
        .arg(&empty)
        .args(["-c", "Kinetic Energy", "-o"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(contains("empty.global"))
        .stderr(contains("the file is empty"));

    let header_only = dir.path().join("header.global");
    std::fs::write(
        &header_only,
        "#setColor\tblack\n#setName\t\"Kinetic Energy\"\n",
    )
    .unwrap();
    fmpm()
        .arg("plot")
        .arg(&header_only)
        .args(["-c", "Kinetic Energy", "-o"])
        .arg(&out)
        .assert()
        .code(2)
        .stderr(contains("no data rows"));
    assert!(!out.exists());
}

#[test]
fn plot_rejects_extra_labels_and_non_png_output() {
    let dir = tempfile::tempdir().unwrap();
    let a = write_global(dir.path(), "a.global", 0.0);
    fmpm()
        .arg("plot")
        .arg(&a)
        .args(["-c", "Kinetic Energy", "-l", "one", "-l", "two", "-o"])
        .arg(dir.path().join("x.png"))
        .assert()
        .code(2)
        .stderr(contains("2 --label values for 1 file"));
    fmpm()
        .arg("plot")
        .arg(&a)
        .args([
            "-c",
            "Kinetic Energy",
            "--y-label",
            "a",
            "--y-label",
            "b",
            "-o",
        ])
        .arg(dir.path().join("x.png"))
        .assert()
        .code(2)
        .stderr(contains("2 --y-label values for 1 column"));
    fmpm()
        .arg("plot")
        .arg(&a)
        .args(["-c", "Kinetic Energy", "-o"])
        .arg(dir.path().join("x.jpg"))
        .assert()
        .code(2)
        .stderr(contains("must be a .png file"));
}
