//! The built-in 6x4 dump-truck frame file and a check of its mass model against the 11-DOF
//! truck.
//!
//! [`BUILTIN_FRAME_6X4`] is `crates/haulsim/data/frame_6x4.toml`, the frame the FE crate
//! (`haulsim-frame`) reads: two C-channel side rails with inner liners, six crossmembers, the
//! engine support beam, the dump-body subframe with its U-bolt joints and main-sub frame
//! connecting plates, front spring hangers and balance-shaft brackets, the lumped masses of
//! the cab, engine, body, tanks and suspension parts, and where the six load channels act.
//! Its sources and assumptions are in `crates/haulsim/data/SOURCE.md`.
//!
//! [`FrameFile`] is a small reader of that format (the keys of the FE crate's schema; unknown
//! keys are errors) that gives what the mass check and the life plots need without the FE
//! crate: nodes, members with their regions and section areas, masses, loads.
//! [`MassProperties::of`] computes the rigid-body mass properties the inertia relief of a
//! free-free FE model sees (member self-mass `ρ A L` half to each end node, lumped masses and
//! their rotary inertias), and [`MassCheck`] sets them beside the 11-DOF truck's sprung mass,
//! CG, pitch and roll inertia.
//!
//! Axes of the frame file: x rearwards from the front axle, y to the left, z up from the
//! side-rail centroid [m]. The 11-DOF truck's CG is `a` behind the front axle.

use std::collections::HashMap;
use std::fmt;

use serde::Deserialize;
use thiserror::Error;
use vehicle::VehicleParams;

/// The built-in frame file (TOML text).
pub const BUILTIN_FRAME_6X4: &str = include_str!("../data/frame_6x4.toml");

/// How the built-in frame file is named in messages.
pub const BUILTIN_FRAME_ORIGIN: &str = "built-in frame_6x4.toml";

/// A problem with a frame file.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FrameFileError {
    /// Not valid TOML, or a key the format does not have.
    #[error("{origin}: {message}")]
    Syntax {
        /// Where the file came from.
        origin: String,
        /// The parser's message (with line and column).
        message: String,
    },
    /// An item refers to something that does not exist or has an unusable value.
    #[error("{origin}: {item}: {message}")]
    Item {
        /// Where the file came from.
        origin: String,
        /// The item (`member "rail_L_00"`, `section "rail"`, ...).
        item: String,
        /// What is wrong.
        message: String,
    },
}

/// `[material]`.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Material {
    /// Young's modulus [Pa].
    #[serde(rename = "E")]
    pub e: f64,
    /// Shear modulus [Pa].
    #[serde(rename = "G")]
    pub g: f64,
    /// Density [kg/m^3].
    pub density: f64,
}

/// A stress-recovery point of a `general` section (read, not used here).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SectionPoint {
    /// Name.
    pub name: String,
    /// Local y from the centroid [m].
    pub y: f64,
    /// Local z from the centroid [m].
    pub z: f64,
    /// Sectorial coordinate [m^2].
    pub omega: Option<f64>,
    /// Shear stress per unit Vy [1/m^2].
    pub tau_vy: Option<f64>,
    /// Shear stress per unit Vz [1/m^2].
    pub tau_vz: Option<f64>,
    /// Shear stress per unit torque [1/m^3].
    pub tau_t: Option<f64>,
}

/// `[[section]]` (a flat table; the keys that apply depend on `shape`).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Section {
    /// Unique name.
    pub name: String,
    /// `channel`, `box`, `tube`, `i` or `general`.
    pub shape: String,
    /// Outer height [m].
    pub h: Option<f64>,
    /// Outer width [m].
    pub b: Option<f64>,
    /// Wall thickness [m] (box, tube).
    pub t: Option<f64>,
    /// Outer diameter [m] (tube).
    pub d: Option<f64>,
    /// Web thickness [m].
    pub t_web: Option<f64>,
    /// Flange thickness [m].
    pub t_flange: Option<f64>,
    /// Inner liner outer height [m] (channel).
    pub liner_h: Option<f64>,
    /// Inner liner flange width [m] (channel).
    pub liner_b: Option<f64>,
    /// Inner liner thickness [m] (channel).
    pub liner_t: Option<f64>,
    /// Area [m^2] (general).
    #[serde(rename = "A")]
    pub area: Option<f64>,
    /// Second moment about local y [m^4] (general).
    #[serde(rename = "Iy")]
    pub iy: Option<f64>,
    /// Second moment about local z [m^4] (general).
    #[serde(rename = "Iz")]
    pub iz: Option<f64>,
    /// Torsion constant [m^4] (general).
    #[serde(rename = "J")]
    pub j: Option<f64>,
    /// Warping constant [m^6] (general).
    #[serde(rename = "Cw")]
    pub cw: Option<f64>,
    /// Shear centre y from the centroid [m] (general).
    pub ys: Option<f64>,
    /// Shear centre z from the centroid [m] (general).
    pub zs: Option<f64>,
    /// Shear area along y [m^2] (general).
    #[serde(rename = "Asy")]
    pub asy: Option<f64>,
    /// Shear area along z [m^2] (general).
    #[serde(rename = "Asz")]
    pub asz: Option<f64>,
    /// Stress-recovery points (general); none: the section is not assessed.
    pub points: Option<Vec<SectionPoint>>,
}

