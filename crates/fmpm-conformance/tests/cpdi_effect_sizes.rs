//! CPDI against the effect sizes NairnMPM 19 showed on the two-disk impact.
//!
//! There is no NairnMPM output of a CPDI run among the reference cases, but the spec
//! (`nairnmpm-behaviour-cpdi-axisym-tartan.md` §1.7) records how much NairnMPM's results move when
//! one method replaces another on the `two-disks` input (plane strain, 2 mm cells, 4 points per
//! cell): uGIMP instead of lCPDI 1.8e-2, lCPDI instead of qCPDI 3.3e-2, B2GIMP instead of B2CPDI
//! 2.4e-2, no truncation instead of CPDIrcrit 0.3 (lCPDI) 1.8e-2 and 0.33 (B2CPDI) 9.3e-3.
//! fmpm's uGIMP and B2GIMP match NairnMPM's to 2e-7 (`reference_cases.rs`), so the same changes
//! measured between fmpm runs test the CPDI families, their weights and the truncation: a wrong
//! corner order, weight or rebuilt edge moves these numbers by far more than their printed
//! precision.
//!
//! Measure: the `compare_global` deviation, max over columns (velx mat 1, Kinetic Energy,
//! Strain Energy) of max_t |changed − base| / max_t |base|, with a global row at every step
//! (`GlobalArchiveTime` 0; with the input's 0.5 ms rows the maxima fall 6–25% lower). Asserted
//! within 5% of the spec's value, which is given to two digits (rounding alone allows 2.8%).
//! Measured: 1.837e-2, 3.335e-2, 2.376e-2, 1.842e-2, 9.270e-3.

use fmpm_conformance::{compare, reference_dir, run_global, GlobalTable};
use std::collections::BTreeMap;

/// (label, base run, changed run, NairnMPM's effect size).
const EFFECTS: [(&str, &str, &str, f64); 5] = [
    ("uGIMP instead of lCPDI", "lCPDI", "uGIMP", 1.8e-2),
    ("lCPDI instead of qCPDI", "qCPDI", "lCPDI", 3.3e-2),
    ("B2GIMP instead of B2CPDI", "B2CPDI", "B2GIMP", 2.4e-2),
    (
        "no truncation instead of CPDIrcrit 0.3 (lCPDI)",
        "lCPDI rcrit 0.3",
        "lCPDI",
        1.8e-2,
    ),
    (
        "no truncation instead of CPDIrcrit 0.33 (B2CPDI)",
        "B2CPDI rcrit 0.33",
        "B2CPDI",
        9.3e-3,
    ),
];

/// The method elements of each run.
const RUNS: [(&str, &str); 7] = [
    ("uGIMP", "<GIMP/>"),
    ("lCPDI", r#"<GIMP type="lCPDI"/>"#),
    ("qCPDI", r#"<GIMP type="qCPDI"/>"#),
    ("B2GIMP", r#"<GIMP type="B2GIMP"/>"#),
    ("B2CPDI", r#"<GIMP type="B2CPDI"/>"#),
    (
        "lCPDI rcrit 0.3",
        r#"<GIMP type="lCPDI"/><CPDIrcrit>0.3</CPDIrcrit>"#,
    ),
    (
        "B2CPDI rcrit 0.33",
        r#"<GIMP type="B2CPDI"/><CPDIrcrit>0.33</CPDIrcrit>"#,
    ),
];

fn variant(input: &str, method: &str) -> String {
    let gimp = "<GIMP/>";
    let every_step = r#"<GlobalArchiveTime units="ms">0</GlobalArchiveTime>"#;
    let interval = r#"<GlobalArchiveTime units="ms">&atime;</GlobalArchiveTime>"#;
    assert!(
        input.contains(gimp) && input.contains(interval),
        "two-disks/input.xml no longer has {gimp} and {interval}"
    );
    input.replace(gimp, method).replace(interval, every_step)
}

#[test]
fn cpdi_changes_the_two_disk_impact_as_much_as_in_nairnmpm() {
    let Some(root) = reference_dir() else {
        println!("NairnMPM reference cases not found: CPDI effect sizes not checked");
        return;
    };
    let Ok(input) = std::fs::read_to_string(root.join("two-disks/input.xml")) else {
        println!("two-disks is absent from {}: not checked", root.display());
        return;
    };
    let globals: BTreeMap<&str, GlobalTable> = std::thread::scope(|s| {
        let handles: Vec<_> = RUNS
            .iter()
            .map(|&(name, method)| {
                let xml = variant(&input, method);
                (name, s.spawn(move || run_global(&xml, name)))
            })
            .collect();
        handles
            .into_iter()
            .map(|(name, h)| {
                let table = h
                    .join()
                    .expect("run thread")
                    .unwrap_or_else(|e| panic!("{name}: {e}"));
                (name, table)
            })
            .collect()
    });
    let mut failures = Vec::new();
    for (label, base, changed, spec) in EFFECTS {
        let c = compare(&globals[base], &globals[changed], 1.0, 1e-9);
        let measured = c.worst();
        println!("{label}: {measured:.3e} (NairnMPM {spec:.1e})\n{c}");
        if (measured / spec - 1.0).abs() > 0.05 {
            failures.push(format!("{label}: {measured:.3e}, NairnMPM {spec:.1e}"));
        }
    }
    assert!(failures.is_empty(), "{failures:#?}");
}
