//! VTK particle archives: one VTK XML `UnstructuredGrid` file (`.vtu`) per particle archive and a
//! `.pvd` collection that lists them with their times, for ParaView, VisIt or meshio.
//!
//! Each `.vtu` holds one vertex cell per material point, in the engine's particle order (point k
//! is particle k + 1 of NairnMPM's numbering). Arrays are written inline, base64-encoded
//! little-endian binary with a `UInt64` byte-count header (or as ASCII, [`VtuEncoding`]):
//!
//! | array | components | value | Legacy unit |
//! |---|---|---|---|
//! | `Points` | 3 | current position (z = 0 in 2D) | mm |
//! | `velocity` | 3 | particle velocity (z = 0 in 2D) | mm/s |
//! | `displacement` | 3 | position − initial position | mm |
//! | `stress` | 9 | Cauchy stress σ (ρ0 σ̃ / J), full symmetric 3×3 tensor, row-major (xx xy xz yx yy yz zx zy zz) | MPa |
//! | `strain` | 9 | Biot strain V − I ([`fmpm::strain::biot_strain`]), tensor (not engineering) shears, row-major, as a fraction | – |
//! | `material` | 1 (Int32) | material number, 1-based in input order | – |
//! | `mass` | 1 | particle mass | g |
//! | `strain_energy` | 1 | m w, the particle's strain energy | J |
//!
//! Stress and energy use the global archive's scaling ([`OutputScale`]): MPa and J for Legacy
//! input (NairnMPM's own binary archives store Pa), unscaled in consistent units; strains are
//! always fractions. Each file also carries its time as the field `TimeValue` (ms for Legacy)
//! and an XML comment naming the units. The `.pvd` is rewritten (through a temporary file and a
//! rename) after every archive, so it is valid whenever a run stops.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

use fmpm::strain::biot_strain;
use fmpm::tensor_storage::StoredDefGrad;
use fmpm::{Dim, Simulation};

use crate::paths::{create_parent, ArchivePaths};
use crate::units::OutputScale;

/// How `.vtu` arrays are stored.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum VtuEncoding {
    /// Inline base64 of little-endian binary (`format="binary"`): compact and exact.
    #[default]
    Base64,
    /// Inline decimal text (`format="ascii"`), shortest round-trip digits: for reading by eye.
    Ascii,
}

