//! Conformance to NairnMPM 19: the reference cases in `shared/nairn-reference/` and the measure
//! the issues use (`shared/tools/compare_global.py`).
//!
//! The measure: columns are matched by their `#setName` names and rows by time (the candidate
//! is interpolated linearly onto the reference times). A column's deviation is
//! max |candidate − reference| / max |reference| over the run; it passes when
//! max |Δ| ≤ rtol · max |reference| + atol, so columns that are zero up to round-off pass when
//! both stay near zero.

use std::fmt;
use std::path::{Path, PathBuf};

/// The reference-case folder: `$FMPM_NAIRN_REFERENCE`, else `<repo>/../shared/nairn-reference`.
pub fn reference_dir() -> Option<PathBuf> {
    if let Ok(dir) = std::env::var("FMPM_NAIRN_REFERENCE") {
        let dir = PathBuf::from(dir);
        return dir.is_dir().then_some(dir);
    }
    let repo = Path::new(env!("CARGO_MANIFEST_DIR")).join("../..");
    let dir = repo.join("../shared/nairn-reference");
    dir.is_dir().then_some(dir)
}

/// A parsed global archive.
#[derive(Debug, Clone, PartialEq)]
pub struct GlobalTable {
    /// Column names from `#setName`, without the time column.
    pub names: Vec<String>,
    /// Rows: time, then one value per column.
    pub rows: Vec<Vec<f64>>,
}

impl GlobalTable {
    /// Parses the tab-separated NairnMPM global-archive format.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut names = None;
        let mut rows = Vec::new();
        for (n, line) in text.lines().enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            if let Some(rest) = line.strip_prefix("#setName") {
                names = Some(
                    rest.split('\t')
                        .skip(1)
                        .map(|s| s.trim().trim_matches('"').to_string())
                        .collect(),
                );
                continue;
            }
            if line.starts_with('#') {
                continue;
            }
            let row = line
                .split('\t')
                .filter(|s| !s.trim().is_empty())
                .map(|s| s.trim().parse::<f64>())
                .collect::<Result<Vec<_>, _>>()
                .map_err(|e| format!("line {}: {e}", n + 1))?;
            rows.push(row);
        }
        Ok(GlobalTable {
            names: names.ok_or("no #setName line")?,
            rows,
        })
    }
}

/// The comparison of one column.
#[derive(Debug, Clone, PartialEq)]
pub struct ColumnResult {
    /// Column name.
    pub name: String,
    /// max |Δ| / max |reference| (infinite when the column is missing).
    pub relative: f64,
    /// max |Δ|.
    pub absolute: f64,
    /// True when within tolerance.
    pub passed: bool,
    /// True when the reference column is zero up to round-off.
    pub round_off_zero: bool,
}

/// The comparison of two global archives.
#[derive(Debug, Clone, PartialEq)]
pub struct Comparison {
    /// One result per reference column.
    pub columns: Vec<ColumnResult>,
}

impl Comparison {
    /// True when every column passed.
    pub fn passed(&self) -> bool {
        self.columns.iter().all(|c| c.passed)
    }

    /// The worst relative deviation among columns that are not round-off zero.
    pub fn worst(&self) -> f64 {
        self.columns
            .iter()
            .filter(|c| !c.round_off_zero)
            .map(|c| c.relative)
            .fold(0.0, f64::max)
    }
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        for c in &self.columns {
            writeln!(
                f,
                "{}: max rel dev {:.3e} (max abs dev {:.3e}{}){}",
                c.name,
                c.relative,
                c.absolute,
                if c.round_off_zero {
                    ", round-off-zero column"
                } else {
                    ""
                },
                if c.passed { "" } else { "  FAIL" }
            )?;
        }
        write!(f, "worst={:.3e}", self.worst())
    }
}

fn interpolate(ts: &[f64], ys: &[f64], t: f64) -> Option<f64> {
    let i = ts.partition_point(|&x| x < t);
    if i < ts.len() && (ts[i] - t).abs() <= 1e-9 * t.abs().max(1.0) {
        return Some(ys[i]);
    }
    if i == 0 || i >= ts.len() {
        return None;
    }
    let (t0, t1) = (ts[i - 1], ts[i]);
    Some(ys[i - 1] + (ys[i] - ys[i - 1]) * (t - t0) / (t1 - t0))
}

