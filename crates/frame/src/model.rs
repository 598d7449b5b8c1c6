//! The validated frame model.

use std::collections::HashMap;
use std::path::Path;

use crate::error::{Error, Result};
use crate::input::{FrameInput, SectionInput};
use crate::section::{self, GeneralSection, Liner, RecoveryPoint, SectionProps, Shape};

/// Material.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize)]
pub struct Material {
    /// Young's modulus [Pa].
    pub e: f64,
    /// Shear modulus [Pa].
    pub g: f64,
    /// Density [kg/m^3].
    pub density: f64,
}

/// Torsion theory of the members.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum Torsion {
    /// Open thin-walled sections carry the warping DOF (7 DOF per node, Vlasov).
    Vlasov,
    /// Uniform (St Venant) torsion only: no warping DOF, no bimoment.
    SaintVenant,
}

/// Bending theory.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum ShearModel {
    /// Euler-Bernoulli (no shear deformation).
    EulerBernoulli,
    /// Timoshenko (shear deformation with the sections' shear areas).
    Timoshenko,
}

/// Rotary inertia of the members about their own axes in the lumped mass matrix.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum TorsionalMass {
    /// rho Ip (Ip = Iy + Iz about the centroid) per unit length, half to each end.
    Polar,
    /// rho J per unit length (the convention of PyNite's and OpenSees' consistent masses).
    J,
    /// None (translational masses only).
    None,
}

/// Analysis options.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub struct Options {
    /// Torsion theory.
    pub torsion: Torsion,
    /// Bending theory.
    pub shear: ShearModel,
    /// Rotary inertia of members about their axes.
    pub torsional_mass: TorsionalMass,
}

/// A section with its computed properties.
#[derive(Debug, Clone, PartialEq)]
pub struct Section {
    /// Name.
    pub name: String,
    /// Dimensions.
    pub shape: Shape,
    /// Properties, canonical orientation (a channel's flanges to local +y).
    pub props: SectionProps,
    /// Properties of the mirrored channel (flanges to local -y); channels only.
    pub mirrored: Option<SectionProps>,
}

/// Warping condition at a joint.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum JointWarping {
    /// Collinear member ends (within 1 degree) share one warping DOF; other ends have their
    /// own, free.
    Continuous,
    /// Warping fixed for every member end at the joint.
    Restrained,
    /// Every member end has its own, free warping DOF.
    Free,
}

/// Warping condition of one member end.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum EndWarping {
    /// Follow the joint's rule.
    Joint,
    /// Warping fixed at this end.
    Restrained,
    /// Own, free warping DOF at this end.
    Free,
}

/// A node.
#[derive(Debug, Clone, PartialEq)]
pub struct Node {
    /// Id.
    pub id: String,
    /// Position (x rearwards, y left, z up) [m].
    pub pos: [f64; 3],
    /// Warping condition at the joint.
    pub warping: JointWarping,
}

/// A member (a straight beam between two nodes, subdivided into `divisions` elements).
#[derive(Debug, Clone, PartialEq)]
pub struct Member {
    /// Id.
    pub id: String,
    /// Start node index.
    pub from: usize,
    /// End node index.
    pub to: usize,
    /// Section index.
    pub section: usize,
    /// Region name.
    pub region: String,
    /// S-N detail class name.
    pub detail: String,
    /// Elements per member.
    pub divisions: usize,
    /// Released local DOFs at the start (`[ux, uy, uz, rx, ry, rz, w]`) and end.
    pub releases: [[bool; 7]; 2],
    /// Rigid offsets from the nodes to the member ends (global) [m].
    pub offsets: [[f64; 3]; 2],
    /// The channel is mirrored (flanges to local -y).
    pub mirror: bool,
    /// Warping conditions at the start and end.
    pub warping: [EndWarping; 2],
    /// Local axes (rows x, y, z) in global coordinates.
    pub axes: [[f64; 3]; 3],
    /// Length between the member ends (after offsets) [m].
    pub length: f64,
}

/// A lumped mass.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointMass {
    /// Node index.
    pub node: usize,
    /// Mass [kg].
    pub mass: f64,
    /// Rotary inertia about global x, y, z [kg m^2].
    pub inertia: [f64; 3],
}