/// `[[node]]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Node {
    /// Unique id.
    pub id: String,
    /// x rearwards from the front axle [m].
    pub x: f64,
    /// y to the left [m].
    pub y: f64,
    /// z up [m].
    pub z: f64,
    /// Warping condition at the joint (read, not used here).
    pub warping: Option<String>,
}

/// `[[member]]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Member {
    /// Unique id.
    pub id: String,
    /// Start node id.
    pub from: String,
    /// End node id.
    pub to: String,
    /// Section name.
    pub section: String,
    /// Region (the paper's names: `side rail`, `crossmember 3`, ...).
    #[serde(default)]
    pub region: String,
    /// Direction of the section's local z [-].
    pub up: Option<[f64; 3]>,
    /// Elements per member.
    pub divisions: Option<usize>,
    /// End releases.
    #[serde(default)]
    pub releases: Vec<String>,
    /// S-N detail class name (`fatigue::detail::DetailLibrary`).
    #[serde(default)]
    pub detail: String,
    /// Direction the flanges of a channel point to [-].
    pub opening: Option<[f64; 3]>,
    /// Rigid offset at the start [m] (not supported by this reader).
    pub offset_i: Option<[f64; 3]>,
    /// Rigid offset at the end [m] (not supported by this reader).
    pub offset_j: Option<[f64; 3]>,
    /// Warping condition at the start.
    pub warping_i: Option<String>,
    /// Warping condition at the end.
    pub warping_j: Option<String>,
}

/// `[[mass]]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Mass {
    /// Node id.
    pub node: String,
    /// Mass [kg].
    pub mass: f64,
    /// Rotary inertia about global x, y, z through the node [kg m^2].
    pub inertia: Option<[f64; 3]>,
}

/// `[[load]]`.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Load {
    /// Channel name (`FSA`, ...).
    pub channel: String,
    /// Node id.
    pub node: String,
    /// Direction of a positive load [-].
    pub direction: [f64; 3],
    /// Share of the channel at this node (default 1).
    pub share: Option<f64>,
    /// `force` (default) or `moment`.
    pub kind: Option<String>,
}

/// `[[link]]` (read, not used here).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Link {
    /// Master node.
    pub from: String,
    /// Slave node.
    pub to: String,
    /// Linked DOFs.
    pub dofs: Option<Vec<String>>,
}

/// `[[support]]` (read, not used here).
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Support {
    /// Node id.
    pub node: String,
    /// Fixed DOFs.
    pub dofs: Vec<String>,
}

/// `[options]` (read, not used here).
#[derive(Debug, Clone, PartialEq, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Options {
    /// Torsion model.
    pub torsion: Option<String>,
    /// Shear model.
    pub shear: Option<String>,
    /// Rotary inertia of the members.
    pub torsional_mass: Option<String>,
}

/// A parsed frame file.
#[derive(Debug, Clone, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FrameFile {
    /// Material.
    pub material: Material,
    /// Options.
    #[serde(default)]
    pub options: Options,
    /// Sections.
    #[serde(default, rename = "section")]
    pub sections: Vec<Section>,
    /// Nodes.
    #[serde(default, rename = "node")]
    pub nodes: Vec<Node>,
    /// Members.
    #[serde(default, rename = "member")]
    pub members: Vec<Member>,
    /// Lumped masses.
    #[serde(default, rename = "mass")]
    pub masses: Vec<Mass>,
    /// Load channels.
    #[serde(default, rename = "load")]
    pub loads: Vec<Load>,
    /// Rigid links.
    #[serde(default, rename = "link")]
    pub links: Vec<Link>,
    /// Supports.
    #[serde(default, rename = "support")]
    pub supports: Vec<Support>,
}