/// Compares `candidate` with `reference` (the `compare_global.py` measure).
pub fn compare(
    reference: &GlobalTable,
    candidate: &GlobalTable,
    rtol: f64,
    atol: f64,
) -> Comparison {
    let times: Vec<f64> = candidate.rows.iter().map(|r| r[0]).collect();
    let mut columns = Vec::new();
    for (ri, name) in reference.names.iter().enumerate() {
        let Some(ci) = candidate.names.iter().position(|n| n == name) else {
            columns.push(ColumnResult {
                name: name.clone(),
                relative: f64::INFINITY,
                absolute: f64::INFINITY,
                passed: false,
                round_off_zero: false,
            });
            continue;
        };
        let scale = reference
            .rows
            .iter()
            .map(|r| r[ri + 1].abs())
            .fold(0.0, f64::max);
        let scale = if scale == 0.0 { 1.0 } else { scale };
        let ys: Vec<f64> = candidate
            .rows
            .iter()
            .map(|r| r.get(ci + 1).copied().unwrap_or(f64::NAN))
            .collect();
        let (mut absolute, mut missing) = (0.0f64, 0usize);
        for r in &reference.rows {
            match interpolate(&times, &ys, r[0]) {
                None => missing += 1,
                Some(v) => {
                    let d = (v - r[ri + 1]).abs();
                    absolute = absolute.max(if d.is_nan() { f64::INFINITY } else { d });
                }
            }
        }
        let mut relative = absolute / scale;
        if missing > reference.rows.len() / 10 {
            relative = f64::INFINITY;
            absolute = f64::INFINITY;
        }
        columns.push(ColumnResult {
            name: name.clone(),
            relative,
            absolute,
            passed: absolute <= rtol * scale + atol,
            round_off_zero: scale <= atol,
        });
    }
    Comparison { columns }
}

/// A particle CSV archive (`particles_initial.csv`): header names and rows.
#[derive(Debug, Clone, PartialEq)]
pub struct ParticleTable {
    /// Column names.
    pub names: Vec<String>,
    /// One row per particle.
    pub rows: Vec<Vec<f64>>,
}

impl ParticleTable {
    /// Parses a comma-separated particle table with one header row.
    pub fn parse(text: &str) -> Result<Self, String> {
        let mut lines = text.lines();
        let names = lines
            .next()
            .ok_or("empty file")?
            .split(',')
            .map(|s| s.trim().to_string())
            .collect();
        let rows = lines
            .filter(|l| !l.trim().is_empty())
            .map(|l| {
                l.split(',')
                    .map(|s| s.trim().parse::<f64>())
                    .collect::<Result<Vec<_>, _>>()
            })
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| e.to_string())?;
        Ok(ParticleTable { names, rows })
    }

    /// The values of a named column.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let k = self.names.iter().position(|n| n == name)?;
        Some(self.rows.iter().map(|r| r[k]).collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const REF: &str =
        "#setColor\tblack\tblue\n#setName\t\"a\"\t\"b\"\n1\t1.0\t0\n2\t2.0\t1e-12\n3\t4.0\t0\n";

    #[test]
    fn identical_archives_have_zero_deviation() {
        let t = GlobalTable::parse(REF).unwrap();
        let c = compare(&t, &t, 1e-3, 1e-9);
        assert!(c.passed());
        assert_eq!(c.worst(), 0.0);
    }

    #[test]
    fn deviations_are_relative_to_the_column_maximum_and_interpolated_in_time() {
        let r = GlobalTable::parse(REF).unwrap();
        // Candidate sampled at other times along a = 1, 2, 4 (piecewise linear), b off by 2e-9.
        let cand = "#setName\t\"b\"\t\"a\"\n1\t0\t1.0\n1.5\t0\t1.5\n2\t3e-9\t2.0\n3\t0\t4.004\n";
        let c = compare(&r, &GlobalTable::parse(cand).unwrap(), 1e-3, 1e-9);
        let a = &c.columns[0];
        assert!((a.relative - 1e-3).abs() < 1e-12 && a.passed, "{c}");
        let b = &c.columns[1];
        assert!(b.round_off_zero && !b.passed, "{c}");
    }

    #[test]
    fn a_missing_column_fails() {
        let r = GlobalTable::parse(REF).unwrap();
        let cand = GlobalTable::parse("#setName\t\"a\"\n1\t1\n2\t2\n3\t4\n").unwrap();
        assert!(!compare(&r, &cand, 1e-3, 1e-9).passed());
    }
}