/// Kind of a load channel's action at a node.
#[derive(Debug, Clone, Copy, PartialEq, Eq, serde::Serialize)]
pub enum LoadKind {
    /// A force along the direction.
    Force,
    /// A moment about the direction.
    Moment,
}

/// One node's part of a load channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadPoint {
    /// Channel index into [`Model::channels`].
    pub channel: usize,
    /// Node index.
    pub node: usize,
    /// Unit direction [-].
    pub direction: [f64; 3],
    /// Share of the channel load [-].
    pub share: f64,
    /// Force or moment.
    pub kind: LoadKind,
}

/// A rigid link.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Link {
    /// Master node index.
    pub master: usize,
    /// Slave node index.
    pub slave: usize,
    /// Linked slave DOFs `[ux, uy, uz, rx, ry, rz]`.
    pub dofs: [bool; 6],
}

/// A nodal DOF (global axes).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, serde::Serialize)]
pub enum Dof {
    /// Translation x.
    Ux,
    /// Translation y.
    Uy,
    /// Translation z.
    Uz,
    /// Rotation about x.
    Rx,
    /// Rotation about y.
    Ry,
    /// Rotation about z.
    Rz,
}

impl Dof {
    /// All six, in order.
    pub const ALL: [Dof; 6] = [Dof::Ux, Dof::Uy, Dof::Uz, Dof::Rx, Dof::Ry, Dof::Rz];
    /// Index 0..6.
    pub fn index(self) -> usize {
        self as usize
    }
    /// Name (`ux` ...).
    pub fn name(self) -> &'static str {
        ["ux", "uy", "uz", "rx", "ry", "rz"][self as usize]
    }
    /// Parses `ux` ... `rz`.
    pub fn parse(s: &str) -> Option<Dof> {
        Dof::ALL.into_iter().find(|d| d.name() == s)
    }
}

/// A support: fixed global DOFs of a node.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Support {
    /// Node index.
    pub node: usize,
    /// Fixed DOFs `[ux, uy, uz, rx, ry, rz]`.
    pub dofs: [bool; 6],
}

/// The validated frame model.
#[derive(Debug, Clone, PartialEq)]
pub struct Model {
    /// Where the model came from (file name) for messages.
    pub source: String,
    /// Material.
    pub material: Material,
    /// Options.
    pub options: Options,
    /// Sections.
    pub sections: Vec<Section>,
    /// Nodes.
    pub nodes: Vec<Node>,
    /// Members.
    pub members: Vec<Member>,
    /// Lumped masses.
    pub masses: Vec<PointMass>,
    /// Load points of the channels.
    pub loads: Vec<LoadPoint>,
    /// Load channel names, in order of first appearance.
    pub channels: Vec<String>,
    /// Rigid links.
    pub links: Vec<Link>,
    /// Supports (for supported analyses).
    pub supports: Vec<Support>,
}

