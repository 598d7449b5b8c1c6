//! The frame FE model inside haulsim: the scenario's frame file (`[frame] file`, or the
//! built-in 6x4 frame) solved by `haulsim-frame` for the inertia-relief unit-load cases of
//! its load channels, and turned into the location table `run` and `fatigue` consume
//! (normal and shear coefficients, the S-N detail of each recovery point); the report of
//! `haulsim frame` (mass and CG against the 11-DOF truck, modes, worst unit-load stress per
//! region and channel) and the drawings.
//!
//! Axes: the frame file's (x rearwards from the front axle, y left, z up from the side-rail
//! centroid) [m]; the location table and `damage.csv` of a frame run use them too.

use std::path::{Path, PathBuf};

use serde::Serialize;

use crate::error::{Error, Result};
use crate::frame_check::{
    BUILTIN_FRAME_6X4, BUILTIN_FRAME_ORIGIN, FrameFile, MassCheck, MassProperties,
};
use crate::frame_plot::{FrameDrawing, LifePoint, Segment};
use crate::life::LocationLife;
use crate::scenario::torsion_name;
use crate::stress::{Location, LocationTable};

/// The mass-property tolerance of a frame against the 11-DOF truck above which `haulsim
/// frame` and `run` warn [-] (5 %).
pub const MASS_WARN_TOL: f64 = 0.05;

/// Modes of the frame computed for the report [-].
pub const REPORT_MODES: usize = 12;

/// A frame mode below this factor times the highest load frequency makes quasi-static
/// superposition doubtful [-].
pub const MODE_MARGIN: f64 = 3.0;

/// A frame file's text and where it came from.
#[derive(Debug, Clone)]
pub struct FrameSource {
    /// The TOML text.
    pub text: String,
    /// Its name in messages (the path, or [`BUILTIN_FRAME_ORIGIN`]).
    pub origin: String,
    /// The file, `None` for the built-in frame.
    pub path: Option<PathBuf>,
}

impl FrameSource {
    /// The frame file `file` (read, at most [`crate::bounded::MAX_TABLE_BYTES`]), or the
    /// built-in 6x4 frame.
    pub fn of(file: Option<&Path>) -> Result<FrameSource> {
        match file {
            None => Ok(FrameSource {
                text: BUILTIN_FRAME_6X4.to_string(),
                origin: BUILTIN_FRAME_ORIGIN.to_string(),
                path: None,
            }),
            Some(p) => Ok(FrameSource {
                text: crate::input::read_text(
                    p,
                    crate::bounded::MAX_TABLE_BYTES,
                    "a frame file",
                    "",
                )?,
                origin: p.display().to_string(),
                path: Some(p.to_path_buf()),
            }),
        }
    }

    fn err_path(&self) -> PathBuf {
        self.path
            .clone()
            .unwrap_or_else(|| PathBuf::from(&self.origin))
    }

    /// A frame-crate error as an input error naming the file (a frame that cannot be parsed
    /// or solved is bad input).
    pub fn error(&self, e: frame::Error) -> Error {
        match e {
            frame::Error::Io { path, source } => Error::Read { path, source },
            frame::Error::Parse { message, .. } => Error::input(self.err_path(), message),
            frame::Error::Input { item, message } => {
                // The crate prefixes the item with the file name; the path says it already.
                let item = item
                    .strip_prefix(&format!("{}: ", self.origin))
                    .unwrap_or(&item)
                    .to_string();
                Error::input(self.err_path(), format!("{item}: {message}"))
            }
            frame::Error::Solve(m) => Error::input(self.err_path(), m),
        }
    }

    /// The FE model with the given torsion theory.
    pub fn model(&self, torsion: frame::Torsion) -> Result<frame::Model> {
        let mut m =
            frame::Model::from_toml_str(&self.text, &self.origin).map_err(|e| self.error(e))?;
        m.options.torsion = torsion;
        Ok(m)
    }

