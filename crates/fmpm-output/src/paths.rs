//! Where a run's files go, from the output folder and `ArchiveRoot`.
//!
//! NairnMPM resolves `ArchiveRoot` relative to the input file's folder; the CLI passes that
//! folder (or `--output DIR`) as `dir`. With `ArchiveRoot` `out/run.`:
//!
//! | file | path |
//! |---|---|
//! | global archive | `out/run.global` |
//! | particle archive at step N | `out/run.N.vtu` |
//! | VTK collection | `out/run.pvd` |
//! | run log | `out/run.log.txt` |
//!
//! A root without the trailing period (`out/run`) gives `out/run.global`, `out/run629.vtu`,
//! `out/run.pvd` and `out/run.log.txt`: the step number is appended to the root as NairnMPM
//! does, the other names to the root without its period.

use std::path::{Path, PathBuf};

/// The paths of one run's output files.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct ArchivePaths {
    dir: PathBuf,
    root: String,
}

impl ArchivePaths {
    /// Paths under `dir` for the archive root `root` (e.g. `out/run.`).
    pub fn new(dir: impl Into<PathBuf>, root: &str) -> Self {
        ArchivePaths {
            dir: dir.into(),
            root: root.to_string(),
        }
    }

    /// The output folder the root is relative to.
    pub fn dir(&self) -> &Path {
        &self.dir
    }

    fn base(&self) -> &str {
        self.root.strip_suffix('.').unwrap_or(&self.root)
    }

    fn with_suffix(&self, name: String) -> PathBuf {
        self.dir.join(name)
    }

    /// The global archive, `<root without '.'>.global`.
    pub fn global(&self) -> PathBuf {
        self.with_suffix(format!("{}.global", self.base()))
    }

    /// The VTK collection, `<root without '.'>.pvd`.
    pub fn pvd(&self) -> PathBuf {
        self.with_suffix(format!("{}.pvd", self.base()))
    }

    /// The run log, `<root without '.'>.log.txt`.
    pub fn log(&self) -> PathBuf {
        self.with_suffix(format!("{}.log.txt", self.base()))
    }

    /// `<root><step>.vtu` with the step left as `<step>`, for logs.
    pub fn vtu_pattern(&self) -> PathBuf {
        self.with_suffix(format!("{}<step>.vtu", self.root))
    }

    /// The particle archive of step `step`, `<root><step>.vtu`.
    pub fn vtu(&self, step: u64) -> PathBuf {
        self.with_suffix(format!("{}{step}.vtu", self.root))
    }
}

/// Creates the parent folder of `path` if it is missing.
pub(crate) fn create_parent(path: &Path) -> std::io::Result<()> {
    match path.parent() {
        Some(p) if !p.as_os_str().is_empty() => std::fs::create_dir_all(p),
        _ => Ok(()),
    }
}

/// `what path: error`, for archive errors handed back to the engine.
pub(crate) fn io_message(what: &str, path: &Path, e: &std::io::Error) -> String {
    format!("{what} {}: {e}", path.display())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn root_with_a_period_names_files_as_nairnmpm_does() {
        let p = ArchivePaths::new("/x", "out/run.");
        assert_eq!(p.global(), Path::new("/x/out/run.global"));
        assert_eq!(p.pvd(), Path::new("/x/out/run.pvd"));
        assert_eq!(p.log(), Path::new("/x/out/run.log.txt"));
        assert_eq!(p.vtu(629), Path::new("/x/out/run.629.vtu"));
    }

    #[test]
    fn root_without_a_period_appends_the_step_directly() {
        let p = ArchivePaths::new("", "run");
        assert_eq!(p.global(), Path::new("run.global"));
        assert_eq!(p.vtu(3), Path::new("run3.vtu"));
    }
}
