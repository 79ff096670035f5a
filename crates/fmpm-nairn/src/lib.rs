//! # fmpm-nairn: NairnMPM XML input → [`fmpm::Model`]
//!
//! Reads a NairnMPM input file (`<JANFEAInput>`, with its internal `<!ENTITY>` declarations
//! expanded by `roxmltree`) into the engine's plain-data model, converting NairnMPM's units to
//! the model's consistent mm-g-s system on the way (spec `nairnmpm-behaviour.md` §1). The engine
//! never sees XML or units; this crate holds no physics beyond validation.
//!
//! ```no_run
//! let input = fmpm_nairn::read_file(std::path::Path::new("input.xml"))?;
//! for w in &input.warnings {
//!     eprintln!("warning: {w}");
//! }
//! let model = input.model;
//! # Ok::<(), fmpm_nairn::ReadError>(())
//! ```
//!
//! Every error names the file, line, column, element and attribute and says what was expected
//! ([`ReadError`]). Unknown elements and attributes are errors; NairnMPM commands the engine
//! cannot run yet are errors that start with `not supported yet:`; commands that are accepted
//! but ignored add a warning. `<Header>` and `<Mesh>` are read first (units and the grid are
//! needed everywhere), then the other sections in file order; material names are resolved at
//! the end, since `<Material>` follows `<MaterialPoints>`.
//!
//! ## Units
//!
//! | quantity | Legacy input | model | factor |
//! |---|---|---|---|
//! | lengths (grid, shapes, BC shapes, `thick`, `tolerance`) | mm (or the element's `units`: m, cm, mm, microns/um, in, ft) | mm | ×1 (×1e3, ×10, ×1, ×1e-3, ×25.4, ×304.8) |
//! | `rho` | g/cm³ | g/mm³ | ×1e-3 |
//! | `E`, `G`, `G1`, `G2`, `K` | MPa | Pa | ×1e6 |
//! | `alpha` | ppm/K | 1/K | ×1e-6 (in every unit system, as NairnMPM) |
//! | `MaxTime`, `TimeStep`, `ArchiveTime`, `GlobalArchiveTime`, `Timing step/max` | s (or `units` ms/msec ×1e-3, us/microsec ×1e-6) | s | as given |
//! | DisBC/LoadBC `time` (start) | ms | s | ×1e-3 |
//! | style-2 slopes, style-3/4 `time` (ω) | per ms | per s | ×1e3 |
//! | LoadBC `load` | N | µN | ×1e6 |
//! | style-6 functions | `t` in ms, `x,y,z` in mm; DisBC → mm/s, LoadBC → N | | `time_scale` 1e3, `length_scale` 1, `value_scale` 1 / 1e6 |
//! | velocities, gravity | mm/s, mm/s² | same | ×1 |
//! | `Damping`, `PDamping` (MPMHeader and Material), `FeedbackDamping`/`PFeedbackDamping` `max` | 1/s | 1/s | ×1 |
//! | `Damping`/`PDamping` `function` | `t` in ms, value 1/s | | `time_scale` 1e3, `value_scale` 1 |
//! | `FeedbackDamping`/`PFeedbackDamping` gain (Q⁻¹) | 1/mm² | 1/mm² | ×1 |
//! | `FeedbackDamping`/`PFeedbackDamping` `target` | `t` in ms, value µJ | nJ | `time_scale` 1e3, `value_scale` 1e3 |
//! | PeriodicXPIC `periodicTime`, AdjustTimeStep `adjustTime` | ms | s | ×1e-3 |
//!
//! With `<ConsistentUnits>` every factor in the table is 1, except that `units` attributes still
//! convert (time to seconds, length to mm, as NairnMPM does, with a warning when the consistent
//! unit differs) and `alpha` is still in ppm/K. Functions of time then get `t` in the consistent
//! time unit (`time_scale` 1): the ms of Legacy units is NairnMPM's "alternative" time unit,
//! which is the consistent one there (spec §1.2 turns off every Legacy scaling).
//!
//! ## Elements and attributes → model
//!
//! | XML | model |
//! |---|---|
//! | `Header/Analysis` 10, 11, 12, 13 | [`Model::analysis`](fmpm::Model::analysis) (FEA types rejected) |
//! | `Header/Description` | [`Model::description`](fmpm::Model::description) (trimmed) |
//! | `Header/ConsistentUnits length mass time` | unit factors; [`Model::output_units`](fmpm::Model::output_units) `Consistent("mm-g-s")` (else `Legacy`) |
//! | `MPMHeader/MaxTime`, `Timing max` | `timing.max_time` |
//! | `MPMHeader/TimeStep`, `Timing step` | `timing.time_step` |
//! | `MPMHeader/TimeFactor`, `Timing CFL` | `timing.cfl_factor` |
//! | `MPMHeader/TransTimeFactor`, `Timing TransCFL` | `timing.transport_factor` (0 < F < 1; no effect until fmpm has transport) |
//! | `MPMHeader/RestartScaling CFL` | `timing.restart` [`RestartScaling`](fmpm::model::RestartScaling): `scaling` = the text s as given (signed; a warning when \|s\| ≤ 1e-6, which is off, or \|s\| > 1, which becomes 0.5), `cfl` = φ > 0 (default 0.5); needs USL± (`MPMMethod` 3), else the engine stops before step 1 |
//! | `MPMHeader/ArchiveTime` | [`Model::archive_time`](fmpm::Model::archive_time) |
//! | `MPMHeader/ArchiveRoot` | [`Model::archive_root`](fmpm::Model::archive_root) |
//! | `MPMHeader/GlobalArchiveTime` | `global_archive.interval` |
//! | `MPMHeader/GlobalArchive type mat matname pt` | `global_archive.quantities`: types Kinetic/Strain/Work Energy, Grid Kinetic Energy, velx.., sxx.., exx.., dispx.., reactionx.., alpha, palpha; `mat` 1-based → `Material(mat−1)`, `mat=0` → `All`, `matname` wins; reactions: `mat=ID` → `BcId`; `pt="x,y[,z]"` → `NearestParticle` |
//! | `MPMHeader/MPMArchiveOrder`, `CrackArchiveOrder`, `MPMArchive` | accepted; output selection only |
//! | `MPMHeader/MatlPtsPerElement` | [`Model::points_per_cell`](fmpm::Model::points_per_cell) |
//! | `MPMHeader/GIMP type` | `method.shape`: none/uGIMP/GIMP/1 → `UGimp`, Classic/Dirac/0 → `Classic`, B2SPLINE/6, B2GIMP/5, lCPDI/CPDI/2 → `LCpdi`, qCPDI/3 → `QCpdi`, B2CPDI/7 → `B2Cpdi` (names case-insensitive); no `<GIMP>` → `Classic` |
//! | `MPMHeader/CPDIrcrit` (cell units) | `method.cpdi_rcrit`: a value ≥ 0 → `Some` (the engine rejects 0), negative → `None` (NairnMPM's off) |
//! | `MPMHeader/MPMMethod` 0, 2, 3 + `SkipPostExtrapolation` | `method.strain_update`: `Usf`, `UsavgPlus`/`UsavgMinus`, `UslPlus`/`UslMinus` |
//! | `MPMHeader/DefGradTerms` | `method.def_grad_terms` |
//! | `MPMHeader/TrackParticleSpin` (the "+PS" analyses) | `method.track_velocity_gradient` |
//! | `MPMHeader/Damping`, `PDamping` (a number) | `method.damping.grid`, `.particle` |
//! | `MPMHeader/Damping function`, `PDamping function` (of t; the number is then ignored and may be empty) | `damping.grid_function`, `.particle_function` ([`TimeFunction`](fmpm::model::TimeFunction)); the constant is 0 |
//! | `MPMHeader/FeedbackDamping target max` (gain as text), `PFeedbackDamping` | `damping.grid_feedback`, `.particle_feedback` ([`FeedbackDamping`](fmpm::model::FeedbackDamping) `gain`, `target` (none = 0), `max_alpha` (> 0; none = uncapped)) |
//! | `Material/PDamping` (a constant; no `function`) | `damping.material_particle` `(material index, α)`, the index counting `<Material>`s from 0 |
//! | `MPMHeader/LeaveLimit` | [`Model::leave_limit`](fmpm::Model::leave_limit) `Count` |
//! | `Mesh/Grid xmin..zmax thickness units` | [`Model::grid`](fmpm::Model::grid) axes (reversed limits swapped) and `thickness` (default 1; ignored in 3D) |
//! | `Grid/Horiz`, `Vert`, `Depth` `nx/ny/nz` or `cellsize`, `symmin`, `symmax` | `AxisSpec::cells` `Count`/`Size`, `symmetry_min`, `symmetry_max` |
//! | `Grid/AreaOfInterest x1 x2 nx y1 y2 ny [z1 z2 nz]` (in the Grid's `units`; one or more make the grid tartan) | [`GridSpec::areas`](fmpm::model::GridSpec::areas) ([`AreaOfInterest`](fmpm::model::AreaOfInterest) of one [`AoiRange`](fmpm::model::AoiRange) per axis); the Grid limits become the object limits and `nx/ny/nz`/`cellsize` on the axes are ignored (a warning) |
//! | `Horiz rx`, `Vert ry`, `Depth rz`; `style` 0/1 | `AxisSpec::ratio` (none or ≤ 1: golden ratio on x, x's ratio on y and z), `AxisSpec::style` [`CellGrowth`](fmpm::model::CellGrowth) `Geometric`/`Linear` (none: geometric on x, x's style on y and z); used only on a tartan grid |
//! | `Grid/Border xmin xmax ymin ymax [zmin zmax]` (integers ≥ 0) | [`GridSpec::border`](fmpm::model::GridSpec::border) (default 1 per side; ignored with a warning on a regular grid) |
//! | `MaterialPoints/Body mat matname angle thick vx vy vz temp` | `MaterialRegion::Body`: `material` (0-based; `matname` wins), `angle`, `thickness`, `velocity`, `temperature` |
//! | `Body/vel0X`, `vel0Y`, `vel0Z` (functions of x, y, z) | `Body::velocity_functions` |
//! | `Body/MatlPtsPerElement` | `Body::points_per_cell` (when it differs from the model's) |
//! | `Body/Rect`, `Oval`, `Polygon/pt`, `Box`, `Sphere`, `Cylinder axis radius`, with child shapes as cut-outs | `BodyShape::Region` ([`Geometry`](fmpm::model::Geometry)`::Rect`, ...; `Region::cutouts`) |
//! | `Body/PointList/pt x y z` | `BodyShape::Points` |
//! | `MaterialPoints/Hole` with shapes | `MaterialRegion::Hole` |
//! | shape coordinates `min`, `max`, `max+2`, `min-1` | user grid limits ± k × smallest cell side |
//! | `Material Type="1" Name` with `rho E nu G alpha` | `MaterialSpec::LinearElastic` (any two of E, nu, G; `alpha` default 40) |
//! | `Material Type="8" Name` with `rho G1 G2 K` or `rho E nu`, `UJOption alpha` | `MaterialSpec::MooneyRivlin` (G1 = E/(2(1+ν)) − G2, K = E/(3(1−2ν)); `alpha` default 0) |
//! | `GridBCs/BCLine x1 y1 x2 y2 tolerance` | `NodeSelector::Region(Geometry::Line)` (tolerance default 0.1 × smallest cell, `*k` = k cells) |
//! | `GridBCs/LdRect`, `BCBox` | `NodeSelector::Region(Geometry::Rect / Box)` |
//! | `DisBC dir style vel/disp time/ftime function id` | [`VelocityBc`](fmpm::model::VelocityBc) with [`BcStyle`](fmpm::model::BcStyle) 1, 2, 3, 4, 6 |
//! | `ParticleBCs/LdRect`, `BCBox`, `BCLine` with `LoadBC dir style load time function`, `net`, `perParticle` | [`ParticleLoad`](fmpm::model::ParticleLoad) (`net` applies to the loads after it) |
//! | `Gravity/BodyXForce`, `BodyYForce`, `BodyZForce` | [`Model::gravity`](fmpm::Model::gravity) |
//! | `CustomTasks/Schedule name='PeriodicXPIC'` with `Parameter name=` `FMPMOrder` or `XPICOrder` (exactly one ≥ 1), `periodicSteps`, `periodicCFL`, `periodicTime`, `verbose` | [`Model::custom_tasks`](fmpm::Model::custom_tasks) [`CustomTask::PeriodicXpic`](fmpm::model::CustomTask::PeriodicXpic): `update` `Fmpm`/`Xpic { order }`; `schedule` `Steps(n)` if periodicSteps > 0, else `Cfl` if periodicCFL > 0, else `Time` if periodicTime > 0, else an error; `verbose` ≠ 0. Integers are read as C's `%d` ("2.7" → 2, with a warning) |
//! | PeriodicXPIC `DynamicConverge`, `periodicSteps/Time/CFL` + `Conduction` or `Diffusion#` | validated as numbers, not stored; a warning (transport FMPM takes effect once fmpm has transport) |
//! | `CustomTasks/Schedule name='AdjustTimeStep'` (at most one) with `Parameter name=` `adjustTime`, `maxIncrease`, `velocityCFL`, `verbose` | [`CustomTask::AdjustTimeStep`](fmpm::model::CustomTask::AdjustTimeStep) ([`AdjustTimeStep`](fmpm::model::AdjustTimeStep)): `interval` = adjustTime if ≥ 0 (else at particle-archive steps), `max_increase` = maxIncrease if > 0, `velocity_cfl` = velocityCFL if > 0, `report_ratio` = none for verbose ≤ 0.99, 2 below 1.01, else verbose |
//! | AdjustTimeStep `checkTransportTimeStep` | read as an integer, not stored; a warning (no transport time step yet) |
//!
//! Rejected as "not supported yet" (among others): Finite GIMP,
//! the removed `PIC` damping attribute and `<XPIC>` (schedule the PeriodicXPIC custom task
//! instead), every custom task other than PeriodicXPIC and AdjustTimeStep, a second PeriodicXPIC
//! task, skewed and
//! silent BCs, temperature/concentration BCs and fluxes, traction BCs, heat
//! conduction (`<Thermal>`), diffusion, cracks, multimaterial mode, explicit meshes,
//! material types other than 1 and 8, rotated and image bodies.

