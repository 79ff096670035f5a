//! # fmpm-output: archives for fmpm runs
//!
//! The engine writes no files; it hands archives to an [`fmpm::ArchiveSink`]. This crate's
//! [`RunArchives`] is that sink for the `fmpm` tool. For `ArchiveRoot` `out/run.` under the
//! output folder (the input file's folder, as NairnMPM uses it, or `fmpm run --output DIR`):
//!
//! | file | format | module |
//! |---|---|---|
//! | `out/run.global` | NairnMPM global archive: `#setColor`, `#setName`, then `%g` time and `%e` values, tab-separated, flushed per row | [`global`] |
//! | `out/run.<step>.vtu` | VTK XML UnstructuredGrid, one vertex per material point, base64 binary arrays | [`vtk`] |
//! | `out/run.pvd` | VTK collection of the `.vtu` files with their times, rewritten after each archive | [`vtk`] |
//! | `out/run.log.txt` | run log: the model as understood, then timings and how the run ended | [`log`] |
//!
//! Values are scaled from the engine's consistent units by [`OutputScale`]: for Legacy input
//! time in ms, energies in J, stresses in MPa, global strains in %, forces in N; unscaled for
//! consistent units. Numbers in the global archive use C's `%g`/`%e` exactly ([`format_g`],
//! [`format_e`]).

#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]

pub mod cfmt;
pub mod global;
pub mod log;
pub mod paths;
pub mod plot;
pub mod sink;
pub mod units;
pub mod vtk;

pub use cfmt::{format_e, format_g};
pub use global::GlobalArchive;
pub use log::{
    expected_steps, report_text, setup_text, stage_table, RunContext, RunLog, RunOutcome,
};
pub use paths::ArchivePaths;
pub use plot::{Figure, GlobalTable, Panel, PlotError, Series};
pub use sink::{Progress, ProgressFn, RunArchives};
pub use units::OutputScale;
pub use vtk::{VtkSeries, VtuEncoding};