/// What running one reference case gave.
#[derive(Debug)]
pub enum CaseOutcome {
    /// The case ran; here is its comparison and particle check.
    Ran {
        /// Global-archive comparison.
        global: Comparison,
        /// Problems found in the particle archives (empty when they agree).
        particle_problems: Vec<String>,
        /// Particle count.
        particles: usize,
    },
    /// The reader reports a feature that is not supported yet.
    Unsupported(String),
}

/// Runs the reference case in `dir` (its `input.xml`) through the reader, the engine and the
/// global-archive writer, and compares with `global.tsv` and `particles_initial.csv`.
pub fn run_case(dir: &Path, rtol: f64) -> Result<CaseOutcome, String> {
    let input = dir.join("input.xml");
    let parsed = match fmpm_nairn::read_file(&input) {
        Ok(p) => p,
        Err(e) if e.to_string().contains("not supported yet") => {
            return Ok(CaseOutcome::Unsupported(e.to_string()))
        }
        Err(e) => return Err(e.to_string()),
    };
    let sim = fmpm::AnySimulation::new(&parsed.model).map_err(|e| e.to_string())?;
    let out = std::env::temp_dir().join(format!(
        "fmpm-conformance-{}-{}",
        dir.file_name().and_then(|n| n.to_str()).unwrap_or("case"),
        std::process::id()
    ));
    let result = match sim {
        fmpm::AnySimulation::D2(mut s) => run_and_compare(&mut s, dir, &out, rtol),
        fmpm::AnySimulation::D3(mut s) => run_and_compare(&mut s, dir, &out, rtol),
    };
    let _ = std::fs::remove_dir_all(&out);
    result
}

/// Runs a NairnMPM XML input given as text (named `name` in messages and in the scratch
/// folder) through the reader, the engine and the global-archive writer; returns its global
/// archive. For variants of the reference inputs that have no NairnMPM output of their own.
pub fn run_global(xml: &str, name: &str) -> Result<GlobalTable, String> {
    let parsed = fmpm_nairn::read_str(xml, name).map_err(|e| e.to_string())?;
    let sim = fmpm::AnySimulation::new(&parsed.model).map_err(|e| e.to_string())?;
    let out = std::env::temp_dir().join(format!(
        "fmpm-conformance-{}-{}",
        name.replace(|c: char| !c.is_ascii_alphanumeric(), "_"),
        std::process::id()
    ));
    let result = match sim {
        fmpm::AnySimulation::D2(mut s) => run_to_global(&mut s, &out),
        fmpm::AnySimulation::D3(mut s) => run_to_global(&mut s, &out),
    };
    let _ = std::fs::remove_dir_all(&out);
    result
}

fn run_to_global<D: fmpm::Dim>(
    sim: &mut fmpm::Simulation<D>,
    out: &Path,
) -> Result<GlobalTable, String>
where
    fmpm_output::RunArchives: fmpm::ArchiveSink<D>,
{
    let paths = fmpm_output::ArchivePaths::new(out, &sim.archive.root);
    let mut archives =
        fmpm_output::RunArchives::create(&paths, &sim.archive).map_err(|e| e.to_string())?;
    sim.run(&mut archives).map_err(|e| e.to_string())?;
    GlobalTable::parse(&std::fs::read_to_string(paths.global()).map_err(|e| e.to_string())?)
}