#![warn(missing_docs)]
#![deny(rustdoc::broken_intra_doc_links)]

mod bcs;
mod bodies;
mod coords;
mod damping;
mod error;
mod header;
mod materials;
mod mesh;
mod reader;
mod shapes;
mod tasks;
mod units;
mod xml;

pub use error::ReadError;

/// A model read from a NairnMPM input file, with the reader's warnings.
#[derive(Debug, Clone)]
pub struct NairnInput {
    /// The model, in consistent mm-g-s units (or the input's consistent units).
    pub model: fmpm::Model,
    /// Commands accepted but ignored, or accepted with a caveat, as `file:line:col: <el>: text`.
    pub warnings: Vec<String>,
}

/// Reads a NairnMPM XML file; I/O errors become a [`ReadError`] with line 0.
pub fn read_file(path: &std::path::Path) -> Result<NairnInput, ReadError> {
    let file = path.display().to_string();
    let xml = std::fs::read_to_string(path)
        .map_err(|e| ReadError::without_position(&file, format!("cannot read the file: {e}")))?;
    read_str(&xml, &file)
}

/// Reads NairnMPM XML text; `file_name` is used in messages.
pub fn read_str(xml: &str, file_name: &str) -> Result<NairnInput, ReadError> {
    reader::read(xml, file_name)
}
