//! The VTK series read back by an independent reader, Python's `meshio`: every `.vtu` the
//! `.pvd` lists loads, with one vertex per particle and the documented arrays.
//!
//! Uses `$FMPM_PYTHON` (scripts/test points it at a virtual environment with meshio), else
//! `python3`. Skips (with a message) when that interpreter cannot import meshio; install it with
//! `python3 -m pip install meshio`.

mod common;

use std::process::Command;

use common::{block_input, fmpm, ARCHIVE_STEPS, PARTICLES};

const SCRIPT: &str = r#"
import sys, os
import xml.etree.ElementTree as ET
import meshio
pvd, n = sys.argv[1], int(sys.argv[2])
folder = os.path.dirname(pvd)
times = []
for ds in ET.parse(pvd).getroot().iter("DataSet"):
    m = meshio.read(os.path.join(folder, ds.get("file")))
    assert m.points.shape == (n, 3), m.points.shape
    assert [c.type for c in m.cells] == ["vertex"], m.cells
    assert len(m.cells[0].data) == n
    want = {"velocity": 3, "displacement": 3, "stress": 9, "strain": 9,
            "material": 1, "mass": 1, "strain_energy": 1}
    for name, comps in want.items():
        a = m.point_data[name]
        assert a.shape[0] == n and (a.size // n) == comps, (name, a.shape)
    assert (m.points[:, 2] == 0).all(), "2D: z = 0"
    assert (m.point_data["material"] == 1).all()
    assert abs(m.point_data["velocity"][:, 0] - 1000.0).max() < 1e-6
    times.append(float(ds.get("timestep")))
assert times == sorted(times) and times[0] == 0.0, times
print("meshio read", len(times), "files")
"#;

fn meshio_available() -> bool {
    Command::new(python())
        .args(["-c", "import meshio"])
        .output()
        .map(|o| o.status.success())
        .unwrap_or(false)
}

#[test]
fn meshio_reads_every_archive_of_the_series() {
    if !meshio_available() {
        eprintln!(
            "SKIPPED meshio_reads_every_archive_of_the_series: python3 cannot import meshio \
             (install it with `python3 -m pip install meshio`)"
        );
        return;
    }
    let (dir, input) = block_input();
    fmpm().args(["run", "-q"]).arg(&input).assert().success();
    let pvd = dir.path().join("out/run.pvd");
    let out = Command::new(python())
        .args(["-c", SCRIPT])
        .arg(&pvd)
        .arg(PARTICLES.to_string())
        .output()
        .unwrap();
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "meshio check failed:\n{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(
        stdout.contains(&format!("meshio read {} files", ARCHIVE_STEPS.len())),
        "{stdout}"
    );
}

/// The Python interpreter: `$FMPM_PYTHON` (set by `scripts/test` to a virtual environment with
/// meshio), else `python3`.
fn python() -> String {
    std::env::var("FMPM_PYTHON").unwrap_or_else(|_| "python3".to_string())
}
