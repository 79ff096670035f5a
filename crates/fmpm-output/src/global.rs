//! The NairnMPM global archive, `<root>.global` (`nairnmpm-behaviour.md` §7.1).
//!
//! Text, byte for byte as NairnMPM writes it, with tabs (shown here as `⇥`) between fields:
//!
//! ```text
//! #setColor⇥black⇥blue⇥red
//! #setName⇥"velx mat 1"⇥"Kinetic Energy"⇥"Strain Energy"
//! 0.031818⇥2.500000e+03⇥6.712500e-03⇥1.013429e-35
//! ```
//!
//! Line 1 gives one plot colour per column (black, blue, red, green, brown, cyan, magenta,
//! orange, purple, yellow, then again from black); line 2 the quoted column names; each row the
//! time at the end of the step (`%g`) and one `%e` value per column, scaled to the archive units
//! ([`OutputScale`]). Every row is flushed, so a run that stops leaves a readable file.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use fmpm::simulation::ResolvedQuantity;
use fmpm::{Dim, Simulation};

use crate::cfmt::{format_e, format_g};
use crate::paths::create_parent;
use crate::units::OutputScale;

/// NairnMPM's plot colours, in the order it assigns them.
pub const COLORS: [&str; 10] = [
    "black", "blue", "red", "green", "brown", "cyan", "magenta", "orange", "purple", "yellow",
];

/// An open global archive.
#[derive(Debug)]
pub struct GlobalArchive {
    out: BufWriter<File>,
    path: PathBuf,
    columns: Vec<ResolvedQuantity>,
    factors: Vec<f64>,
    time_factor: f64,
    rows: usize,
    values: Vec<f64>,
}

impl GlobalArchive {
    /// Creates (or truncates) the file, with its parent folders, and writes the two header lines.
    pub fn create(
        path: impl AsRef<Path>,
        columns: &[ResolvedQuantity],
        scale: &OutputScale,
    ) -> io::Result<Self> {
        let path = path.as_ref().to_path_buf();
        create_parent(&path)?;
        let mut out = BufWriter::new(File::create(&path)?);
        out.write_all(header(columns).as_bytes())?;
        out.flush()?;
        Ok(GlobalArchive {
            out,
            path,
            factors: columns
                .iter()
                .map(|q| scale.global_factor(q.spec.quantity))
                .collect(),
            columns: columns.to_vec(),
            time_factor: scale.time,
            rows: 0,
            values: Vec::with_capacity(columns.len()),
        })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Rows written so far.
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Writes one row of internal-unit values (time in internal units) and flushes it.
    pub fn write_row(&mut self, time: f64, values: &[f64]) -> io::Result<()> {
        debug_assert_eq!(values.len(), self.factors.len(), "one value per column");
        let line = row(
            time * self.time_factor,
            values.iter().zip(&self.factors).map(|(v, f)| v * f),
        );
        self.out.write_all(line.as_bytes())?;
        self.out.flush()?;
        self.rows += 1;
        Ok(())
    }

    /// Evaluates every column on `sim` now and writes the row (time = `sim.clock.time`).
    pub fn write_sim_row<D: Dim>(&mut self, sim: &Simulation<D>) -> io::Result<()> {
        let mut values = std::mem::take(&mut self.values);
        values.clear();
        values.extend(self.columns.iter().map(|q| sim.global_value(q)));
        let r = self.write_row(sim.clock.time, &values);
        self.values = values;
        r
    }
}

/// The `#setColor` and `#setName` lines.
pub fn header(columns: &[ResolvedQuantity]) -> String {
    let mut s = String::from("#setColor");
    for k in 0..columns.len() {
        s.push('\t');
        s.push_str(COLORS[k % COLORS.len()]);
    }
    s.push_str("\n#setName");
    for q in columns {
        s.push_str("\t\"");
        s.push_str(&q.column_name());
        s.push('"');
    }
    s.push('\n');
    s
}

/// One row: `%g` time, then `\t%e` per (already scaled) value.
pub fn row(time: f64, values: impl IntoIterator<Item = f64>) -> String {
    let mut s = format_g(time);
    for v in values {
        s.push('\t');
        s.push_str(&format_e(v));
    }
    s.push('\n');
    s
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmpm::model::{GlobalQuantity, GlobalQuantitySpec, OutputUnits, QuantityFilter};

    fn column(quantity: GlobalQuantity, filter: QuantityFilter) -> ResolvedQuantity {
        ResolvedQuantity {
            spec: GlobalQuantitySpec { quantity, filter },
            particle: None,
        }
    }

    fn two_disks_columns() -> Vec<ResolvedQuantity> {
        vec![
            column(GlobalQuantity::Velocity(0), QuantityFilter::Material(0)),
            column(GlobalQuantity::KineticEnergy, QuantityFilter::All),
            column(GlobalQuantity::StrainEnergy, QuantityFilter::All),
        ]
    }

    #[test]
    fn header_matches_the_two_disks_reference() {
        assert_eq!(
            header(&two_disks_columns()),
            "#setColor\tblack\tblue\tred\n#setName\t\"velx mat 1\"\t\"Kinetic Energy\"\t\"Strain Energy\"\n"
        );
    }

    #[test]
    fn colours_cycle_after_ten_columns() {
        let cols = vec![column(GlobalQuantity::KineticEnergy, QuantityFilter::All); 12];
        let h = header(&cols);
        let first = h.lines().next().unwrap();
        assert!(first.ends_with("\tyellow\tblack\tblue"), "{first}");
    }

    #[test]
    fn legacy_rows_scale_internal_values_like_the_reference() {
        // Internal: t in s, velocity mm/s, energies nJ; archived: ms, mm/s, J.
        let dir = std::env::temp_dir().join(format!("fmpm-global-{}", std::process::id()));
        let path = dir.join("out/run.global");
        let scale = OutputScale::new(&OutputUnits::Legacy);
        let mut g = GlobalArchive::create(&path, &two_disks_columns(), &scale).unwrap();
        g.write_row(3.1818046e-5, &[2500.0, 6.7125e6, 1.013429e-26])
            .unwrap();
        // Readable before the archive is closed: every row is flushed.
        let text = std::fs::read_to_string(&path).unwrap();
        assert_eq!(
            text.lines().nth(2).unwrap(),
            "0.031818\t2.500000e+03\t6.712500e-03\t1.013429e-35"
        );
        assert_eq!(g.rows(), 1);
        drop(g);
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