impl FrameFile {
    /// Parses and cross-checks a frame file; `origin` names it in messages.
    pub fn parse(text: &str, origin: &str) -> Result<FrameFile, FrameFileError> {
        let f: FrameFile = toml::from_str(text).map_err(|e| FrameFileError::Syntax {
            origin: origin.to_string(),
            message: e.to_string(),
        })?;
        f.check(origin)?;
        Ok(f)
    }

    /// The built-in 6x4 frame.
    pub fn builtin_6x4() -> Result<FrameFile, FrameFileError> {
        Self::parse(BUILTIN_FRAME_6X4, BUILTIN_FRAME_ORIGIN)
    }

    fn check(&self, origin: &str) -> Result<(), FrameFileError> {
        let err = |item: String, message: String| FrameFileError::Item {
            origin: origin.to_string(),
            item,
            message,
        };
        let m = &self.material;
        for (k, v) in [("E", m.e), ("G", m.g), ("density", m.density)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(err("material".into(), format!("`{k}` = {v}: expected > 0")));
            }
        }
        let mut nodes = HashMap::new();
        for n in &self.nodes {
            if ![n.x, n.y, n.z].iter().all(|v| v.is_finite()) {
                return Err(err(
                    format!("node \"{}\"", n.id),
                    "coordinates must be finite".into(),
                ));
            }
            if nodes.insert(n.id.as_str(), ()).is_some() {
                return Err(err(format!("node \"{}\"", n.id), "id repeated".into()));
            }
        }
        let mut sections = HashMap::new();
        for s in &self.sections {
            let a = section_area(s).map_err(|m| err(format!("section \"{}\"", s.name), m))?;
            if sections.insert(s.name.as_str(), a).is_some() {
                return Err(err(
                    format!("section \"{}\"", s.name),
                    "name repeated".into(),
                ));
            }
        }
        let mut members = HashMap::new();
        for mb in &self.members {
            let item = format!("member \"{}\"", mb.id);
            if members.insert(mb.id.as_str(), ()).is_some() {
                return Err(err(item, "id repeated".into()));
            }
            for (k, id) in [("from", &mb.from), ("to", &mb.to)] {
                if !nodes.contains_key(id.as_str()) {
                    return Err(err(item, format!("`{k}` = \"{id}\": no such node")));
                }
            }
            if mb.from == mb.to {
                return Err(err(item, "`from` and `to` are the same node".into()));
            }
            if !sections.contains_key(mb.section.as_str()) {
                return Err(err(
                    item,
                    format!("`section` = \"{}\": no such section", mb.section),
                ));
            }
            if mb.offset_i.is_some() || mb.offset_j.is_some() {
                return Err(err(
                    item,
                    "rigid offsets are not supported by this reader (use the FE crate)".into(),
                ));
            }
        }
        for (k, ms) in self.masses.iter().enumerate() {
            let item = format!("mass #{} (node \"{}\")", k + 1, ms.node);
            if !nodes.contains_key(ms.node.as_str()) {
                return Err(err(item, "no such node".into()));
            }
            let inertia_ok = ms
                .inertia
                .is_none_or(|i| i.iter().all(|v| v.is_finite() && *v >= 0.0));
            if !(ms.mass.is_finite() && ms.mass >= 0.0 && inertia_ok) {
                return Err(err(
                    item,
                    "`mass` and `inertia` must be finite and >= 0".into(),
                ));
            }
        }
        for (k, l) in self.loads.iter().enumerate() {
            let item = format!("load #{} (channel \"{}\")", k + 1, l.channel);
            if !nodes.contains_key(l.node.as_str()) {
                return Err(err(item, format!("`node` = \"{}\": no such node", l.node)));
            }
            let n = norm(l.direction);
            if !(n.is_finite() && n > 0.0 && l.share.unwrap_or(1.0).is_finite()) {
                return Err(err(
                    item,
                    "`direction` must be non-zero, `share` finite".into(),
                ));
            }
        }
        Ok(())
    }

    /// Position of node `id` [m].
    pub fn node_pos(&self, id: &str) -> Option<[f64; 3]> {
        self.nodes
            .iter()
            .find(|n| n.id == id)
            .map(|n| [n.x, n.y, n.z])
    }

    /// The section called `name`.
    pub fn section(&self, name: &str) -> Option<&Section> {
        self.sections.iter().find(|s| s.name == name)
    }

    /// Whether members of this section carry stress-recovery points (are assessed):
    /// every shape with dimensions does; a `general` section only with `points`.
    pub fn section_is_assessed(&self, name: &str) -> bool {
        self.section(name).is_some_and(|s| {
            s.shape != "general" || s.points.as_ref().is_some_and(|p| !p.is_empty())
        })
    }

    /// The load channels in order of first appearance, each with the sum of its shares.
    pub fn channels(&self) -> Vec<(String, f64)> {
        let mut out: Vec<(String, f64)> = Vec::new();
        for l in &self.loads {
            let s = l.share.unwrap_or(1.0);
            match out.iter_mut().find(|(c, _)| *c == l.channel) {
                Some((_, t)) => *t += s,
                None => out.push((l.channel.clone(), s)),
            }
        }
        out
    }
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Cross-section area of a section from its dimensions [m^2] (exact rectangles: the channel
/// web over the full height plus two flanges of `b − t_web`; a liner the same nested inside).
pub fn section_area(s: &Section) -> Result<f64, String> {
    let need = |k: &str, v: Option<f64>| -> Result<f64, String> {
        match v {
            Some(x) if x.is_finite() && x > 0.0 => Ok(x),
            Some(x) => Err(format!("`{k}` = {x}: expected > 0")),
            None => Err(format!("`{k}` is required for shape \"{}\"", s.shape)),
        }
    };
    let a = match s.shape.as_str() {
        "channel" | "i" => {
            let (h, b) = (need("h", s.h)?, need("b", s.b)?);
            let (tw, tf) = (need("t_web", s.t_web)?, need("t_flange", s.t_flange)?);
            if 2.0 * tf >= h || tw >= b {
                return Err("the walls are thicker than the section".into());
            }
            let mut a = if s.shape == "channel" {
                h * tw + 2.0 * (b - tw) * tf
            } else {
                2.0 * b * tf + (h - 2.0 * tf) * tw
            };
            if s.shape == "channel"
                && (s.liner_h.is_some() || s.liner_b.is_some() || s.liner_t.is_some())
            {
                let (lh, lb, lt) = (
                    need("liner_h", s.liner_h)?,
                    need("liner_b", s.liner_b)?,
                    need("liner_t", s.liner_t)?,
                );
                if lh > h - 2.0 * tf + 1e-12 || lb > b - tw + 1e-12 || 2.0 * lt >= lh || lt >= lb {
                    return Err("the liner does not fit inside the channel".into());
                }
                a += lh * lt + 2.0 * (lb - lt) * lt;
            }
            a
        }
        "box" => {
            let (h, b, t) = (need("h", s.h)?, need("b", s.b)?, need("t", s.t)?);
            if 2.0 * t >= h.min(b) {
                return Err("the wall is thicker than half the section".into());
            }
            h * b - (h - 2.0 * t) * (b - 2.0 * t)
        }
        "tube" => {
            let (d, t) = (need("d", s.d)?, need("t", s.t)?);
            if 2.0 * t > d {
                return Err("the wall is thicker than the radius".into());
            }
            let di = d - 2.0 * t;
            std::f64::consts::FRAC_PI_4 * (d * d - di * di)
        }
        "general" => need("A", s.area)?,
        other => {
            return Err(format!(
                "`shape` = \"{other}\": expected channel, box, tube, i or general"
            ));
        }
    };
    Ok(a)
}

/// Rigid-body mass properties of a frame model [SI].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MassProperties {
    /// Total mass [kg].
    pub mass: f64,
    /// Of which the members' own mass `ρ A L` [kg].
    pub self_mass: f64,
    /// Of which the lumped masses [kg].
    pub lumped_mass: f64,
    /// Centre of gravity (x rearwards from the front axle, y left, z up) [m].
    pub cg: [f64; 3],
    /// Inertia tensor about the CG, global axes [kg m^2] (`[i][i]` the moments, off-diagonal
    /// the products `−Σ m x_i x_j`).
    pub inertia: [[f64; 3]; 3],
}

