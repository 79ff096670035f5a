//! The NairnMPM 19 reference cases (`shared/nairn-reference/`), each run through the XML
//! reader, the engine and the global-archive writer, and compared with NairnMPM's outputs.
//!
//! Measure (the issues' `compare_global.py`): for every global column, max |fmpm − NairnMPM|
//! over the run divided by the column's max |value| must be at most 1e-3 (columns that are zero
//! by symmetry pass within 1e-9 absolute). Particle counts, creation order, masses, materials
//! and cells must match `particles_initial.csv`, positions to its 10 printed digits; the final
//! positions and velocities must match `particles_final.csv` to 1e-4 of each column's maximum.
//! A case whose reader reports "not supported yet" is listed as such and passes; when the folder
//! is absent every test says so and passes.

use fmpm_conformance::{reference_dir, run_case, CaseOutcome};

const RTOL: f64 = 1e-3;

fn check(case: &str) {
    let Some(root) = reference_dir() else {
        println!("NairnMPM reference cases not found (set FMPM_NAIRN_REFERENCE or place shared/ beside the repository): {case} not checked");
        return;
    };
    let dir = root.join(case);
    if !dir.is_dir() {
        println!(
            "reference case {case} is absent from {}: not checked",
            root.display()
        );
        return;
    }
    match run_case(&dir, RTOL).unwrap_or_else(|e| panic!("{case}: {e}")) {
        CaseOutcome::Unsupported(why) => panic!("{case} must run, but: {why}"),
        CaseOutcome::Ran {
            global,
            particle_problems,
            particles,
        } => {
            println!("{case}: {particles} particles\n{global}");
            assert!(
                particle_problems.is_empty(),
                "{case}: {particle_problems:#?}"
            );
            assert!(
                global.passed(),
                "{case} differs from NairnMPM beyond {RTOL}:\n{global}"
            );
        }
    }
}

macro_rules! reference_case {
    ($($name:ident => $folder:literal),* $(,)?) => {$(
        #[test]
        fn $name() { check($folder) }
    )*};
}

reference_case! {
    two_disks => "two-disks",
    two_disks_classic => "two-disks-classic",
    two_disks_b2gimp => "two-disks-b2gimp",
    two_disks_usf => "two-disks-usf",
    two_disks_usl_minus => "two-disks-usl-minus",
    spheres_3d => "spheres-3d",
    bar_plane_stress => "bar-plane-stress",
    two_disks_fmpm2 => "two-disks-fmpm2",
    two_disks_xpic2 => "two-disks-xpic2",
    two_disks_damping => "two-disks-damping",
}

/// Every other folder: a held-out case runs and must pass without new code, or is reported as
/// using a feature that is not supported yet.
#[test]
fn every_other_reference_folder() {
    const NAMED: [&str; 10] = [
        "two-disks",
        "two-disks-classic",
        "two-disks-b2gimp",
        "two-disks-usf",
        "two-disks-usl-minus",
        "spheres-3d",
        "bar-plane-stress",
        "two-disks-fmpm2",
        "two-disks-xpic2",
        "two-disks-damping",
    ];
    let Some(root) = reference_dir() else {
        println!("NairnMPM reference cases not found: nothing checked");
        return;
    };
    let mut folders: Vec<_> = std::fs::read_dir(&root)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.path().join("input.xml").is_file())
        .map(|e| e.file_name().to_string_lossy().to_string())
        .filter(|n| !NAMED.contains(&n.as_str()))
        .collect();
    folders.sort();
    let mut failures = Vec::new();
    for case in folders {
        match run_case(&root.join(&case), RTOL) {
            Err(e) => failures.push(format!("{case}: {e}")),
            Ok(CaseOutcome::Unsupported(why)) => println!("{case}: not run, {why}"),
            Ok(CaseOutcome::Ran {
                global,
                particle_problems,
                particles,
            }) => {
                println!("{case}: {particles} particles\n{global}");
                if !global.passed() || !particle_problems.is_empty() {
                    failures.push(format!("{case}:\n{global}\n{particle_problems:#?}"));
                }
            }
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