/// One point-data array's values.
enum Values<'a> {
    F64(&'a [f64]),
    I32(&'a [i32]),
    I64(&'a [i64]),
    U8(&'a [u8]),
}

impl Values<'_> {
    fn vtk_type(&self) -> &'static str {
        match self {
            Values::F64(_) => "Float64",
            Values::I32(_) => "Int32",
            Values::I64(_) => "Int64",
            Values::U8(_) => "UInt8",
        }
    }

    fn le_bytes(&self) -> Vec<u8> {
        match self {
            Values::F64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I32(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::I64(v) => v.iter().flat_map(|x| x.to_le_bytes()).collect(),
            Values::U8(v) => v.to_vec(),
        }
    }

    fn write_ascii(&self, w: &mut impl Write) -> io::Result<()> {
        fn join<T: std::fmt::Display>(w: &mut impl Write, v: &[T]) -> io::Result<()> {
            for (k, x) in v.iter().enumerate() {
                let sep = if k % 9 == 8 { "\n" } else { " " };
                write!(w, "{x}{sep}")?;
            }
            Ok(())
        }
        /// Shortest round-trip digits, in exponent form where plain digits would run long.
        struct Float(f64);
        impl std::fmt::Display for Float {
            fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
                let a = self.0.abs();
                if a == 0.0 || (1e-5..1e15).contains(&a) {
                    write!(f, "{}", self.0)
                } else {
                    write!(f, "{:e}", self.0)
                }
            }
        }
        match self {
            Values::F64(v) => join(w, &v.iter().map(|&x| Float(x)).collect::<Vec<_>>()),
            Values::I32(v) => join(w, v),
            Values::I64(v) => join(w, v),
            Values::U8(v) => join(w, v),
        }
    }
}

fn data_array(
    w: &mut impl Write,
    name: &str,
    components: usize,
    values: Values<'_>,
    encoding: VtuEncoding,
) -> io::Result<()> {
    let format = match encoding {
        VtuEncoding::Base64 => "binary",
        VtuEncoding::Ascii => "ascii",
    };
    writeln!(
        w,
        "        <DataArray type=\"{}\" Name=\"{name}\" NumberOfComponents=\"{components}\" format=\"{format}\">",
        values.vtk_type()
    )?;
    match encoding {
        VtuEncoding::Base64 => {
            let data = values.le_bytes();
            let mut block = Vec::with_capacity(8 + data.len());
            block.extend_from_slice(&(data.len() as u64).to_le_bytes());
            block.extend_from_slice(&data);
            w.write_all(base64(&block).as_bytes())?;
            w.write_all(b"\n")?;
        }
        VtuEncoding::Ascii => {
            values.write_ascii(w)?;
            w.write_all(b"\n")?;
        }
    }
    w.write_all(b"        </DataArray>\n")
}

/// Standard base64 (RFC 4648) with padding, as VTK reads it.
pub fn base64(bytes: &[u8]) -> String {
    const ALPHABET: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::with_capacity(bytes.len().div_ceil(3) * 4);
    for chunk in bytes.chunks(3) {
        let b = [
            chunk[0],
            chunk.get(1).copied().unwrap_or(0),
            chunk.get(2).copied().unwrap_or(0),
        ];
        let n = (u32::from(b[0]) << 16) | (u32::from(b[1]) << 8) | u32::from(b[2]);
        for k in 0..4 {
            if k <= chunk.len() {
                out.push(ALPHABET[((n >> (18 - 6 * k)) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// A symmetric tensor in Voigt order (xx, yy, zz, yz, xz, xy), scaled, as 9 row-major entries.
fn full_tensor(v: &[f64; 6], s: f64) -> [f64; 9] {
    let [xx, yy, zz, yz, xz, xy] = v.map(|x| x * s);
    [xx, xy, xz, xy, yy, yz, xz, yz, zz]
}

/// Writes one `.vtu` file of the current particle state.
pub fn write_vtu<D: Dim>(
    w: &mut impl Write,
    sim: &Simulation<D>,
    scale: &OutputScale,
    encoding: VtuEncoding,
) -> io::Result<()> {
    let pts = &sim.particles;
    let n = pts.len();
    let mut points = Vec::with_capacity(3 * n);
    let mut velocity = Vec::with_capacity(3 * n);
    let mut displacement = Vec::with_capacity(3 * n);
    let mut stress = Vec::with_capacity(9 * n);
    let mut strain = Vec::with_capacity(9 * n);
    let mut material = Vec::with_capacity(n);
    let mut strain_energy = Vec::with_capacity(n);
    for p in 0..n {
        let x = D::to3(&pts.position[p]);
        let x0 = D::to3(&pts.initial_position[p]);
        points.extend_from_slice(&x);
        velocity.extend_from_slice(&D::to3(&pts.velocity[p]));
        displacement.extend((0..3).map(|k| x[k] - x0[k]));
        stress.extend_from_slice(&full_tensor(&sim.cauchy_stress(p), scale.stress));
        strain.extend_from_slice(&full_tensor(
            &biot_strain(&pts.def_grad[p].to_matrix(), D::N == 2),
            1.0,
        ));
        material.push(pts.material[p] as i32 + 1);
        strain_energy.push(pts.mass[p] * pts.work_energy[p] * scale.energy);
    }
    let connectivity: Vec<i64> = (0..n as i64).collect();
    let offsets: Vec<i64> = (1..=n as i64).collect();
    let types = vec![1u8; n]; // VTK_VERTEX

    let l = &scale.labels;
    w.write_all(b"<?xml version=\"1.0\"?>\n")?;
    w.write_all(
        b"<VTKFile type=\"UnstructuredGrid\" version=\"1.0\" byte_order=\"LittleEndian\" header_type=\"UInt64\">\n",
    )?;
    writeln!(
        w,
        "  <!-- fmpm particle archive, step {}, time {} {}; units: {}; length {}, velocity {}, stress {} (Cauchy), strain fraction (Biot, tensor shears), mass {}, strain_energy {} -->",
        sim.clock.step,
        sim.clock.time * scale.time,
        l.time,
        l.system,
        l.length,
        l.velocity,
        l.stress,
        l.mass,
        l.energy
    )?;
    w.write_all(b"  <UnstructuredGrid>\n    <FieldData>\n")?;
    writeln!(
        w,
        "      <DataArray type=\"Float64\" Name=\"TimeValue\" NumberOfTuples=\"1\" format=\"ascii\">{}</DataArray>",
        sim.clock.time * scale.time
    )?;
    w.write_all(b"    </FieldData>\n")?;
    writeln!(
        w,
        "    <Piece NumberOfPoints=\"{n}\" NumberOfCells=\"{n}\">"
    )?;
    w.write_all(b"      <PointData Vectors=\"velocity\" Tensors=\"stress\">\n")?;
    data_array(w, "velocity", 3, Values::F64(&velocity), encoding)?;
    data_array(w, "displacement", 3, Values::F64(&displacement), encoding)?;
    data_array(w, "stress", 9, Values::F64(&stress), encoding)?;
    data_array(w, "strain", 9, Values::F64(&strain), encoding)?;
    data_array(w, "material", 1, Values::I32(&material), encoding)?;
    data_array(w, "mass", 1, Values::F64(&pts.mass), encoding)?;
    data_array(w, "strain_energy", 1, Values::F64(&strain_energy), encoding)?;
    w.write_all(b"      </PointData>\n      <Points>\n")?;
    data_array(w, "Points", 3, Values::F64(&points), encoding)?;
    w.write_all(b"      </Points>\n      <Cells>\n")?;
    data_array(w, "connectivity", 1, Values::I64(&connectivity), encoding)?;
    data_array(w, "offsets", 1, Values::I64(&offsets), encoding)?;
    data_array(w, "types", 1, Values::U8(&types), encoding)?;
    w.write_all(b"      </Cells>\n    </Piece>\n  </UnstructuredGrid>\n</VTKFile>\n")?;
    Ok(())
}

/// The `.vtu` files of a run and their `.pvd` collection.
#[derive(Debug, Clone)]
pub struct VtkSeries {
    paths: ArchivePaths,
    scale: OutputScale,
    encoding: VtuEncoding,
    /// (archived time, file name relative to the pvd's folder)
    entries: Vec<(f64, String)>,
}

impl VtkSeries {
    /// A series with no archives yet; nothing is written until [`VtkSeries::write`].
    pub fn new(paths: ArchivePaths, scale: OutputScale, encoding: VtuEncoding) -> Self {
        VtkSeries {
            paths,
            scale,
            encoding,
            entries: Vec::new(),
        }
    }

    /// Archives written so far.
    pub fn len(&self) -> usize {
        self.entries.len()
    }

    /// True before the first archive.
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }

    /// The collection file.
    pub fn pvd_path(&self) -> PathBuf {
        self.paths.pvd()
    }

    /// Writes `<root><step>.vtu` for the current state and rewrites the `.pvd`; returns the
    /// `.vtu` path. Errors name the file.
    pub fn write<D: Dim>(&mut self, sim: &Simulation<D>) -> Result<PathBuf, String> {
        let path = self.paths.vtu(sim.clock.step);
        let io = |e: io::Error| crate::paths::io_message("writing", &path, &e);
        create_parent(&path).map_err(io)?;
        let mut w = BufWriter::new(File::create(&path).map_err(io)?);
        write_vtu(&mut w, sim, &self.scale, self.encoding).map_err(io)?;
        w.flush().map_err(io)?;

        let name = path
            .file_name()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_default();
        if self.entries.last().map(|(_, f)| f == &name) != Some(true) {
            self.entries.push((sim.clock.time * self.scale.time, name));
        }
        self.write_pvd()?;
        Ok(path)
    }

    fn write_pvd(&self) -> Result<(), String> {
        let path = self.paths.pvd();
        let io = |e: io::Error| crate::paths::io_message("writing", &path, &e);
        let mut tmp_name = path.clone().into_os_string();
        tmp_name.push(".tmp");
        let tmp = PathBuf::from(tmp_name);
        std::fs::write(&tmp, pvd_text(&self.entries)).map_err(io)?;
        std::fs::rename(&tmp, &path).map_err(io)
    }
}

/// The `.pvd` collection listing `(time, file)` pairs.
pub fn pvd_text(entries: &[(f64, String)]) -> String {
    let mut s = String::from(
        "<?xml version=\"1.0\"?>\n<VTKFile type=\"Collection\" version=\"0.1\" byte_order=\"LittleEndian\">\n  <Collection>\n",
    );
    for (t, file) in entries {
        s.push_str(&format!(
            "    <DataSet timestep=\"{t}\" group=\"\" part=\"0\" file=\"{}\"/>\n",
            xml_escape(file)
        ));
    }
    s.push_str("  </Collection>\n</VTKFile>\n");
    s
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('"', "&quot;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// Reads back the names listed in a `.pvd` (for tests and tools).
pub fn pvd_files(pvd: &Path) -> io::Result<Vec<String>> {
    let text = std::fs::read_to_string(pvd)?;
    Ok(text
        .split("file=\"")
        .skip(1)
        .filter_map(|rest| rest.split('"').next().map(str::to_string))
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn base64_matches_rfc4648_vectors() {
        for (input, want) in [
            ("", ""),
            ("f", "Zg=="),
            ("fo", "Zm8="),
            ("foo", "Zm9v"),
            ("foob", "Zm9vYg=="),
            ("fooba", "Zm9vYmE="),
            ("foobar", "Zm9vYmFy"),
        ] {
            assert_eq!(base64(input.as_bytes()), want, "{input:?}");
        }
        assert_eq!(base64(&[0xff, 0xfe, 0xfd]), "//79");
    }

    #[test]
    fn voigt_becomes_a_symmetric_row_major_tensor() {
        let t = full_tensor(&[1.0, 2.0, 3.0, 4.0, 5.0, 6.0], 2.0);
        assert_eq!(t, [2.0, 12.0, 10.0, 12.0, 4.0, 8.0, 10.0, 8.0, 6.0]);
    }

    #[test]
    fn pvd_lists_every_archive_with_its_time() {
        let text = pvd_text(&[(0.0, "run.0.vtu".into()), (0.5, "run.16.vtu".into())]);
        assert!(text.contains("<DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"run.0.vtu\"/>"));
        assert!(text.contains("timestep=\"0.5\""));
        assert!(text.trim_end().ends_with("</VTKFile>"));
    }
}