impl MassProperties {
    /// The mass properties of a frame: each member's `ρ A L` half to each end node (as a
    /// lumped-mass FE model carries it), plus the lumped masses with their rotary inertias
    /// (about axes through their node, parallel to the global axes). The members' rotary
    /// inertia about their own axes (`ρ I_p L`, a few kg m² for the whole frame) is left out.
    pub fn of(f: &FrameFile) -> MassProperties {
        let pos: HashMap<&str, [f64; 3]> = f
            .nodes
            .iter()
            .map(|n| (n.id.as_str(), [n.x, n.y, n.z]))
            .collect();
        let area: HashMap<&str, f64> = f
            .sections
            .iter()
            .map(|s| (s.name.as_str(), section_area(s).unwrap_or(0.0)))
            .collect();
        // (mass, position) of every point mass; rotary inertias summed separately.
        let mut pts: Vec<(f64, [f64; 3])> = Vec::new();
        let mut self_mass = 0.0;
        for m in &f.members {
            let (a, b) = (pos[m.from.as_str()], pos[m.to.as_str()]);
            let len = norm([b[0] - a[0], b[1] - a[1], b[2] - a[2]]);
            let mm = f.material.density * area[m.section.as_str()] * len;
            self_mass += mm;
            pts.push((0.5 * mm, a));
            pts.push((0.5 * mm, b));
        }
        let mut lumped = 0.0;
        let mut rot = [0.0; 3];
        for m in &f.masses {
            lumped += m.mass;
            pts.push((m.mass, pos[m.node.as_str()]));
            if let Some(i) = m.inertia {
                for k in 0..3 {
                    rot[k] += i[k];
                }
            }
        }
        let mass: f64 = pts.iter().map(|p| p.0).sum();
        let mut cg = [0.0; 3];
        for (m, p) in &pts {
            for k in 0..3 {
                cg[k] += m * p[k] / mass;
            }
        }
        let mut inertia = [[0.0; 3]; 3];
        for (m, p) in &pts {
            let r = [p[0] - cg[0], p[1] - cg[1], p[2] - cg[2]];
            let r2 = r[0] * r[0] + r[1] * r[1] + r[2] * r[2];
            for i in 0..3 {
                for j in 0..3 {
                    let delta = if i == j { r2 } else { 0.0 };
                    inertia[i][j] += m * (delta - r[i] * r[j]);
                }
            }
        }
        for k in 0..3 {
            inertia[k][k] += rot[k];
        }
        MassProperties {
            mass,
            self_mass,
            lumped_mass: lumped,
            cg,
            inertia,
        }
    }