fn run_and_compare<D: fmpm::Dim>(
    sim: &mut fmpm::Simulation<D>,
    dir: &Path,
    out: &Path,
    rtol: f64,
) -> Result<CaseOutcome, String>
where
    fmpm_output::RunArchives: fmpm::ArchiveSink<D>,
{
    let read = |name: &str| {
        std::fs::read_to_string(dir.join(name))
            .map_err(|e| format!("{}: {e}", dir.join(name).display()))
    };
    let initial = ParticleTable::parse(&read("particles_initial.csv")?)?;
    let mut particle_problems = check_particles(sim, &initial, 1e-9, "initial");
    let paths = fmpm_output::ArchivePaths::new(out, &sim.archive.root);
    let mut archives =
        fmpm_output::RunArchives::create(&paths, &sim.archive).map_err(|e| e.to_string())?;
    sim.run(&mut archives).map_err(|e| e.to_string())?;
    let candidate = std::fs::read_to_string(paths.global()).map_err(|e| e.to_string())?;
    let global = compare(
        &GlobalTable::parse(&read("global.tsv")?)?,
        &GlobalTable::parse(&candidate)?,
        rtol,
        1e-9,
    );
    // The final state agrees far less tightly than the initial one (10 digits in the CSV, and
    // hundreds of steps of round-off), so it is compared against the spread of each column.
    let last = ParticleTable::parse(&read("particles_final.csv")?)?;
    particle_problems.extend(check_particles(sim, &last, 1e-4, "final"));
    Ok(CaseOutcome::Ran {
        global,
        particle_problems,
        particles: sim.particles.len(),
    })
}

/// Compares positions and velocities (and for the initial table also masses, materials and
/// cells) with a NairnMPM particle table. Differences are relative to each column's largest
/// magnitude, but never to less than 1e-6 of the largest component of the same kind, so that
/// components that are zero by symmetry compare as round-off.
fn check_particles<D: fmpm::Dim>(
    sim: &fmpm::Simulation<D>,
    table: &ParticleTable,
    tol: f64,
    which: &str,
) -> Vec<String> {
    let mut problems = Vec::new();
    let p = &sim.particles;
    if table.rows.len() != p.len() {
        problems.push(format!(
            "{which}: {} particles, NairnMPM has {}",
            p.len(),
            table.rows.len()
        ));
        return problems;
    }
    let axes = ["x", "y", "z"];
    let mut columns: Vec<(&str, usize, Vec<f64>)> = Vec::new();
    for (a, name) in axes.iter().enumerate().take(D::N) {
        columns.push((name, 0, p.position.iter().map(|x| x[a]).collect()));
    }
    for (a, name) in ["vx", "vy", "vz"].iter().enumerate().take(D::N) {
        columns.push((name, 1, p.velocity.iter().map(|v| v[a]).collect()));
    }
    if which == "initial" {
        columns.push(("mass", 2, p.mass.clone()));
        columns.push((
            "material",
            3,
            p.material.iter().map(|&m| m as f64 + 1.0).collect(),
        ));
        columns.push(("elem", 4, p.cell.iter().map(|&c| c as f64 + 1.0).collect()));
    }
    let max_abs = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    let mut kind_scale = [0.0f64; 5];
    for (name, kind, _) in &columns {
        if let Some(theirs) = table.column(name) {
            kind_scale[*kind] = kind_scale[*kind].max(max_abs(&theirs));
        }
    }
    for (name, kind, ours) in columns {
        let Some(theirs) = table.column(name) else {
            problems.push(format!("{which}: no column {name} in the reference"));
            continue;
        };
        let scale = max_abs(&theirs).max(1e-6 * kind_scale[kind]).max(1e-300);
        let (worst, at) = ours
            .iter()
            .zip(&theirs)
            .enumerate()
            .map(|(k, (a, b))| ((a - b).abs() / scale, k))
            .fold((0.0, 0), |w, x| if x.0 > w.0 { x } else { w });
        if worst > tol {
            problems.push(format!(
                "{which} {name}: particle {} differs by {worst:.2e} of the column maximum ({} vs {})",
                at + 1,
                ours[at],
                theirs[at]
            ));
        }
    }
    problems
}