pub(crate) fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
pub(crate) fn add(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
pub(crate) fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
pub(crate) fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
pub(crate) fn norm(a: [f64; 3]) -> f64 {
    dot(a, a).sqrt()
}
pub(crate) fn scale(a: [f64; 3], s: f64) -> [f64; 3] {
    [a[0] * s, a[1] * s, a[2] * s]
}

fn finite3(v: [f64; 3]) -> bool {
    v.iter().all(|x| x.is_finite())
}

impl Model {
    /// Reads and validates a frame file.
    pub fn from_file(path: &Path) -> Result<Model> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        })?;
        Self::from_toml_str(&text, &path.display().to_string())
    }

    /// Parses and validates frame-file text; `name` names it in messages.
    pub fn from_toml_str(text: &str, name: &str) -> Result<Model> {
        let input: FrameInput = toml::from_str(text).map_err(|e| Error::Parse {
            file: name.to_string(),
            message: e.to_string(),
        })?;
        Self::from_input(&input, name)
    }

    /// Validates a parsed frame file; `name` names it in messages.
    pub fn from_input(input: &FrameInput, name: &str) -> Result<Model> {
        Self::build(input, name).map_err(|e| match e {
            Error::Input { item, message } => Error::Input {
                item: format!("{name}: {item}"),
                message,
            },
            other => other,
        })
    }

    fn build(input: &FrameInput, name: &str) -> Result<Model> {
        let m = &input.material;
        // Valid ranges: moduli from soft polymers (1e6 Pa) to beyond diamond (1e13 Pa), so
        // that stiffness products stay far from overflow; densities from foams (1 kg/m^3) to
        // beyond osmium (1e5 kg/m^3).
        for (key, v, lo, hi, unit) in [
            ("E", m.e, 1e6, 1e13, "Pa"),
            ("G", m.g, 1e6, 1e13, "Pa"),
            ("density", m.density, 1.0, 1e5, "kg/m^3"),
        ] {
            if !(v.is_finite() && v > 0.0) {
                return Err(Error::input(
                    "[material]",
                    format!("`{key}` must be a positive number, got {v}"),
                ));
            }
            if !(lo..=hi).contains(&v) {
                return Err(Error::input(
                    "[material]",
                    format!(
                        "`{key}` = {v} {unit} is outside the valid range [{lo:e}, {hi:e}] {unit}"
                    ),
                ));
            }
        }
        let material = Material {
            e: m.e,
            g: m.g,
            density: m.density,
        };
        let o = &input.options;
        let choose = |key: &str, v: &Option<String>, allowed: &[&str]| -> Result<usize> {
            match v {
                None => Ok(0),
                Some(s) => allowed.iter().position(|a| a == s).ok_or_else(|| {
                    Error::input(
                        "[options]",
                        format!("`{key}` = \"{s}\": expected one of {}", quoted(allowed)),
                    )
                }),
            }
        };
        let options = Options {
            torsion: [Torsion::Vlasov, Torsion::SaintVenant]
                [choose("torsion", &o.torsion, &["vlasov", "saint-venant"])?],
            shear: [ShearModel::EulerBernoulli, ShearModel::Timoshenko]
                [choose("shear", &o.shear, &["euler-bernoulli", "timoshenko"])?],
            torsional_mass: [TorsionalMass::Polar, TorsionalMass::J, TorsionalMass::None]
                [choose("torsional_mass", &o.torsional_mass, &["polar", "j", "none"])?],
        };

        // sections
        let mut sections: Vec<Section> = Vec::new();
        let mut sec_idx: HashMap<&str, usize> = HashMap::new();
        for (k, s) in input.sections.iter().enumerate() {
            if s.name.is_empty() {
                return Err(Error::input(
                    format!("section #{}", k + 1),
                    "`name` is empty",
                ));
            }
            if sec_idx.insert(&s.name, sections.len()).is_some() {
                return Err(Error::input(
                    format!("section `{}`", s.name),
                    "duplicate section name",
                ));
            }
            let shape = section_shape(s)?;
            let props = section::compute(&shape, false, &s.name)?;
            let mirrored = match shape {
                Shape::Channel { .. } => Some(section::compute(&shape, true, &s.name)?),
                _ => None,
            };
            sections.push(Section {
                name: s.name.clone(),
                shape,
                props,
                mirrored,
            });
        }

        // nodes
        let mut nodes: Vec<Node> = Vec::new();
        let mut node_idx: HashMap<&str, usize> = HashMap::new();
        for (k, n) in input.nodes.iter().enumerate() {
            if n.id.is_empty() {
                return Err(Error::input(format!("node #{}", k + 1), "`id` is empty"));
            }
            let item = format!("node `{}`", n.id);
            if node_idx.insert(&n.id, nodes.len()).is_some() {
                return Err(Error::input(item, "duplicate node id"));
            }
            let pos = [n.x, n.y, n.z];
            if !finite3(pos) {
                return Err(Error::input(item, "x, y, z must be finite numbers"));
            }
            let warping = match n.warping.as_deref() {
                None | Some("continuous") => JointWarping::Continuous,
                Some("restrained") => JointWarping::Restrained,
                Some("free") => JointWarping::Free,
                Some(other) => {
                    return Err(Error::input(
                        item,
                        format!(
                            "`warping` = \"{other}\": expected \"continuous\", \"restrained\" or \"free\""
                        ),
                    ));
                }
            };
            nodes.push(Node {
                id: n.id.clone(),
                pos,
                warping,
            });
        }
        let find_node = |item: &str, key: &str, id: &str| -> Result<usize> {
            node_idx.get(id).copied().ok_or_else(|| {
                Error::input(item, format!("`{key}` = \"{id}\": no node has this id"))
            })
        };

        // members
        let mut members: Vec<Member> = Vec::new();
        let mut mem_ids: HashMap<&str, usize> = HashMap::new();
        for (k, mi) in input.members.iter().enumerate() {
            if mi.id.is_empty() {
                return Err(Error::input(format!("member #{}", k + 1), "`id` is empty"));
            }
            let item = format!("member `{}`", mi.id);
            if mem_ids.insert(&mi.id, members.len()).is_some() {
                return Err(Error::input(item, "duplicate member id"));
            }
            let from = find_node(&item, "from", &mi.from)?;
            let to = find_node(&item, "to", &mi.to)?;
            let section = *sec_idx.get(mi.section.as_str()).ok_or_else(|| {
                Error::input(
                    &item,
                    format!("`section` = \"{}\": no section has this name", mi.section),
                )
            })?;
            let off = |key: &str, v: Option<[f64; 3]>| -> Result<[f64; 3]> {
                let v = v.unwrap_or([0.0; 3]);
                if finite3(v) {
                    Ok(v)
                } else {
                    Err(Error::input(&item, format!("`{key}` must be finite")))
                }
            };
            let offsets = [off("offset_i", mi.offset_i)?, off("offset_j", mi.offset_j)?];
            let pi = add(nodes[from].pos, offsets[0]);
            let pj = add(nodes[to].pos, offsets[1]);
            let d = sub(pj, pi);
            let length = norm(d);
            let scale_len = norm(nodes[from].pos).max(norm(nodes[to].pos)).max(1.0);
            if length <= 1e-9 * scale_len {
                return Err(Error::input(
                    item,
                    format!(
                        "zero length: the ends (`{}` and `{}`, with offsets) coincide",
                        mi.from, mi.to
                    ),
                ));
            }
            let x = scale(d, 1.0 / length);
            let up = mi.up.unwrap_or([0.0, 0.0, 1.0]);
            if !finite3(up) || norm(up) == 0.0 {
                return Err(Error::input(item, "`up` must be a non-zero finite vector"));
            }
            let upn = scale(up, 1.0 / norm(up));
            let zr = sub(upn, scale(x, dot(upn, x)));
            if norm(zr) < 1e-6 {
                return Err(Error::input(
                    item,
                    format!(
                        "`up` = {up:?} is parallel to the member axis {x:?}{}",
                        if mi.up.is_none() {
                            " (the default up is global z: give `up` for a vertical member)"
                        } else {
                            ""
                        }
                    ),
                ));
            }
            let z = scale(zr, 1.0 / norm(zr));
            let y = cross(z, x);
            let divisions = mi.divisions.unwrap_or(1);
            if divisions == 0 || divisions > 10_000 {
                return Err(Error::input(
                    item,
                    format!("`divisions` = {divisions}: expected 1..=10000"),
                ));
            }
            let mut releases = [[false; 7]; 2];
            for r in &mi.releases {
                let (dof, end) = r.rsplit_once('_').unwrap_or((r.as_str(), ""));
                let e = match end {
                    "i" => 0,
                    "j" => 1,
                    _ => usize::MAX,
                };
                let d = ["ux", "uy", "uz", "rx", "ry", "rz", "w"]
                    .iter()
                    .position(|n| *n == dof);
                match (d, e) {
                    (Some(d), e) if e < 2 => releases[e][d] = true,
                    _ => {
                        return Err(Error::input(
                            item,
                            format!(
                                "release \"{r}\": expected <dof>_i or <dof>_j with dof one of ux, uy, uz, rx, ry, rz, w"
                            ),
                        ));
                    }
                }
            }
            let sec = &sections[section];
            let mirror = match mi.opening {
                None => false,
                Some(op) => {
                    if sec.mirrored.is_none() {
                        return Err(Error::input(
                            item,
                            format!(
                                "`opening` applies to channel sections only (section `{}` is not a channel)",
                                sec.name
                            ),
                        ));
                    }
                    let n = norm(op);
                    if !finite3(op) || n == 0.0 {
                        return Err(Error::input(item, "`opening` must be a non-zero vector"));
                    }
                    let c = dot(op, y) / n;
                    if c.abs() < 0.9 {
                        return Err(Error::input(
                            item,
                            format!(
                                "`opening` = {op:?} must point along the local y axis {y:?} or against it (within 25 degrees)"
                            ),
                        ));
                    }
                    c < 0.0
                }
            };
            let ew = |key: &str, v: &Option<String>| -> Result<EndWarping> {
                match v.as_deref() {
                    None | Some("joint") => Ok(EndWarping::Joint),
                    Some("restrained") => Ok(EndWarping::Restrained),
                    Some("free") => Ok(EndWarping::Free),
                    Some(o) => Err(Error::input(
                        &item,
                        format!(
                            "`{key}` = \"{o}\": expected \"joint\", \"restrained\" or \"free\""
                        ),
                    )),
                }
            };
            let warping = [
                ew("warping_i", &mi.warping_i)?,
                ew("warping_j", &mi.warping_j)?,
            ];
            members.push(Member {
                id: mi.id.clone(),
                from,
                to,
                section,
                region: mi.region.clone(),
                detail: mi.detail.clone(),
                divisions,
                releases,
                offsets,
                mirror,
                warping,
                axes: [x, y, z],
                length,
            });
        }

        // masses
        let mut masses = Vec::new();
        for (k, mi) in input.masses.iter().enumerate() {
            let item = format!("mass #{} (node `{}`)", k + 1, mi.node);
            let node = find_node(&item, "node", &mi.node)?;
            if !(mi.mass.is_finite() && mi.mass >= 0.0) {
                return Err(Error::input(
                    item,
                    format!("`mass` must be >= 0, got {}", mi.mass),
                ));
            }
            let inertia = mi.inertia.unwrap_or([0.0; 3]);
            if !inertia.iter().all(|v| v.is_finite() && *v >= 0.0) {
                return Err(Error::input(item, "`inertia` must be >= 0"));
            }
            masses.push(PointMass {
                node,
                mass: mi.mass,
                inertia,
            });
        }

        // loads
        let mut channels: Vec<String> = Vec::new();
        let mut loads = Vec::new();
        for (k, li) in input.loads.iter().enumerate() {
            let item = format!("load #{} (channel `{}`)", k + 1, li.channel);
            if li.channel.is_empty()
                || !li
                    .channel
                    .chars()
                    .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
            {
                return Err(Error::input(
                    item,
                    "`channel` must be a non-empty name of letters, digits, `_` or `-`",
                ));
            }
            let node = find_node(&item, "node", &li.node)?;
            let n = norm(li.direction);
            if !finite3(li.direction) || n == 0.0 {
                return Err(Error::input(
                    item,
                    format!("`direction` = {:?} is zero or not finite", li.direction),
                ));
            }
            let share = li.share.unwrap_or(1.0);
            if !share.is_finite() {
                return Err(Error::input(item, "`share` must be finite"));
            }
            let kind = match li.kind.as_deref() {
                None | Some("force") => LoadKind::Force,
                Some("moment") => LoadKind::Moment,
                Some(o) => {
                    return Err(Error::input(
                        item,
                        format!("`kind` = \"{o}\": expected \"force\" or \"moment\""),
                    ));
                }
            };
            let channel = match channels.iter().position(|c| *c == li.channel) {
                Some(c) => c,
                None => {
                    channels.push(li.channel.clone());
                    channels.len() - 1
                }
            };
            loads.push(LoadPoint {
                channel,
                node,
                direction: scale(li.direction, 1.0 / n),
                share,
                kind,
            });
        }

        let parse_dofs = |item: &str, list: &[String]| -> Result<[bool; 6]> {
            let mut d = [false; 6];
            for s in list {
                let k = Dof::parse(s).ok_or_else(|| {
                    Error::input(
                        item,
                        format!("dof \"{s}\": expected one of ux, uy, uz, rx, ry, rz"),
                    )
                })?;
                d[k.index()] = true;
            }
            Ok(d)
        };

        // links
        let mut links = Vec::new();
        for (k, li) in input.links.iter().enumerate() {
            let item = format!("link #{} ({} -> {})", k + 1, li.from, li.to);
            let master = find_node(&item, "from", &li.from)?;
            let slave = find_node(&item, "to", &li.to)?;
            if master == slave {
                return Err(Error::input(item, "`from` and `to` are the same node"));
            }
            let dofs = match &li.dofs {
                None => [true; 6],
                Some(l) => parse_dofs(&item, l)?,
            };
            if !dofs.iter().any(|d| *d) {
                return Err(Error::input(item, "`dofs` is empty"));
            }
            links.push(Link {
                master,
                slave,
                dofs,
            });
        }

        // supports
        let mut supports: Vec<Support> = Vec::new();
        for (k, si) in input.supports.iter().enumerate() {
            let item = format!("support #{} (node `{}`)", k + 1, si.node);
            let node = find_node(&item, "node", &si.node)?;
            let dofs = parse_dofs(&item, &si.dofs)?;
            supports.push(Support { node, dofs });
        }

        // every node must belong to a member or a link
        let mut used = vec![false; nodes.len()];
        for m in &members {
            used[m.from] = true;
            used[m.to] = true;
        }
        for l in &links {
            used[l.master] = true;
            used[l.slave] = true;
        }
        if let Some(k) = used.iter().position(|u| !u) {
            return Err(Error::input(
                format!("node `{}`", nodes[k].id),
                "is not connected to any member or link",
            ));
        }
        if members.is_empty() {
            return Err(Error::input("[[member]]", "the model has no members"));
        }
        Ok(Model {
            source: name.to_string(),
            material,
            options,
            sections,
            nodes,
            members,
            masses,
            loads,
            channels,
            links,
            supports,
        })
    }

    /// The properties a member uses (its section, mirrored when the channel opens to -y).
    pub fn member_props(&self, member: usize) -> &SectionProps {
        let m = &self.members[member];
        let s = &self.sections[m.section];
        if m.mirror {
            s.mirrored.as_ref().unwrap_or(&s.props)
        } else {
            &s.props
        }
    }

    /// Index of a node by id.
    pub fn node_index(&self, id: &str) -> Option<usize> {
        self.nodes.iter().position(|n| n.id == id)
    }

    /// Index of a member by id.
    pub fn member_index(&self, id: &str) -> Option<usize> {
        self.members.iter().position(|m| m.id == id)
    }
}