    /// Roll inertia about the x axis through the CG [kg m^2].
    pub fn roll_inertia(&self) -> f64 {
        self.inertia[0][0]
    }

    /// Pitch inertia about the y axis through the CG [kg m^2].
    pub fn pitch_inertia(&self) -> f64 {
        self.inertia[1][1]
    }

    /// Yaw inertia about the z axis through the CG [kg m^2].
    pub fn yaw_inertia(&self) -> f64 {
        self.inertia[2][2]
    }
}

/// One line of a [`MassCheck`].
#[derive(Debug, Clone, PartialEq)]
pub struct CheckRow {
    /// What is compared.
    pub quantity: &'static str,
    /// Its unit.
    pub unit: &'static str,
    /// The frame model's value.
    pub frame: f64,
    /// The 11-DOF truck's value.
    pub vehicle: f64,
    /// `frame / vehicle − 1` [-] (for the CG: difference over the wheelbase to the balance
    /// shaft, `a + b`).
    pub rel_diff: f64,
}

/// The frame model's mass properties beside the 11-DOF truck's.
#[derive(Debug, Clone, PartialEq)]
pub struct MassCheck {
    /// Mass, CG (x, y) and the pitch and roll inertias.
    pub rows: Vec<CheckRow>,
    /// The frame's mass properties.
    pub frame: MassProperties,
}