    /// haulsim's reader of the same file (mass check and drawings).
    pub fn file(&self) -> Result<FrameFile> {
        FrameFile::parse(&self.text, &self.origin)
            .map_err(|e| Error::input(self.err_path(), e.to_string()))
    }

    /// The rigid-body mass properties of the frame.
    pub fn mass_properties(&self) -> Result<MassProperties> {
        // The FE crate's checks first: their messages name the item.
        frame::Model::from_toml_str(&self.text, &self.origin).map_err(|e| self.error(e))?;
        Ok(MassProperties::of(&self.file()?))
    }
}

/// A solved frame: the structure, its unit-load cases and stress-influence table.
#[derive(Debug)]
pub struct FrameAnalysis {
    /// Where the frame came from.
    pub source: FrameSource,
    /// The torsion theory it was solved with.
    pub torsion: frame::Torsion,
    /// The assembled structure.
    pub structure: frame::Structure,
    /// One inertia-relief case per load channel.
    pub unit: frame::ReliefCases,
    /// Stress-influence coefficients at every recovery point.
    pub stress: frame::StressTable,
}

impl FrameAnalysis {
    /// Parses, checks and solves the frame: every load channel must be a load of the truck
    /// model (`<CH>_N` of [`crate::LOAD_COLUMNS`]) and at least one member must carry
    /// recovery points.
    pub fn new(source: FrameSource, torsion: frame::Torsion) -> Result<FrameAnalysis> {
        let model = source.model(torsion)?;
        for ch in &model.channels {
            let col = format!("{ch}_N");
            if !crate::LOAD_COLUMNS.contains(&col.as_str()) {
                let loads: Vec<&str> = crate::LOAD_COLUMNS
                    .iter()
                    .filter_map(|c| c.strip_suffix("_N"))
                    .collect();
                return Err(Error::input(
                    source.err_path(),
                    format!(
                        "load channel \"{ch}\": not a load of the truck model; expected one of {}",
                        loads.join(", ")
                    ),
                ));
            }
        }
        let structure = frame::Structure::new(&model).map_err(|e| source.error(e))?;
        let unit = structure.unit_cases().map_err(|e| source.error(e))?;
        let stress = frame::StressTable::new(&structure, &unit.cases);
        if stress.locations.is_empty() {
            return Err(Error::input(
                source.err_path(),
                "no member has stress-recovery points (every section is `general` without `points`): nothing to assess",
            ));
        }
        Ok(FrameAnalysis {
            source,
            torsion,
            structure,
            unit,
            stress,
        })
    }

    /// A name for messages and `summary.json`.
    pub fn describe(&self) -> String {
        format!(
            "frame FE model {} ({} torsion, {} elements, {} recovery points)",
            self.source.origin,
            torsion_name(self.torsion),
            self.structure.elements.len(),
            self.stress.locations.len()
        )
    }

    /// The location table: normal and shear coefficients per channel, the member's region
    /// and S-N detail, positions in frame axes.
    pub fn location_table(&self) -> LocationTable {
        LocationTable {
            channels: self.stress.channels.clone(),
            locations: self
                .stress
                .locations
                .iter()
                .map(|l| Location {
                    name: l.id.clone(),
                    region: l.region.clone(),
                    x: l.pos[0],
                    y: l.pos[1],
                    z: l.pos[2],
                    coeff: l.normal.clone(),
                    shear: l.shear.clone(),
                    detail: l.detail.clone(),
                })
                .collect(),
            source: self.describe(),
        }
    }

