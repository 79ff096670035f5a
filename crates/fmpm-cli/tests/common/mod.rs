//! A tiny NairnMPM input for the CLI tests: a 10 × 4 mm elastic block (E = 1 MPa, ν = 0.33,
//! ρ = 1.5 g/cm³, 160 particles with uGIMP) moving at constant velocity on a 1 mm grid.
//!
//! `TimeStep` (0.01 ms) is below the CFL step (about 0.017 ms), so dt is exactly 0.01 ms and the
//! schedule is known: MaxTime 0.305 ms gives 31 steps (the last ends at 0.31 ms); global rows
//! come after the steps whose end time first passes 0, 0.043, 0.086, ... ms (steps 1, 5, 9, 13,
//! 18, 22, 26) and at the last step, so 8 rows; particle archives at step 0, after the steps
//! that reach 0.072, 0.144, 0.216, 0.288 ms (8, 15, 22, 29) and at the last step (31), so 6. No
//! multiple of either interval falls on a step's end time, so round-off cannot move a row.

#![allow(dead_code)]

use std::path::{Path, PathBuf};

/// Particles in the block: 10 × 4 cells, 4 per cell.
pub const PARTICLES: usize = 160;
/// Global rows for the default block.
pub const GLOBAL_ROWS: usize = 8;
/// Particle archives for the default block, by step.
pub const ARCHIVE_STEPS: [u64; 6] = [0, 8, 15, 22, 29, 31];

/// What varies between test inputs.
pub struct Block {
    /// Body x velocity, mm/s.
    pub vx: f64,
    /// Upper grid limit in x, mm.
    pub xmax: f64,
    /// End time, ms.
    pub max_time: f64,
}

impl Default for Block {
    fn default() -> Self {
        Block {
            vx: 1000.0,
            xmax: 20.0,
            max_time: 0.305,
        }
    }
}

impl Block {
    /// The XML text.
    pub fn xml(&self) -> String {
        format!(
            r#"<?xml version='1.0'?>
<!DOCTYPE JANFEAInput SYSTEM "NairnMPM.dtd"
[
 <!ENTITY vel "{vx}">    <!-- block velocity (mm/s) -->
 <!ENTITY cs "1">        <!-- cell size (mm) -->
]>
<JANFEAInput version='3'>
  <Header>
    <Description>
10 x 4 mm elastic block moving at constant velocity
    </Description>
    <Analysis>10</Analysis>
  </Header>

  <MPMHeader>
    <MaxTime units="ms">{max_time}</MaxTime>
    <TimeStep units="ms">0.01</TimeStep>
    <ArchiveTime units="ms">0.072</ArchiveTime>
    <ArchiveRoot>out/run.</ArchiveRoot>
    <MPMArchiveOrder>iYYYYNNNNNNNYNNNNYNNNNNNY</MPMArchiveOrder>
    <GlobalArchiveTime units="ms">0.043</GlobalArchiveTime>
    <GlobalArchive type="velx" matname="Block"/>
    <GlobalArchive type="Kinetic Energy"/>
    <GlobalArchive type="Strain Energy"/>
    <GIMP/>
  </MPMHeader>

  <Mesh output="file">
    <Grid xmin="-5" xmax="{xmax}" ymin="-3" ymax="7">
      <Horiz cellsize="&cs;"/>
      <Vert cellsize="&cs;"/>
    </Grid>
  </Mesh>

  <MaterialPoints>
    <Body matname="Block" angle="0" thick="1" vx="&vel;" vy="0">
      <Rect xmin="0" xmax="10" ymin="0" ymax="4"/>
    </Body>
  </MaterialPoints>

  <Material Type="1" Name="Block">
    <rho>1.5</rho>
    <E>1.0</E>
    <nu>0.33</nu>
    <alpha>60</alpha>
  </Material>
</JANFEAInput>
"#,
            vx = self.vx,
            xmax = self.xmax,
            max_time = self.max_time
        )
    }

    /// Writes the input as `dir/name` and returns its path.
    pub fn write(&self, dir: &Path, name: &str) -> PathBuf {
        let path = dir.join(name);
        std::fs::write(&path, self.xml()).expect("the temp dir is writable");
        path
    }
}

/// A temporary folder holding the default block as `block.xml`, and that file's path (the
/// folder lives as long as the returned guard).
pub fn block_input() -> (tempfile::TempDir, PathBuf) {
    let dir = tempfile::tempdir().expect("a temp dir can be made");
    let input = Block::default().write(dir.path(), "block.xml");
    (dir, input)
}

/// The `fmpm` binary.
pub fn fmpm() -> assert_cmd::Command {
    assert_cmd::Command::cargo_bin("fmpm").expect("the fmpm binary is built")
}

/// The `file="..."` entries of a `.pvd`.
pub fn pvd_files(pvd: &Path) -> Vec<String> {
    let text = std::fs::read_to_string(pvd).expect("the pvd exists");
    assert!(
        text.trim_end().ends_with("</VTKFile>"),
        "pvd is complete:\n{text}"
    );
    text.split("file=\"")
        .skip(1)
        .map(|rest| rest.split('"').next().unwrap().to_string())
        .collect()
}