impl MassCheck {
    /// Compares `frame` with the sprung body of `v`: sprung mass, CG `a` behind the front
    /// axle on the centre line, pitch and roll inertia about the CG.
    pub fn new(frame: MassProperties, v: &VehicleParams) -> MassCheck {
        let base = v.cg_to_front_axle + v.cg_to_balance_shaft;
        let rel = |f: f64, w: f64| f / w - 1.0;
        let rows = vec![
            CheckRow {
                quantity: "sprung mass",
                unit: "kg",
                frame: frame.mass,
                vehicle: v.sprung_mass,
                rel_diff: rel(frame.mass, v.sprung_mass),
            },
            CheckRow {
                quantity: "CG behind the front axle (a)",
                unit: "m",
                frame: frame.cg[0],
                vehicle: v.cg_to_front_axle,
                rel_diff: (frame.cg[0] - v.cg_to_front_axle) / base,
            },
            CheckRow {
                quantity: "CG ahead of the balance shaft (b)",
                unit: "m",
                frame: base - frame.cg[0],
                vehicle: v.cg_to_balance_shaft,
                rel_diff: (v.cg_to_front_axle - frame.cg[0]) / base,
            },
            CheckRow {
                quantity: "CG lateral (y, left +)",
                unit: "m",
                frame: frame.cg[1],
                vehicle: 0.0,
                rel_diff: frame.cg[1] / base,
            },
            CheckRow {
                quantity: "pitch inertia about the CG",
                unit: "kg m^2",
                frame: frame.pitch_inertia(),
                vehicle: v.pitch_inertia,
                rel_diff: rel(frame.pitch_inertia(), v.pitch_inertia),
            },
            CheckRow {
                quantity: "roll inertia about the CG",
                unit: "kg m^2",
                frame: frame.roll_inertia(),
                vehicle: v.roll_inertia,
                rel_diff: rel(frame.roll_inertia(), v.roll_inertia),
            },
        ];
        MassCheck { rows, frame }
    }

    /// The rows whose `|rel_diff|` exceeds `tol`.
    pub fn outside(&self, tol: f64) -> Vec<&CheckRow> {
        self.rows
            .iter()
            .filter(|r| r.rel_diff.abs() > tol)
            .collect()
    }
}