    /// The elements as drawing segments, all lives NaN; a member is assessed when its
    /// section has recovery points.
    pub fn drawing(&self, title: &str) -> FrameDrawing {
        let m = &self.structure.model;
        let segments = self
            .structure
            .elements
            .iter()
            .map(|el| Segment {
                a: el.ends[0],
                b: el.ends[1],
                region: m.members[el.member].region.clone(),
                assessed: !m.member_props(el.member).points.is_empty(),
                life_km: f64::NAN,
            })
            .collect();
        // The balance-shaft area: the x of the first load point of an FSC channel, else the
        // frame's middle.
        let zoom_x = m
            .loads
            .iter()
            .find(|l| m.channels.get(l.channel).is_some_and(|c| c == "FSC"))
            .map(|l| m.nodes[l.node].pos[0])
            .unwrap_or_else(|| {
                let xs = m.nodes.iter().map(|n| n.pos[0]);
                let (lo, hi) = xs.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), x| {
                    (a.min(x), b.max(x))
                });
                0.5 * (lo + hi)
            });
        FrameDrawing {
            title: title.to_string(),
            segments,
            points: Vec::new(),
            top_view_max_z: 0.2,
            zoom_x,
            zoom_half_length: 0.85,
            zoom_name: "balance-shaft area".to_string(),
        }
    }

    /// [`FrameAnalysis::drawing`] with the lives of a run: every element coloured by its
    /// worst recovery point (locations are named `member/element/end/point`).
    pub fn life_drawing(&self, title: &str, lives: &[LocationLife]) -> FrameDrawing {
        let mut d = self.drawing(title);
        let m = &self.structure.model;
        // Element index of each (member, element) pair.
        let mut first = std::collections::HashMap::new();
        for (i, el) in self.structure.elements.iter().enumerate() {
            first.insert((m.members[el.member].id.as_str(), el.index), i);
        }
        for l in lives {
            let mut parts = l.location.rsplitn(4, '/');
            let (_point, _end, element, member) =
                (parts.next(), parts.next(), parts.next(), parts.next());
            let (Some(member), Some(Ok(element))) = (member, element.map(str::parse::<usize>))
            else {
                continue;
            };
            if let Some(&i) = first.get(&(member, element)) {
                let s = &mut d.segments[i];
                s.life_km = if s.life_km.is_nan() {
                    l.life_km
                } else {
                    s.life_km.min(l.life_km)
                };
            }
            d.points.push(LifePoint {
                name: l.location.clone(),
                region: l.region.clone(),
                pos: [l.x_m, l.y_m, l.z_m],
                life_km: l.life_km,
            });
        }
        d
    }

    /// The frame's mass properties beside the truck's (`None` when haulsim's reader of the
    /// frame file cannot read it, e.g. rigid offsets).
    pub fn mass_check(&self, v: &vehicle::VehicleParams) -> Option<MassCheck> {
        self.source
            .file()
            .ok()
            .map(|f| MassCheck::new(MassProperties::of(&f), v))
    }

    /// The worst unit-load stress per region and channel: the largest |normal| and |shear|
    /// coefficient of the region's recovery points [Pa/N], with the location.
    pub fn worst_unit_stress(&self) -> Vec<RegionStress> {
        let mut out: Vec<RegionStress> = Vec::new();
        let nc = self.stress.channels.len();
        for l in &self.stress.locations {
            let r = match out.iter().position(|r| r.region == l.region) {
                Some(i) => &mut out[i],
                None => {
                    out.push(RegionStress {
                        region: l.region.clone(),
                        normal: vec![(0.0, String::new()); nc],
                        shear: vec![(0.0, String::new()); nc],
                    });
                    out.last_mut().expect("pushed")
                }
            };
            for j in 0..nc {
                if l.normal[j].abs() > r.normal[j].0.abs() {
                    r.normal[j] = (l.normal[j], l.id.clone());
                }
                if l.shear[j].abs() > r.shear[j].0.abs() {
                    r.shear[j] = (l.shear[j], l.id.clone());
                }
            }
        }
        out
    }

    /// The twist stiffness of the frame: torque per unit relative twist of the front and
    /// rear ends, from the unit cases of the left and right front spring channels (an
    /// antisymmetric pair `FSA = -FSB` at the front, relieved by the inertia of the frame)
    /// [N m/rad]; `None` without both channels.
    pub fn twist_stiffness(&self) -> Option<f64> {
        let m = &self.structure.model;
        let ia = m.channels.iter().position(|c| c == "FSA")?;
        let ib = m.channels.iter().position(|c| c == "FSB")?;
        // Lever of the pair: the lateral distance of the two channels' load points.
        let y_of = |ch: usize| {
            let pts: Vec<f64> = m
                .loads
                .iter()
                .filter(|l| l.channel == ch)
                .map(|l| m.nodes[l.node].pos[1])
                .collect();
            pts.iter().sum::<f64>() / pts.len().max(1) as f64
        };
        let lever = (y_of(ia) - y_of(ib)).abs();
        if lever <= 0.0 {
            return None;
        }
        // Roll rotation rx of the frame's front-most and rear-most user nodes on the rails,
        // taken as the mean rx of the user nodes within 5 cm of the extreme x.
        let xs: Vec<f64> = m.nodes.iter().map(|n| n.pos[0]).collect();
        let (lo, hi) = xs
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        let (a, b) = (&self.unit.cases[ia], &self.unit.cases[ib]);
        let rx = |x0: f64| {
            let idx: Vec<usize> = (0..m.nodes.len())
                .filter(|&i| (m.nodes[i].pos[0] - x0).abs() < 0.05)
                .collect();
            let s: f64 = idx
                .iter()
                .map(|&i| a.displacements[i][3] - b.displacements[i][3])
                .sum();
            s / idx.len().max(1) as f64
        };
        let twist = (rx(lo) - rx(hi)).abs();
        // Torque of the pair FSA = +1, FSB = -1 N: lever x 1 N.
        (twist > 0.0).then(|| lever / twist)
    }
}