fn quoted(list: &[&str]) -> String {
    list.iter()
        .map(|s| format!("\"{s}\""))
        .collect::<Vec<_>>()
        .join(", ")
}

/// The shape of a `[[section]]` table; every key must belong to the shape.
fn section_shape(s: &SectionInput) -> Result<Shape> {
    let item = format!("section `{}`", s.name);
    let given: Vec<(&str, bool)> = vec![
        ("h", s.h.is_some()),
        ("b", s.b.is_some()),
        ("t", s.t.is_some()),
        ("d", s.d.is_some()),
        ("t_web", s.t_web.is_some()),
        ("t_flange", s.t_flange.is_some()),
        ("liner_h", s.liner_h.is_some()),
        ("liner_b", s.liner_b.is_some()),
        ("liner_t", s.liner_t.is_some()),
        ("A", s.area.is_some()),
        ("Iy", s.iy.is_some()),
        ("Iz", s.iz.is_some()),
        ("J", s.j.is_some()),
        ("Cw", s.cw.is_some()),
        ("ys", s.ys.is_some()),
        ("zs", s.zs.is_some()),
        ("Asy", s.asy.is_some()),
        ("Asz", s.asz.is_some()),
        ("points", s.points.is_some()),
    ];
    let (required, optional): (&[&str], &[&str]) = match s.shape.as_str() {
        "channel" => (
            &["h", "b", "t_web", "t_flange"],
            &["liner_h", "liner_b", "liner_t"],
        ),
        "i" => (&["h", "b", "t_web", "t_flange"], &[]),
        "box" => (&["h", "b", "t"], &[]),
        "tube" => (&["d", "t"], &[]),
        "general" => (
            &["A", "Iy", "Iz", "J"],
            &["Cw", "ys", "zs", "Asy", "Asz", "points"],
        ),
        other => {
            return Err(Error::input(
                item,
                format!(
                    "`shape` = \"{other}\": expected \"channel\", \"box\", \"tube\", \"i\" or \"general\""
                ),
            ));
        }
    };
    for (key, present) in &given {
        if *present && !required.contains(key) && !optional.contains(key) {
            return Err(Error::input(
                item,
                format!(
                    "key `{key}` does not apply to shape \"{}\" (it takes {}{})",
                    s.shape,
                    required.join(", "),
                    if optional.is_empty() {
                        String::new()
                    } else {
                        format!("; optional {}", optional.join(", "))
                    }
                ),
            ));
        }
    }
    for key in required {
        if !given.iter().any(|(k, p)| k == key && *p) {
            return Err(Error::input(
                item,
                format!("shape \"{}\" needs `{key}`", s.shape),
            ));
        }
    }
    let g = |v: Option<f64>| v.unwrap_or(f64::NAN);
    Ok(match s.shape.as_str() {
        "channel" => {
            let n = [s.liner_h, s.liner_b, s.liner_t]
                .iter()
                .filter(|v| v.is_some())
                .count();
            let liner = match n {
                0 => None,
                3 => Some(Liner {
                    h: g(s.liner_h),
                    b: g(s.liner_b),
                    t: g(s.liner_t),
                }),
                _ => {
                    return Err(Error::input(
                        item,
                        "a liner needs all of liner_h, liner_b and liner_t",
                    ));
                }
            };
            Shape::Channel {
                h: g(s.h),
                b: g(s.b),
                t_web: g(s.t_web),
                t_flange: g(s.t_flange),
                liner,
            }
        }
        "i" => Shape::I {
            h: g(s.h),
            b: g(s.b),
            t_web: g(s.t_web),
            t_flange: g(s.t_flange),
        },
        "box" => Shape::Box {
            h: g(s.h),
            b: g(s.b),
            t: g(s.t),
        },
        "tube" => Shape::Tube {
            d: g(s.d),
            t: g(s.t),
        },
        _ => {
            let shear_area = match (s.asy, s.asz) {
                (None, None) => None,
                (Some(a), Some(b)) => Some([a, b]),
                _ => {
                    return Err(Error::input(item, "give both `Asy` and `Asz` or neither"));
                }
            };
            let mut points = Vec::new();
            for p in s.points.iter().flatten() {
                if points.iter().any(|q: &RecoveryPoint| q.name == p.name) || p.name.is_empty() {
                    return Err(Error::input(
                        item,
                        format!("point `{}`: empty or duplicate name", p.name),
                    ));
                }
                for v in [p.y, p.z, p.omega, p.tau_vy, p.tau_vz, p.tau_t] {
                    if !v.is_finite() {
                        return Err(Error::input(
                            item,
                            format!("point `{}`: values must be finite", p.name),
                        ));
                    }
                }
                points.push(RecoveryPoint {
                    name: p.name.clone(),
                    y: p.y,
                    z: p.z,
                    omega: p.omega,
                    t: 0.0,
                    tau_vy: p.tau_vy,
                    tau_vz: p.tau_vz,
                    tau_tsv: p.tau_t,
                    tau_tw: 0.0,
                });
            }
            Shape::General(GeneralSection {
                area: g(s.area),
                iy: g(s.iy),
                iz: g(s.iz),
                j: g(s.j),
                cw: s.cw.unwrap_or(0.0),
                shear_centre: [s.ys.unwrap_or(0.0), s.zs.unwrap_or(0.0)],
                shear_area,
                points,
            })
        }
    })
}