impl fmt::Display for MassCheck {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(
            f,
            "{:<36} {:>12} {:>12} {:>9}  unit",
            "quantity", "frame FE", "11-DOF", "diff"
        )?;
        for r in &self.rows {
            writeln!(
                f,
                "{:<36} {:>12.4} {:>12.4} {:>8.2}%  {}",
                r.quantity,
                r.frame,
                r.vehicle,
                100.0 * r.rel_diff,
                r.unit
            )?;
        }
        let p = &self.frame;
        writeln!(
            f,
            "frame: members {:.1} kg + lumped {:.1} kg; CG height z = {:.3} m above the rail centroid; yaw inertia {:.0} kg m^2; products Ixz = {:.0}, Ixy = {:.0}, Iyz = {:.0} kg m^2",
            p.self_mass,
            p.lumped_mass,
            p.cg[2],
            p.yaw_inertia(),
            p.inertia[0][2],
            p.inertia[0][1],
            p.inertia[1][2]
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const TINY: &str = r#"
[material]
E = 2.1e11
G = 8.08e10
density = 8000.0

[[section]]
name = "bar"
shape = "general"
A = 0.001

[[node]]
id = "a"
x = 0.0
y = 0.0
z = 0.0

[[node]]
id = "b"
x = 2.0
y = 0.0
z = 0.0

[[member]]
id = "m"
from = "a"
to = "b"
section = "bar"

[[mass]]
node = "b"
mass = 16.0
inertia = [1.0, 2.0, 3.0]

[[load]]
channel = "F"
node = "b"
direction = [0.0, 0.0, 1.0]
"#;

    #[test]
    fn val_mass_properties_by_hand() {
        // Member: 8000 * 0.001 * 2 = 16 kg, 8 kg at each end; plus 16 kg at b.
        // Total 32 kg, CG x = (8*0 + 24*2)/32 = 1.5 m. Iyy = Izz = 8*1.5^2 + 24*0.5^2 (+ 2, + 3)
        // = 18 + 6 = 24 (+2 = 26, +3 = 27); Ixx = 1; products 0 (all on the x axis).
        let f = FrameFile::parse(TINY, "tiny").unwrap();
        let p = MassProperties::of(&f);
        assert_eq!(p.self_mass, 16.0);
        assert_eq!(p.mass, 32.0);
        assert_eq!(p.cg, [1.5, 0.0, 0.0]);
        assert_eq!(p.roll_inertia(), 1.0);
        assert_eq!(p.pitch_inertia(), 26.0);
        assert_eq!(p.yaw_inertia(), 27.0);
        assert_eq!(p.inertia[0][1], 0.0);
        // A mass off the axis gives the products −Σ m x y by hand: 4 kg at (0, 1, 1) moves the
        // CG to (48/36, 4/36, 4/36).
        let t = TINY.to_string()
            + "\n[[node]]\nid = \"c\"\nx = 0.0\ny = 1.0\nz = 1.0\n[[mass]]\nnode = \"c\"\nmass = 4.0\n";
        let p = MassProperties::of(&FrameFile::parse(&t, "tiny").unwrap());
        let cg = [48.0 / 36.0, 4.0 / 36.0, 4.0 / 36.0];
        let pts = [
            (8.0, [0.0, 0.0, 0.0]),
            (24.0, [2.0, 0.0, 0.0]),
            (4.0, [0.0, 1.0, 1.0]),
        ];
        let ixy: f64 = -pts
            .iter()
            .map(|(m, p)| m * (p[0] - cg[0]) * (p[1] - cg[1]))
            .sum::<f64>();
        let ixx: f64 = pts
            .iter()
            .map(|(m, p)| m * ((p[1] - cg[1]).powi(2) + (p[2] - cg[2]).powi(2)))
            .sum::<f64>()
            + 1.0;
        // Summation order differs from the hand sum: 1e-14 relative.
        assert!((p.inertia[0][1] - ixy).abs() < 1e-14 * ixy.abs());
        assert!((p.roll_inertia() - ixx).abs() < 1e-14 * ixx);
        for (got, want) in p.cg.iter().zip(cg) {
            assert!((got - want).abs() < 1e-15);
        }
    }

    #[test]
    fn val_section_areas_by_hand() {
        let s = |t: &str| -> Section { toml::from_str(&format!("name = \"s\"\n{t}")).unwrap() };
        // C300x80x8: 300*8 + 2*72*8 = 3552 mm^2; with the 284x72x6 liner + 284*6 + 2*66*6 = 2496.
        let c = s("shape = \"channel\"\nh = 0.3\nb = 0.08\nt_web = 0.008\nt_flange = 0.008");
        assert!((section_area(&c).unwrap() - 3552e-6).abs() < 1e-15);
        let l = s(
            "shape = \"channel\"\nh = 0.3\nb = 0.08\nt_web = 0.008\nt_flange = 0.008\nliner_h = 0.284\nliner_b = 0.072\nliner_t = 0.006",
        );
        assert!((section_area(&l).unwrap() - (3552e-6 + 2496e-6)).abs() < 1e-15);
        // Box 140x100x12: 14000 - 116*76 = 5184 mm^2; tube 130x25: pi/4 (130^2 - 80^2).
        let b = s("shape = \"box\"\nh = 0.14\nb = 0.1\nt = 0.012");
        assert!((section_area(&b).unwrap() - 5184e-6).abs() < 1e-15);
        let t = s("shape = \"tube\"\nd = 0.13\nt = 0.025");
        let want = std::f64::consts::FRAC_PI_4 * (0.13f64.powi(2) - 0.08f64.powi(2));
        assert!((section_area(&t).unwrap() - want).abs() < 1e-15);
        let i = s("shape = \"i\"\nh = 0.2\nb = 0.1\nt_web = 0.006\nt_flange = 0.01");
        assert!((section_area(&i).unwrap() - (2.0 * 0.001 + 0.18 * 0.006)).abs() < 1e-15);
        // Errors name the key.
        let e = section_area(&s("shape = \"box\"\nh = 0.14\nb = 0.1")).unwrap_err();
        assert!(e.contains("`t`"), "{e}");
        let e = section_area(&s("shape = \"hat\"")).unwrap_err();
        assert!(e.contains("hat"));
        let bad = s(
            "shape = \"channel\"\nh = 0.3\nb = 0.08\nt_web = 0.008\nt_flange = 0.008\nliner_h = 0.29\nliner_b = 0.072\nliner_t = 0.006",
        );
        assert!(section_area(&bad).unwrap_err().contains("liner"));
    }

    #[test]
    fn bad_frame_files_name_the_item() {
        let e = FrameFile::parse(&TINY.replace("to = \"b\"", "to = \"zz\""), "t.toml").unwrap_err();
        assert!(
            e.to_string().contains("member \"m\"") && e.to_string().contains("zz"),
            "{e}"
        );
        let e = FrameFile::parse(&TINY.replace("density", "densty"), "t.toml").unwrap_err();
        assert!(matches!(e, FrameFileError::Syntax { .. }), "{e}");
        let e =
            FrameFile::parse(&TINY.replace("mass = 16.0", "mass = -1.0"), "t.toml").unwrap_err();
        assert!(e.to_string().contains("mass #1"), "{e}");
        let e = FrameFile::parse(
            &TINY.replace("section = \"bar\"", "section = \"rail\""),
            "t.toml",
        )
        .unwrap_err();
        assert!(e.to_string().contains("no such section"), "{e}");
    }

    #[test]
    fn builtin_frame_is_complete() {
        let f = FrameFile::builtin_6x4().unwrap();
        // The six channels, each with shares summing to 1.
        let ch = f.channels();
        let names: Vec<&str> = ch.iter().map(|(c, _)| c.as_str()).collect();
        for want in ["FSA", "FSB", "FSC", "FSD", "FCH", "FDH"] {
            assert!(names.contains(&want), "{names:?}");
        }
        assert_eq!(ch.len(), 6);
        for (c, s) in &ch {
            assert!((s - 1.0).abs() < 1e-12, "{c}: shares sum to {s}");
        }
        // The paper's regions are there.
        let regions: std::collections::BTreeSet<&str> =
            f.members.iter().map(|m| m.region.as_str()).collect();
        for want in [
            "side rail",
            "engine support beam",
            "crossmember 1",
            "crossmember 2",
            "crossmember 3",
            "crossmember 4",
            "crossmember 5",
            "crossmember 6",
            "main-sub frame connecting plate",
            "balance shaft bracket",
            "balance shaft",
            "front spring hanger",
            "subframe",
        ] {
            assert!(regions.contains(want), "missing region {want}: {regions:?}");
        }
        // Every assessed member names a detail class of the fatigue library.
        let lib = fatigue::detail::DetailLibrary::defaults();
        for m in &f.members {
            if f.section_is_assessed(&m.section) {
                lib.get(&m.detail)
                    .unwrap_or_else(|e| panic!("member {}: {e}", m.id));
            }
        }
        // Geometry of docs/model.md §1.3 / §2.1: front axle at 0, balance shaft at 3.8 + 1.35/2,
        // spring seats at half the 1.85 m spring track.
        let v = VehicleParams::default();
        let b = v.cg_to_front_axle + v.cg_to_balance_shaft;
        let s2 = 0.5 * v.spring_track.unwrap_or(v.track);
        for l in &f.loads {
            let p = f.node_pos(&l.node).unwrap();
            match l.channel.as_str() {
                "FSA" | "FSB" => {
                    assert!((p[1].abs() - s2).abs() < 1e-12);
                    assert!((p[0].abs() - 0.8).abs() < 1e-12, "spring eyes at +-0.8 m");
                }
                "FSC" | "FSD" => {
                    assert!((p[0] - b).abs() < 1e-12 && (p[1].abs() - s2).abs() < 1e-12);
                }
                _ => {
                    assert!((p[0] - b).abs() < 1e-12 && p[2] < -0.3, "below the rail");
                }
            }
            let left = matches!(l.channel.as_str(), "FSA" | "FSC" | "FCH");
            assert_eq!(p[1] > 0.0, left, "{}: left channels at y > 0", l.channel);
        }
    }

    #[test]
    fn regress_builtin_frame_mass_properties() {
        // Pinned values of the built-in frame's mass model (the figures data/SOURCE.md
        // quotes); the comparison with the 11-DOF truck is printed.
        let p = MassProperties::of(&FrameFile::builtin_6x4().unwrap());
        let check = MassCheck::new(p, &VehicleParams::default());
        println!("{check}");
        // Mass and CG are tuned to the 11-DOF truck: within 0.1 %.
        assert!((p.mass / 9915.0 - 1.0).abs() < 1e-3, "{}", p.mass);
        assert!((p.cg[0] - 2.46).abs() < 1e-3 * 4.475, "{}", p.cg[0]);
        assert!(p.cg[1].abs() < 0.01, "{}", p.cg[1]);
        // Pitch and roll inertia are matched to the 11-DOF defaults as well (the mass items are
        // placed for it, data/SOURCE.md): the four values within the 2 % the frame must meet
        // (the fit itself is within 0.1 %).
        assert!(check.outside(0.02).is_empty(), "{check}");
        assert!(
            (p.pitch_inertia() / 32000.0 - 1.0).abs() < 2e-2,
            "pitch {}",
            p.pitch_inertia()
        );
        assert!(
            (p.roll_inertia() / 6300.0 - 1.0).abs() < 2e-2,
            "roll {}",
            p.roll_inertia()
        );
    }
}