/// The worst unit-load stress of a region, per channel: (coefficient [Pa/N], location).
#[derive(Debug, Clone, Serialize)]
pub struct RegionStress {
    /// Region name.
    pub region: String,
    /// Largest |normal stress| per unit load, signed, per channel, with its location.
    pub normal: Vec<(f64, String)>,
    /// Largest |shear stress| per unit load, signed, per channel, with its location.
    pub shear: Vec<(f64, String)>,
}

/// What `haulsim frame` prints: the frame against the truck, its modes and unit-load
/// stresses.
#[derive(Debug)]
pub struct FrameReport {
    /// The solved frame.
    pub analysis: FrameAnalysis,
    /// Mass and CG against the 11-DOF truck (`None`: the frame file has rigid offsets,
    /// which haulsim's mass reader does not take).
    pub mass: Option<MassCheck>,
    /// The lowest elastic modes.
    pub modes: frame::Modes,
    /// The highest natural frequency of the 11-DOF truck, the top of the loads' significant
    /// content [Hz].
    pub load_frequency_hz: f64,
    /// Worst unit-load stress per region and channel.
    pub regions: Vec<RegionStress>,
    /// Warnings (mass properties more than 5 % off, modes within 3x the load frequency).
    pub warnings: Vec<String>,
}

impl FrameReport {
    /// Solves the scenario's frame and compares it with the scenario's truck.
    pub fn new(scn: &crate::Scenario, model: &vehicle::TruckModel) -> Result<FrameReport> {
        let src = FrameSource::of(scn.frame.file.as_deref())?;
        let analysis = FrameAnalysis::new(src, scn.frame.torsion)?;
        let mass = analysis.mass_check(&scn.vehicle);
        let modes = analysis
            .structure
            .modes(REPORT_MODES)
            .map_err(|e| analysis.source.error(e))?;
        let load_frequency_hz = model
            .modes()
            .iter()
            .filter(|m| m.damping_ratio < 1.0)
            .map(|m| m.frequency_hz)
            .fold(0.0, f64::max);
        let mut warnings = Vec::new();
        if let Some(m) = &mass {
            for r in m.outside(MASS_WARN_TOL) {
                warnings.push(format!(
                    "frame {}: {} {:.4} {} against the truck's {:.4} ({:+.1} %, more than {} %): the inertia relief of the unit loads and the truck that made the loads are not the same rigid body ([vehicle] from_frame = true takes the frame's values)",
                    analysis.source.origin,
                    r.quantity,
                    r.frame,
                    r.unit,
                    r.vehicle,
                    100.0 * r.rel_diff,
                    100.0 * MASS_WARN_TOL
                ));
            }
        }
        if let Some(first) = modes.modes.first()
            && first.frequency_hz < MODE_MARGIN * load_frequency_hz
        {
            warnings.push(format!(
                "the frame's first mode ({:.2} Hz, {}) lies within {MODE_MARGIN}x the highest truck mode ({:.2} Hz): the loads excite it and quasi-static unit-load superposition is no longer safe",
                first.frequency_hz,
                first.class.name(),
                load_frequency_hz
            ));
        }
        let regions = analysis.worst_unit_stress();
        Ok(FrameReport {
            analysis,
            mass,
            modes,
            load_frequency_hz,
            regions,
            warnings,
        })
    }

    /// The JSON export of the spec (`nodes, members, sections, masses, modes_hz, cases`).
    pub fn to_json(&self) -> String {
        frame::Export::new(
            &self.analysis.structure,
            &self.analysis.unit.cases,
            Some(&self.modes),
        )
        .to_json()
    }
}

impl std::fmt::Display for FrameReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let a = &self.analysis;
        let s = &a.structure;
        writeln!(
            f,
            "{}: {} members, {} elements, {} DOFs ({} warping), {} load channels, {} recovery points; largest reaction of the inertia relief {:.1e} N",
            a.describe(),
            s.model.members.len(),
            s.elements.len(),
            s.n_dofs(),
            s.n_warping,
            s.model.channels.len(),
            a.stress.locations.len(),
            a.unit.max_reaction
        )?;
        match &self.mass {
            Some(m) => {
                writeln!(f, "\nmass and CG, frame against the 11-DOF truck:")?;
                write!(f, "{m}")?;
            }
            None => writeln!(
                f,
                "\nmass check: not available (the frame file has rigid offsets)"
            )?,
        }
        if let Some(t) = a.twist_stiffness() {
            writeln!(
                f,
                "twist stiffness (front spring pair against the frame's inertia, end to end): {:.1} kN m/deg",
                t * std::f64::consts::PI / 180.0 / 1e3
            )?;
        }
        writeln!(
            f,
            "\nfree-free modes (lumped mass, rigid modes excluded); highest truck mode {:.2} Hz, x{MODE_MARGIN} = {:.2} Hz:",
            self.load_frequency_hz,
            MODE_MARGIN * self.load_frequency_hz
        )?;
        writeln!(
            f,
            "{:>3} {:>9}  {:<18} {:>8} {:>8} {:>8} {:>8}",
            "#", "f [Hz]", "type", "torsion", "vertical", "lateral", "other"
        )?;
        for (i, m) in self.modes.modes.iter().enumerate() {
            writeln!(
                f,
                "{:>3} {:>9.3}  {:<18} {:>8.2} {:>8.2} {:>8.2} {:>8.2}",
                i + 1,
                m.frequency_hz,
                m.class.name(),
                m.shares.torsion,
                m.shares.vertical,
                m.shares.lateral,
                m.shares.other
            )?;
        }
        let ch = &a.stress.channels;
        writeln!(
            f,
            "\nworst unit-load stress per region [kPa/N = MPa per kN], normal / shear:"
        )?;
        write!(f, "{:<34}", "region")?;
        for c in ch {
            write!(f, " {:>15}", c)?;
        }
        writeln!(f)?;
        for r in &self.regions {
            write!(f, "{:<34}", r.region)?;
            for j in 0..ch.len() {
                write!(
                    f,
                    " {:>7.3}/{:<7.3}",
                    r.normal[j].0 / 1e3,
                    r.shear[j].0 / 1e3
                )?;
            }
            writeln!(f)?;
        }
        // The warnings are not part of the text: the command prints them on stderr.
        Ok(())
    }
}
