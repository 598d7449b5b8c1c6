//! Cross-section properties from dimensions.
//!
//! Two models of each section are used together:
//!
//! - the **exact geometry** (non-overlapping rectangles for channel, I and box; the annulus for
//!   the tube) gives the area, the centroid and the second moments of area, with no thin-wall
//!   approximation;
//! - the **thin-walled centreline model** (walls along the mid-thickness lines) gives what only
//!   thin-walled theory defines: the torsion constant `J` (sum of `b t^3 / 3` for open walls,
//!   Bredt for a closed cell), the shear centre, the sectorial coordinate `omega` and the warping
//!   constant `Cw = integral omega^2 dA`, the shear flows of transverse shear and warping torsion,
//!   and the shear areas used by the Timoshenko option.
//!
//! Section axes: `y` and `z` are the member's local axes (`z` = the member's `up`, along the
//! web of a channel or I), origin at the centroid. All sections here are symmetric about `y` or
//! `z`, so `y` and `z` are principal axes. A channel's flanges point to `+y` (canonical) or, with
//! the member's `opening` towards local `-y`, to `-y` (the whole section is mirrored).
//!
//! The sectorial coordinate follows `d omega = (y - y_S) dz - (z - z_S) dy` along the wall
//! (pole at the shear centre S, counter-clockwise seen from `+x` positive), normalised to
//! `integral omega dA = 0`; the warping displacement is `u = -omega phi'` and the warping normal
//! stress `sigma = B omega / Cw` with the bimoment `B = -E Cw phi''`.

use crate::error::{Error, Result};

/// Dimensions of a section as given in the frame file.
#[derive(Debug, Clone, PartialEq)]
pub enum Shape {
    /// Channel (C-section), outer dimensions [m]; flanges towards `+y` in the canonical
    /// orientation. An optional inner liner is a second channel nested inside (web against the
    /// channel's web, vertically centred).
    Channel {
        /// Outer height (along local z) [m].
        h: f64,
        /// Outer flange width (along local y) [m].
        b: f64,
        /// Web thickness [m].
        t_web: f64,
        /// Flange thickness [m].
        t_flange: f64,
        /// Optional inner liner.
        liner: Option<Liner>,
    },
    /// Rectangular hollow section, outer height `h` (z), width `b` (y), wall `t` [m].
    Box {
        /// Outer height [m].
        h: f64,
        /// Outer width [m].
        b: f64,
        /// Wall thickness [m].
        t: f64,
    },
    /// Circular tube, outer diameter `d`, wall `t` [m].
    Tube {
        /// Outer diameter [m].
        d: f64,
        /// Wall thickness [m].
        t: f64,
    },
    /// Doubly symmetric I section, outer dimensions [m].
    I {
        /// Outer height (z) [m].
        h: f64,
        /// Flange width (y) [m].
        b: f64,
        /// Web thickness [m].
        t_web: f64,
        /// Flange thickness [m].
        t_flange: f64,
    },
    /// Properties given directly.
    General(GeneralSection),
}

/// Inner liner of a channel: a channel of outer height `h`, flange width `b`, thickness `t`
/// nested inside the main channel.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Liner {
    /// Outer height [m].
    pub h: f64,
    /// Outer flange width [m].
    pub b: f64,
    /// Thickness (web and flanges) [m].
    pub t: f64,
}

/// A section given by its properties.
#[derive(Debug, Clone, PartialEq)]
pub struct GeneralSection {
    /// Area [m^2].
    pub area: f64,
    /// Second moment of area about local y [m^4].
    pub iy: f64,
    /// Second moment of area about local z [m^4].
    pub iz: f64,
    /// Torsion constant [m^4].
    pub j: f64,
    /// Warping constant [m^6] (0: no warping DOF for this section).
    pub cw: f64,
    /// Shear centre relative to the centroid, local (y, z) [m].
    pub shear_centre: [f64; 2],
    /// Shear areas for Timoshenko beams (y, z) [m^2]; `None`: rigid in shear.
    pub shear_area: Option<[f64; 2]>,
    /// Stress-recovery points.
    pub points: Vec<RecoveryPoint>,
}

/// A stress-recovery point of a section with its stress coefficients.
///
/// Normal stress: `sigma = N/A + My z/Iy - Mz y/Iz + B omega/Cw` [Pa].
/// Shear stress on the reported face, along the wall direction:
/// `tau = tau_vy Vy + tau_vz Vz + tau_tsv T_sv + tau_tw T_w` [Pa] (`T_sv` St Venant torque,
/// `T_w` warping torque, both about the shear centre).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct RecoveryPoint {
    /// Name within the section (`tip_top`, `corner_bot`, ...).
    pub name: String,
    /// Local y relative to the centroid [m].
    pub y: f64,
    /// Local z relative to the centroid [m].
    pub z: f64,
    /// Normalised sectorial coordinate (pole at the shear centre) [m^2].
    pub omega: f64,
    /// Wall thickness at the point [m].
    pub t: f64,
    /// Shear stress per unit shear force Vy [Pa/N = 1/m^2].
    pub tau_vy: f64,
    /// Shear stress per unit shear force Vz [1/m^2].
    pub tau_vz: f64,
    /// Shear stress per unit St Venant torque [1/m^3].
    pub tau_tsv: f64,
    /// Shear stress per unit warping torque [1/m^3].
    pub tau_tw: f64,
}

/// Computed properties of a section (in one orientation).
#[derive(Debug, Clone, PartialEq, serde::Serialize)]
pub struct SectionProps {
    /// Area [m^2].
    pub area: f64,
    /// Second moment of area about local y (through the centroid) [m^4].
    pub iy: f64,
    /// Second moment of area about local z [m^4].
    pub iz: f64,
    /// Torsion constant [m^4].
    pub j: f64,
    /// Warping constant [m^6]; 0 for closed sections (no warping DOF).
    pub cw: f64,
    /// Shear centre relative to the centroid, local (y, z) [m].
    pub shear_centre: [f64; 2],
    /// Shear areas (y, z) for the Timoshenko option [m^2] (`None`: rigid in shear).
    pub shear_area: Option<[f64; 2]>,
    /// Closed section (box, tube): torsion by Bredt, no warping DOF.
    pub closed: bool,
    /// Stress-recovery points.
    pub points: Vec<RecoveryPoint>,
}

impl SectionProps {
    /// Polar second moment about the centroid, `Iy + Iz` [m^4].
    pub fn polar(&self) -> f64 {
        self.iy + self.iz
    }
    /// Carries a warping DOF under Vlasov torsion (open section with `Cw > 0`).
    pub fn warps(&self) -> bool {
        !self.closed && self.cw > 0.0
    }
}

/// A number for a message: plain when moderate, else in exponent form (no 300-digit zeros).
fn short(v: f64) -> String {
    if v == 0.0 || (1e-4..1e6).contains(&v.abs()) {
        format!("{v}")
    } else {
        format!("{v:e}")
    }
}

/// Smallest section dimension accepted [m].
pub const DIM_MIN_M: f64 = 1e-5;
/// Largest section dimension accepted [m].
pub const DIM_MAX_M: f64 = 100.0;

/// Computes the properties of `shape`; `mirror` mirrors a channel to open towards `-y`.
/// `name` names the section in errors.
pub fn compute(shape: &Shape, mirror: bool, name: &str) -> Result<SectionProps> {
    let item = || format!("section `{name}`");
    let bad = |key: &str, msg: String| Error::Input {
        item: item(),
        message: format!("`{key}`: {msg}"),
    };
    let pos = |key: &str, v: f64| -> Result<()> {
        if v.is_finite() && v > 0.0 {
            Ok(())
        } else {
            Err(bad(key, format!("must be a positive number, got {v}")))
        }
    };
    // A dimension of a section drawn from its outline: between 10 micrometres (a foil; below
    // it the thin-walled shear formulas divide by nothing) and 100 m (no beam is deeper).
    let dim = |key: &str, v: f64| -> Result<()> {
        pos(key, v)?;
        if (DIM_MIN_M..=DIM_MAX_M).contains(&v) {
            Ok(())
        } else {
            Err(bad(
                key,
                format!(
                    "{} m is outside the valid range [{DIM_MIN_M:e}, {DIM_MAX_M}] m",
                    short(v)
                ),
            ))
        }
    };
    match shape {
        Shape::Channel {
            h,
            b,
            t_web,
            t_flange,
            liner,
        } => {
            let (h, b, tw, tf) = (*h, *b, *t_web, *t_flange);
            dim("h", h)?;
            dim("b", b)?;
            dim("t_web", tw)?;
            dim("t_flange", tf)?;
            if tw >= b {
                return Err(bad("t_web", format!("{tw} m must be less than b = {b} m")));
            }
            if 2.0 * tf >= h {
                return Err(bad(
                    "t_flange",
                    format!("2 t_flange = {} m must be less than h = {h} m", 2.0 * tf),
                ));
            }
            if let Some(l) = liner {
                dim("liner_h", l.h)?;
                dim("liner_b", l.b)?;
                dim("liner_t", l.t)?;
                let tol = 1e-9 * h;
                if l.h > h - 2.0 * tf + tol {
                    return Err(bad(
                        "liner_h",
                        format!(
                            "{} m does not fit inside the channel (at most h - 2 t_flange = {} m)",
                            l.h,
                            h - 2.0 * tf
                        ),
                    ));
                }
                if l.b > b - tw + tol {
                    return Err(bad(
                        "liner_b",
                        format!(
                            "{} m does not fit inside the channel (at most b - t_web = {} m)",
                            l.b,
                            b - tw
                        ),
                    ));
                }
                if l.t >= l.b || 2.0 * l.t >= l.h {
                    return Err(bad(
                        "liner_t",
                        format!("{} m is too thick for a {} x {} m liner", l.t, l.h, l.b),
                    ));
                }
            }
            Ok(channel(h, b, tw, tf, liner.as_ref(), mirror))
        }
        Shape::I {
            h,
            b,
            t_web,
            t_flange,
        } => {
            let (h, b, tw, tf) = (*h, *b, *t_web, *t_flange);
            dim("h", h)?;
            dim("b", b)?;
            dim("t_web", tw)?;
            dim("t_flange", tf)?;
            if tw >= b {
                return Err(bad("t_web", format!("{tw} m must be less than b = {b} m")));
            }
            if 2.0 * tf >= h {
                return Err(bad(
                    "t_flange",
                    format!("2 t_flange = {} m must be less than h = {h} m", 2.0 * tf),
                ));
            }
            Ok(i_section(h, b, tw, tf))
        }
        Shape::Box { h, b, t } => {
            let (h, b, t) = (*h, *b, *t);
            dim("h", h)?;
            dim("b", b)?;
            dim("t", t)?;
            if 2.0 * t >= h.min(b) {
                return Err(bad(
                    "t",
                    format!("2 t = {} m must be less than h and b", 2.0 * t),
                ));
            }
            Ok(box_section(h, b, t))
        }
        Shape::Tube { d, t } => {
            let (d, t) = (*d, *t);
            dim("d", d)?;
            dim("t", t)?;
            if 2.0 * t >= d {
                return Err(bad(
                    "t",
                    format!("2 t = {} m must be less than d = {d} m", 2.0 * t),
                ));
            }
            Ok(tube(d, t))
        }
        Shape::General(g) => {
            pos("A", g.area)?;
            pos("Iy", g.iy)?;
            pos("Iz", g.iz)?;
            pos("J", g.j)?;
            if !(g.cw.is_finite() && g.cw >= 0.0) {
                return Err(bad("Cw", format!("must be >= 0, got {}", g.cw)));
            }
            if let Some([ay, az]) = g.shear_area {
                pos("Asy", ay)?;
                pos("Asz", az)?;
            }
            if !g.shear_centre.iter().all(|v| v.is_finite()) {
                return Err(bad("ys/zs", "must be finite".into()));
            }
            Ok(SectionProps {
                area: g.area,
                iy: g.iy,
                iz: g.iz,
                j: g.j,
                cw: g.cw,
                shear_centre: g.shear_centre,
                shear_area: g.shear_area,
                closed: false,
                points: g.points.clone(),
            })
        }
    }
}

// ---------------------------------------------------------------------------------------------
// exact geometry

/// Axis-aligned rectangle [y0, y1] x [z0, z1].
#[derive(Clone, Copy)]
struct Rect(f64, f64, f64, f64);

/// Area, centroid (y, z), and second moments about the centroid (Iy = int z^2, Iz = int y^2).
fn rect_props(rects: &[Rect]) -> (f64, [f64; 2], f64, f64) {
    let mut a = 0.0;
    let mut sy = 0.0;
    let mut sz = 0.0;
    for r in rects {
        let ar = (r.1 - r.0) * (r.3 - r.2);
        a += ar;
        sy += ar * 0.5 * (r.0 + r.1);
        sz += ar * 0.5 * (r.2 + r.3);
    }
    let c = [sy / a, sz / a];
    let mut iy = 0.0;
    let mut iz = 0.0;
    for r in rects {
        let (w, hh) = (r.1 - r.0, r.3 - r.2);
        let (yc, zc) = (0.5 * (r.0 + r.1) - c[0], 0.5 * (r.2 + r.3) - c[1]);
        iy += w * hh.powi(3) / 12.0 + w * hh * zc * zc;
        iz += hh * w.powi(3) / 12.0 + w * hh * yc * yc;
    }
    (a, c, iy, iz)
}

// ---------------------------------------------------------------------------------------------
// thin-walled centreline model

/// A straight wall of the centreline model from `a` to `b`, thickness `t`. In an open
/// outline, `parent` is the wall whose end `b` is this wall's start `a` (None: the wall starts
/// at a root, where omega = 0 before normalisation); walls run away from the roots, parents
/// before children. In a closed outline the walls form one loop in order.
#[derive(Clone, Copy, Debug)]
struct Wall {
    a: [f64; 2],
    b: [f64; 2],
    t: f64,
    parent: Option<usize>,
}

impl Wall {
    fn len(&self) -> f64 {
        ((self.b[0] - self.a[0]).powi(2) + (self.b[1] - self.a[1]).powi(2)).sqrt()
    }
    fn dir(&self) -> [f64; 2] {
        let l = self.len();
        [(self.b[0] - self.a[0]) / l, (self.b[1] - self.a[1]) / l]
    }
    fn mass(&self) -> f64 {
        self.t * self.len()
    }
}

/// A recovery point: its exact position (for the normal stress, the extreme fibre), the wall
/// and the position along it (0..1) where the thin-walled quantities are read, and the outward
/// normal of the reported face.
struct PointSpec {
    name: &'static str,
    pos: [f64; 2],
    wall: usize,
    lambda: f64,
    normal: [f64; 2],
}

/// Integral of the product of two functions linear along a wall, per unit `t L`.
fn prod(fa: f64, fb: f64, ga: f64, gb: f64) -> f64 {
    fa * ga / 3.0 + (fa * gb + fb * ga) / 6.0 + fb * gb / 3.0
}

/// Thin-walled results for an outline.
struct ThinWalled {
    /// Centreline-model centroid.
    c: [f64; 2],
    iy: f64,
    iz: f64,
    /// Shear centre (absolute coordinates).
    s: [f64; 2],
    /// Normalised omega at the wall ends (a, b).
    omega: Vec<[f64; 2]>,
    cw: f64,
    j_open: f64,
}

/// The 3-point Gauss rule on [0, 1].
const GAUSS3: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

fn open_thin_walled(walls: &[Wall]) -> ThinWalled {
    let a: f64 = walls.iter().map(Wall::mass).sum();
    let sy: f64 = walls
        .iter()
        .map(|w| w.mass() * 0.5 * (w.a[0] + w.b[0]))
        .sum();
    let sz: f64 = walls
        .iter()
        .map(|w| w.mass() * 0.5 * (w.a[1] + w.b[1]))
        .sum();
    let c = [sy / a, sz / a];
    let int2 =
        |f: &dyn Fn([f64; 2]) -> f64, g: &dyn Fn([f64; 2]) -> f64, om: Option<&[[f64; 2]]>| {
            // integral of f*g where f, g are linear functions of position (om: replace f by omega)
            walls
                .iter()
                .enumerate()
                .map(|(k, w)| {
                    let (fa, fb) = match om {
                        Some(o) => (o[k][0], o[k][1]),
                        None => (f(w.a), f(w.b)),
                    };
                    w.mass() * prod(fa, fb, g(w.a), g(w.b))
                })
                .sum::<f64>()
        };
    let yt = |p: [f64; 2]| p[0] - c[0];
    let zt = |p: [f64; 2]| p[1] - c[1];
    let iy = int2(&zt, &zt, None);
    let iz = int2(&yt, &yt, None);
    let iyz = int2(&yt, &zt, None);
    // sectorial coordinate with pole p, zero at the roots
    let sectorial = |p: [f64; 2]| -> Vec<[f64; 2]> {
        let mut om: Vec<[f64; 2]> = Vec::with_capacity(walls.len());
        for w in walls {
            let o0 = w.parent.map_or(0.0, |q| om[q][1]);
            let d = (w.a[0] - p[0]) * (w.b[1] - w.a[1]) - (w.a[1] - p[1]) * (w.b[0] - w.a[0]);
            om.push([o0, o0 + d]);
        }
        om
    };
    // the shear centre: omega_S = omega_C + dy * f1 + dz * f2, with f1 = -(z - z_root),
    // f2 = (y - y_root) per wall chain; solve int omega_S y~ = int omega_S z~ = 0
    let om_c = sectorial(c);
    let om_1 = {
        // omega for pole c + (1, 0) minus omega for pole c
        let o = sectorial([c[0] + 1.0, c[1]]);
        o.iter()
            .zip(&om_c)
            .map(|(x, y)| [x[0] - y[0], x[1] - y[1]])
            .collect::<Vec<_>>()
    };
    let om_2 = {
        let o = sectorial([c[0], c[1] + 1.0]);
        o.iter()
            .zip(&om_c)
            .map(|(x, y)| [x[0] - y[0], x[1] - y[1]])
            .collect::<Vec<_>>()
    };
    let dummy = |_: [f64; 2]| 0.0;
    let m11 = int2(&dummy, &yt, Some(&om_1));
    let m12 = int2(&dummy, &yt, Some(&om_2));
    let m21 = int2(&dummy, &zt, Some(&om_1));
    let m22 = int2(&dummy, &zt, Some(&om_2));
    let r1 = -int2(&dummy, &yt, Some(&om_c));
    let r2 = -int2(&dummy, &zt, Some(&om_c));
    let det = m11 * m22 - m12 * m21;
    let (dy, dz) = if det.abs() > 1e-30 * (m11.abs() + m22.abs()).powi(2) {
        ((r1 * m22 - m12 * r2) / det, (m11 * r2 - m21 * r1) / det)
    } else {
        (0.0, 0.0)
    };
    let _ = iyz;
    let s = [c[0] + dy, c[1] + dz];
    let mut om = sectorial(s);
    let mean = walls
        .iter()
        .zip(&om)
        .map(|(w, o)| w.mass() * 0.5 * (o[0] + o[1]))
        .sum::<f64>()
        / a;
    for o in &mut om {
        o[0] -= mean;
        o[1] -= mean;
    }
    let cw = walls
        .iter()
        .zip(&om)
        .map(|(w, o)| w.mass() * prod(o[0], o[1], o[0], o[1]))
        .sum::<f64>();
    let j_open = walls.iter().map(|w| w.len() * w.t.powi(3) / 3.0).sum();
    ThinWalled {
        c,
        iy,
        iz,
        s,
        omega: om,
        cw,
        j_open,
    }
}

/// Per-wall "downstream" integrals of a linear density `f` (values at the wall ends): the
/// integral over everything beyond the wall's end `b` (its children and their subtrees).
fn beyond(walls: &[Wall], f: &[[f64; 2]]) -> Vec<f64> {
    let n = walls.len();
    let mut own = vec![0.0; n];
    for (k, w) in walls.iter().enumerate() {
        own[k] = w.mass() * 0.5 * (f[k][0] + f[k][1]);
    }
    let mut beyond = vec![0.0; n];
    for k in (0..n).rev() {
        if let Some(p) = walls[k].parent {
            beyond[p] += own[k] + beyond[k];
        }
    }
    beyond
}

/// Open outline: the shear flow at (wall, lambda) in the wall direction for the axial-stress
/// gradient density `f` (d sigma / dx per unit generalised force, linear along walls):
/// `q = integral over the part downstream of the point of f dA`.
fn open_flow(walls: &[Wall], f: &[[f64; 2]], bey: &[f64], wall: usize, lambda: f64) -> f64 {
    let w = &walls[wall];
    let (fa, fb) = (f[wall][0], f[wall][1]);
    let l = lambda;
    w.mass() * ((1.0 - l) * fa + (fb - fa) * (1.0 - l * l) / 2.0) + bey[wall]
}

/// Closed single-cell outline: the shear flow at (wall, lambda) in the loop direction,
/// `q = q_open + q0`, `q_open(s) = -integral_0^s f dA` from the loop start and
/// `q0 = -loop-integral(q_open / t ds) / loop-integral(ds / t)` (no twist: shear through the
/// shear centre).
fn closed_flow(walls: &[Wall], f: &[[f64; 2]]) -> (Vec<f64>, f64) {
    // q_open at the start of each wall and the circulation integral
    let mut q_start = Vec::with_capacity(walls.len());
    let mut q = 0.0;
    let mut circ = 0.0;
    let mut inv_t = 0.0;
    for (k, w) in walls.iter().enumerate() {
        q_start.push(q);
        let (fa, fb) = (f[k][0], f[k][1]);
        let m = w.mass();
        // q_open(mu) = q - m (fa mu + (fb - fa) mu^2 / 2)
        circ += (q - m * (fa / 2.0 + (fb - fa) / 6.0)) * w.len() / w.t;
        inv_t += w.len() / w.t;
        q -= m * 0.5 * (fa + fb);
    }
    (q_start, -circ / inv_t)
}

fn closed_flow_at(
    walls: &[Wall],
    f: &[[f64; 2]],
    qs: &(Vec<f64>, f64),
    wall: usize,
    l: f64,
) -> f64 {
    let w = &walls[wall];
    let (fa, fb) = (f[wall][0], f[wall][1]);
    qs.0[wall] - w.mass() * (fa * l + (fb - fa) * l * l / 2.0) + qs.1
}

/// Shear area `V^2 / integral(q^2 / t ds)` for the flow field `flow(wall, lambda)` of a unit V.
fn shear_area(walls: &[Wall], flow: &dyn Fn(usize, f64) -> f64) -> f64 {
    let mut e = 0.0;
    for (k, w) in walls.iter().enumerate() {
        for (x, wt) in GAUSS3 {
            let q = flow(k, x);
            e += wt * q * q / w.t * w.len();
        }
    }
    1.0 / e
}

fn mirror_y(p: [f64; 2]) -> [f64; 2] {
    [-p[0], p[1]]
}

fn channel(h: f64, b: f64, tw: f64, tf: f64, liner: Option<&Liner>, mirror: bool) -> SectionProps {
    // exact rectangles, canonical (flanges to +y, web outer face at y = 0, mid-height z = 0)
    let mut rects = vec![
        Rect(0.0, tw, -h / 2.0, h / 2.0),
        Rect(tw, b, h / 2.0 - tf, h / 2.0),
        Rect(tw, b, -h / 2.0, -h / 2.0 + tf),
    ];
    let zf = (h - tf) / 2.0;
    let yw = tw / 2.0;
    let mut walls = vec![
        Wall {
            a: [yw, 0.0],
            b: [yw, zf],
            t: tw,
            parent: None,
        },
        Wall {
            a: [yw, zf],
            b: [b, zf],
            t: tf,
            parent: Some(0),
        },
        Wall {
            a: [yw, 0.0],
            b: [yw, -zf],
            t: tw,
            parent: None,
        },
        Wall {
            a: [yw, -zf],
            b: [b, -zf],
            t: tf,
            parent: Some(2),
        },
    ];
    let mut specs = vec![
        PointSpec {
            name: "tip_top",
            pos: [b, h / 2.0],
            wall: 1,
            lambda: 1.0,
            normal: [0.0, 1.0],
        },
        PointSpec {
            name: "corner_top",
            pos: [0.0, h / 2.0],
            wall: 0,
            lambda: 1.0,
            normal: [-1.0, 0.0],
        },
        PointSpec {
            name: "web_mid",
            pos: [0.0, 0.0],
            wall: 0,
            lambda: 0.0,
            normal: [-1.0, 0.0],
        },
        PointSpec {
            name: "corner_bot",
            pos: [0.0, -h / 2.0],
            wall: 2,
            lambda: 1.0,
            normal: [-1.0, 0.0],
        },
        PointSpec {
            name: "tip_bot",
            pos: [b, -h / 2.0],
            wall: 3,
            lambda: 1.0,
            normal: [0.0, -1.0],
        },
    ];
    let mut j_extra = 0.0;
    if let Some(l) = liner {
        let y0 = tw;
        rects.push(Rect(y0, y0 + l.t, -l.h / 2.0, l.h / 2.0));
        rects.push(Rect(y0 + l.t, y0 + l.b, l.h / 2.0 - l.t, l.h / 2.0));
        rects.push(Rect(y0 + l.t, y0 + l.b, -l.h / 2.0, -l.h / 2.0 + l.t));
        let zl = (l.h - l.t) / 2.0;
        let yl = y0 + l.t / 2.0;
        let k = walls.len();
        walls.push(Wall {
            a: [yl, 0.0],
            b: [yl, zl],
            t: l.t,
            parent: None,
        });
        walls.push(Wall {
            a: [yl, zl],
            b: [y0 + l.b, zl],
            t: l.t,
            parent: Some(k),
        });
        walls.push(Wall {
            a: [yl, 0.0],
            b: [yl, -zl],
            t: l.t,
            parent: None,
        });
        walls.push(Wall {
            a: [yl, -zl],
            b: [y0 + l.b, -zl],
            t: l.t,
            parent: Some(k + 2),
        });
        specs.push(PointSpec {
            name: "liner_tip_top",
            pos: [y0 + l.b, l.h / 2.0],
            wall: k + 1,
            lambda: 1.0,
            normal: [0.0, 1.0],
        });
        specs.push(PointSpec {
            name: "liner_corner_top",
            pos: [y0, l.h / 2.0],
            wall: k,
            lambda: 1.0,
            normal: [-1.0, 0.0],
        });
        specs.push(PointSpec {
            name: "liner_corner_bot",
            pos: [y0, -l.h / 2.0],
            wall: k + 2,
            lambda: 1.0,
            normal: [-1.0, 0.0],
        });
        specs.push(PointSpec {
            name: "liner_tip_bot",
            pos: [y0 + l.b, -l.h / 2.0],
            wall: k + 3,
            lambda: 1.0,
            normal: [0.0, -1.0],
        });
        j_extra = 0.0;
    }
    if mirror {
        for r in &mut rects {
            *r = Rect(-r.1, -r.0, r.2, r.3);
        }
        for w in &mut walls {
            w.a = mirror_y(w.a);
            w.b = mirror_y(w.b);
        }
        for s in &mut specs {
            s.pos = mirror_y(s.pos);
            s.normal = mirror_y(s.normal);
        }
    }
    let _ = j_extra;
    open_section(&rects, &walls, &specs)
}

fn i_section(h: f64, b: f64, tw: f64, tf: f64) -> SectionProps {
    let rects = vec![
        Rect(-tw / 2.0, tw / 2.0, -(h / 2.0 - tf), h / 2.0 - tf),
        Rect(-b / 2.0, b / 2.0, h / 2.0 - tf, h / 2.0),
        Rect(-b / 2.0, b / 2.0, -h / 2.0, -h / 2.0 + tf),
    ];
    let zf = (h - tf) / 2.0;
    let walls = vec![
        Wall {
            a: [0.0, 0.0],
            b: [0.0, zf],
            t: tw,
            parent: None,
        },
        Wall {
            a: [0.0, zf],
            b: [b / 2.0, zf],
            t: tf,
            parent: Some(0),
        },
        Wall {
            a: [0.0, zf],
            b: [-b / 2.0, zf],
            t: tf,
            parent: Some(0),
        },
        Wall {
            a: [0.0, 0.0],
            b: [0.0, -zf],
            t: tw,
            parent: None,
        },
        Wall {
            a: [0.0, -zf],
            b: [b / 2.0, -zf],
            t: tf,
            parent: Some(3),
        },
        Wall {
            a: [0.0, -zf],
            b: [-b / 2.0, -zf],
            t: tf,
            parent: Some(3),
        },
    ];
    let specs = vec![
        PointSpec {
            name: "tip_top_yp",
            pos: [b / 2.0, h / 2.0],
            wall: 1,
            lambda: 1.0,
            normal: [0.0, 1.0],
        },
        PointSpec {
            name: "tip_top_yn",
            pos: [-b / 2.0, h / 2.0],
            wall: 2,
            lambda: 1.0,
            normal: [0.0, 1.0],
        },
        PointSpec {
            name: "web_top",
            pos: [0.0, h / 2.0 - tf],
            wall: 0,
            lambda: 1.0,
            normal: [1.0, 0.0],
        },
        PointSpec {
            name: "web_mid",
            pos: [0.0, 0.0],
            wall: 0,
            lambda: 0.0,
            normal: [1.0, 0.0],
        },
        PointSpec {
            name: "web_bot",
            pos: [0.0, -(h / 2.0 - tf)],
            wall: 3,
            lambda: 1.0,
            normal: [1.0, 0.0],
        },
        PointSpec {
            name: "tip_bot_yp",
            pos: [b / 2.0, -h / 2.0],
            wall: 4,
            lambda: 1.0,
            normal: [0.0, -1.0],
        },
        PointSpec {
            name: "tip_bot_yn",
            pos: [-b / 2.0, -h / 2.0],
            wall: 5,
            lambda: 1.0,
            normal: [0.0, -1.0],
        },
    ];
    open_section(&rects, &walls, &specs)
}

/// Properties of an open section from its exact rectangles and centreline walls.
fn open_section(rects: &[Rect], walls: &[Wall], specs: &[PointSpec]) -> SectionProps {
    let (area, c, iy, iz) = rect_props(rects);
    let tw = open_thin_walled(walls);
    // axial-stress gradient densities for unit Vz, Vy and warping torque (centreline model)
    let fz: Vec<[f64; 2]> = walls
        .iter()
        .map(|w| [(w.a[1] - tw.c[1]) / tw.iy, (w.b[1] - tw.c[1]) / tw.iy])
        .collect();
    let fy: Vec<[f64; 2]> = walls
        .iter()
        .map(|w| [(w.a[0] - tw.c[0]) / tw.iz, (w.b[0] - tw.c[0]) / tw.iz])
        .collect();
    let fw: Vec<[f64; 2]> = if tw.cw > 0.0 {
        tw.omega
            .iter()
            .map(|o| [o[0] / tw.cw, o[1] / tw.cw])
            .collect()
    } else {
        vec![[0.0; 2]; walls.len()]
    };
    let (bz, by, bw) = (beyond(walls, &fz), beyond(walls, &fy), beyond(walls, &fw));
    let asz = shear_area(walls, &|k, l| open_flow(walls, &fz, &bz, k, l));
    let asy = shear_area(walls, &|k, l| open_flow(walls, &fy, &by, k, l));
    let j = tw.j_open;
    let points = specs
        .iter()
        .map(|p| {
            let w = &walls[p.wall];
            let om = tw.omega[p.wall][0] + (tw.omega[p.wall][1] - tw.omega[p.wall][0]) * p.lambda;
            let s = w.dir();
            // x cross s (in the section plane): (-s_z, s_y)
            let xs = [-s[1], s[0]];
            let face = if p.normal[0] * xs[0] + p.normal[1] * xs[1] > 0.0 {
                -1.0
            } else {
                1.0
            };
            RecoveryPoint {
                name: p.name.to_string(),
                y: p.pos[0] - c[0],
                z: p.pos[1] - c[1],
                omega: om,
                t: w.t,
                tau_vy: open_flow(walls, &fy, &by, p.wall, p.lambda) / w.t,
                tau_vz: open_flow(walls, &fz, &bz, p.wall, p.lambda) / w.t,
                tau_tsv: face * w.t / j,
                tau_tw: if tw.cw > 0.0 {
                    open_flow(walls, &fw, &bw, p.wall, p.lambda) / w.t
                } else {
                    0.0
                },
            }
        })
        .collect();
    SectionProps {
        area,
        iy,
        iz,
        j,
        cw: tw.cw,
        shear_centre: [tw.s[0] - c[0], tw.s[1] - c[1]],
        shear_area: Some([asy, asz]),
        closed: false,
        points,
    }
}

/// Closed single cell from exact properties, the centreline loop (counter-clockwise) and a
/// torsion shear coefficient per point (shear stress per unit torque, loop direction).
fn closed_section(
    exact: (f64, f64, f64, f64),
    walls: &[Wall],
    specs: &[PointSpec],
    tau_t: &dyn Fn(&Wall) -> f64,
) -> SectionProps {
    let (area, iy, iz, j) = exact;
    // centreline inertias (doubly symmetric about the origin)
    let iyc: f64 = walls
        .iter()
        .map(|w| w.mass() * prod(w.a[1], w.b[1], w.a[1], w.b[1]))
        .sum();
    let izc: f64 = walls
        .iter()
        .map(|w| w.mass() * prod(w.a[0], w.b[0], w.a[0], w.b[0]))
        .sum();
    let fz: Vec<[f64; 2]> = walls.iter().map(|w| [w.a[1] / iyc, w.b[1] / iyc]).collect();
    let fy: Vec<[f64; 2]> = walls.iter().map(|w| [w.a[0] / izc, w.b[0] / izc]).collect();
    let qz = closed_flow(walls, &fz);
    let qy = closed_flow(walls, &fy);
    let asz = shear_area(walls, &|k, l| closed_flow_at(walls, &fz, &qz, k, l));
    let asy = shear_area(walls, &|k, l| closed_flow_at(walls, &fy, &qy, k, l));
    let points = specs
        .iter()
        .map(|p| {
            let w = &walls[p.wall];
            RecoveryPoint {
                name: p.name.to_string(),
                y: p.pos[0],
                z: p.pos[1],
                omega: 0.0,
                t: w.t,
                tau_vy: closed_flow_at(walls, &fy, &qy, p.wall, p.lambda) / w.t,
                tau_vz: closed_flow_at(walls, &fz, &qz, p.wall, p.lambda) / w.t,
                tau_tsv: tau_t(w),
                tau_tw: 0.0,
            }
        })
        .collect();
    SectionProps {
        area,
        iy,
        iz,
        j,
        cw: 0.0,
        shear_centre: [0.0, 0.0],
        shear_area: Some([asy, asz]),
        closed: true,
        points,
    }
}

fn box_section(h: f64, b: f64, t: f64) -> SectionProps {
    let (bi, hi) = (b - 2.0 * t, h - 2.0 * t);
    let area = b * h - bi * hi;
    let iy = (b * h.powi(3) - bi * hi.powi(3)) / 12.0;
    let iz = (h * b.powi(3) - hi * bi.powi(3)) / 12.0;
    let (ya, zc) = ((b - t) / 2.0, (h - t) / 2.0);
    let am = (b - t) * (h - t);
    let j = 4.0 * am * am * t / (2.0 * ((b - t) + (h - t)));
    let w = |a: [f64; 2], bb: [f64; 2]| Wall {
        a,
        b: bb,
        t,
        parent: None,
    };
    let walls = vec![
        w([ya, 0.0], [ya, zc]),
        w([ya, zc], [-ya, zc]),
        w([-ya, zc], [-ya, -zc]),
        w([-ya, -zc], [ya, -zc]),
        w([ya, -zc], [ya, 0.0]),
    ];
    let specs = vec![
        PointSpec {
            name: "corner_top_yp",
            pos: [b / 2.0, h / 2.0],
            wall: 0,
            lambda: 1.0,
            normal: [1.0, 0.0],
        },
        PointSpec {
            name: "flange_mid_top",
            pos: [0.0, h / 2.0],
            wall: 1,
            lambda: 0.5,
            normal: [0.0, 1.0],
        },
        PointSpec {
            name: "corner_top_yn",
            pos: [-b / 2.0, h / 2.0],
            wall: 2,
            lambda: 0.0,
            normal: [-1.0, 0.0],
        },
        PointSpec {
            name: "web_mid_yn",
            pos: [-b / 2.0, 0.0],
            wall: 2,
            lambda: 0.5,
            normal: [-1.0, 0.0],
        },
        PointSpec {
            name: "corner_bot_yn",
            pos: [-b / 2.0, -h / 2.0],
            wall: 2,
            lambda: 1.0,
            normal: [-1.0, 0.0],
        },
        PointSpec {
            name: "flange_mid_bot",
            pos: [0.0, -h / 2.0],
            wall: 3,
            lambda: 0.5,
            normal: [0.0, -1.0],
        },
        PointSpec {
            name: "corner_bot_yp",
            pos: [b / 2.0, -h / 2.0],
            wall: 4,
            lambda: 0.0,
            normal: [1.0, 0.0],
        },
        PointSpec {
            name: "web_mid_yp",
            pos: [b / 2.0, 0.0],
            wall: 0,
            lambda: 0.0,
            normal: [1.0, 0.0],
        },
    ];
    closed_section((area, iy, iz, j), &walls, &specs, &|w| {
        1.0 / (2.0 * am * w.t)
    })
}

fn tube(d: f64, t: f64) -> SectionProps {
    let di = d - 2.0 * t;
    let area = std::f64::consts::PI / 4.0 * (d * d - di * di);
    let i = std::f64::consts::PI / 64.0 * (d.powi(4) - di.powi(4));
    let j = 2.0 * i;
    let r = (d - t) / 2.0;
    const N: usize = 360;
    let pt = |k: usize| {
        let a = 2.0 * std::f64::consts::PI * k as f64 / N as f64;
        [r * a.cos(), r * a.sin()]
    };
    let walls: Vec<Wall> = (0..N)
        .map(|k| Wall {
            a: pt(k),
            b: pt(k + 1),
            t,
            parent: None,
        })
        .collect();
    const NAMES: [&str; 8] = [
        "p000", "p045", "p090", "p135", "p180", "p225", "p270", "p315",
    ];
    let specs: Vec<PointSpec> = (0..8)
        .map(|k| {
            let a = std::f64::consts::FRAC_PI_4 * k as f64;
            let (c, s) = (a.cos(), a.sin());
            PointSpec {
                name: NAMES[k],
                pos: [d / 2.0 * c, d / 2.0 * s],
                wall: k * N / 8,
                lambda: 0.0,
                normal: [c, s],
            }
        })
        .collect();
    // exact torsion stress at the outer surface, T r_o / J, in the loop direction
    closed_section((area, i, i, j), &walls, &specs, &|_| (d / 2.0) / j)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn c300() -> SectionProps {
        compute(
            &Shape::Channel {
                h: 0.300,
                b: 0.080,
                t_web: 0.008,
                t_flange: 0.008,
                liner: None,
            },
            false,
            "c",
        )
        .unwrap()
    }

    /// Thin-walled closed forms for a channel of centreline height hc, flange width bc
    /// (from the web centreline), thicknesses tw, tf: J = (hc tw^3 + 2 bc tf^3)/3,
    /// e = 3 bc^2 tf / (6 bc tf + hc tw) (shear centre from the web centreline, away from
    /// the flanges), Cw = tf bc^3 hc^2 / 12 (3 bc tf + 2 hc tw) / (6 bc tf + hc tw)
    /// (textbook formulas, e.g. Timoshenko & Gere, Theory of Elastic Stability, ch. 5).
    #[test]
    fn val_channel_thin_walled_closed_forms() {
        let s = c300();
        let (hc, bc, t): (f64, f64, f64) = (0.292, 0.076, 0.008);
        let j = (hc * t.powi(3) + 2.0 * bc * t.powi(3)) / 3.0;
        let e = 3.0 * bc * bc * t / (6.0 * bc * t + hc * t);
        let cw = t * bc.powi(3) * hc * hc / 12.0 * (3.0 * bc * t + 2.0 * hc * t)
            / (6.0 * bc * t + hc * t);
        assert!((s.j - j).abs() < 1e-12 * j, "J {} {}", s.j, j);
        assert!((s.cw - cw).abs() < 1e-9 * cw, "Cw {} {}", s.cw, cw);
        // shear centre relative to the web centreline (web centreline at y = 0.004 from the
        // outer face; exact centroid at 16.97 mm from the outer face)
        let yc_outer = (0.300 * 0.008 * 0.004 + 2.0 * 0.072 * 0.008 * (0.008 + 0.036)) / 0.003552;
        let e_model = -(s.shear_centre[0] + yc_outer - 0.004);
        assert!((e_model - e).abs() < 1e-12, "e {} {}", e_model, e);
        assert!(s.shear_centre[1].abs() < 1e-15);
        // reference values of the task: A 3552 mm^2, I 4.2562e7 mm^4, J 7.578e4 mm^4,
        // Cw 2.709e10 mm^6, e 23.2 mm
        assert!((s.area - 3552e-6).abs() < 1e-12);
        assert!((s.iy / 4.2562e-5 - 1.0).abs() < 1e-4);
        assert!((s.j / 7.578e-8 - 1.0).abs() < 1e-3);
        assert!((s.cw / 2.709e-8 - 1.0).abs() < 1e-3);
        assert!((e * 1e3 - 23.2).abs() < 0.05);
        // warping at the flange tip: omega = hc/2 (bc - e)
        let tip = s.points.iter().find(|p| p.name == "tip_top").unwrap();
        assert!((tip.omega.abs() - hc / 2.0 * (bc - e)).abs() < 1e-12);
    }

    /// Shear flows must carry exactly the unit shear force and the unit warping torque.
    #[test]
    fn val_channel_shear_flow_resultants() {
        let s = c300();
        // tau_vz at web mid (max): Q = half web + flange first moment about the centroid
        let (hc, bc, t): (f64, f64, f64) = (0.292, 0.076, 0.008);
        let iyc = t * hc.powi(3) / 12.0 + 2.0 * bc * t * (hc / 2.0).powi(2);
        let q = bc * t * hc / 2.0 + t * (hc / 2.0).powi(2) / 2.0;
        let mid = s.points.iter().find(|p| p.name == "web_mid").unwrap();
        assert!((mid.tau_vz - q / (iyc * t)).abs() < 1e-9 * mid.tau_vz.abs());
        let tip = s.points.iter().find(|p| p.name == "tip_top").unwrap();
        assert_eq!(tip.tau_vz, 0.0);
        assert_eq!(tip.tau_tw, 0.0);
        // St Venant shear at a wall surface: T t / J
        assert!((tip.tau_tsv.abs() - t / s.j).abs() < 1e-9 * t / s.j);
        // warping shear at the top corner (web side): the flange's sectorial first moment
        // S = t bc (omega_tip + omega_corner) / 2 with omega_tip = hc/2 (bc - e),
        // omega_corner = -hc/2 e: tau = T_w S / (Cw t)
        let e = 3.0 * bc * bc * t / (6.0 * bc * t + hc * t);
        let sw = t * bc * (hc / 2.0) * (bc - 2.0 * e) / 2.0;
        let corner = s.points.iter().find(|p| p.name == "corner_top").unwrap();
        let want = sw / (s.cw * t);
        assert!(
            (corner.tau_tw.abs() - want).abs() < 1e-9 * want,
            "{} {}",
            corner.tau_tw,
            want
        );
        // transverse shear at the corner, web side: Vz Q / (I t), Q = bc t hc / 2
        let want = bc * t * hc / 2.0 / (iyc * t);
        assert!((corner.tau_vz - want).abs() < 1e-9 * want);
    }

    /// Doubly symmetric I: Cw = If hc^2 / 2 with If = tf b^3 / 12 per flange.
    #[test]
    fn val_i_section_warping_constant() {
        let s = compute(
            &Shape::I {
                h: 0.2,
                b: 0.1,
                t_web: 0.006,
                t_flange: 0.008,
            },
            false,
            "i",
        )
        .unwrap();
        let hc: f64 = 0.192;
        let cw = 0.008 * 0.1f64.powi(3) / 12.0 * hc * hc / 2.0;
        assert!((s.cw - cw).abs() < 1e-9 * cw);
    }

    #[test]
    fn mirrored_channel_flips_y_and_omega() {
        let shape = Shape::Channel {
            h: 0.3,
            b: 0.08,
            t_web: 0.008,
            t_flange: 0.008,
            liner: None,
        };
        let a = compute(&shape, false, "c").unwrap();
        let b = compute(&shape, true, "c").unwrap();
        assert!((a.cw - b.cw).abs() < 1e-20);
        assert!((a.shear_centre[0] + b.shear_centre[0]).abs() < 1e-15);
        for (p, q) in a.points.iter().zip(&b.points) {
            assert!((p.y + q.y).abs() < 1e-15);
            assert!((p.omega + q.omega).abs() < 1e-15);
        }
    }

    #[test]
    fn box_and_tube_bredt() {
        let b = compute(
            &Shape::Box {
                h: 0.2,
                b: 0.1,
                t: 0.005,
            },
            false,
            "b",
        )
        .unwrap();
        let am = 0.195 * 0.095;
        let j = 4.0 * am * am * 0.005 / (2.0 * (0.195 + 0.095));
        assert!((b.j - j).abs() < 1e-15);
        let t = compute(&Shape::Tube { d: 0.1, t: 0.005 }, false, "t").unwrap();
        // thin tube: max shear from V is 2 V / A (exact for a thin ring); 360-gon: 1e-4
        let p = t.points.iter().find(|p| p.name == "p000").unwrap();
        let thin_a = std::f64::consts::PI * 0.095 * 0.005;
        assert!(
            (p.tau_vz.abs() * thin_a / 2.0 - 1.0).abs() < 1e-4,
            "{}",
            p.tau_vz
        );
        // thin ring: shear area A / 2 (form factor 2)
        let [asy, asz] = t.shear_area.unwrap();
        assert!((asy / (thin_a / 2.0) - 1.0).abs() < 1e-4, "{asy}");
        assert!((asz / (thin_a / 2.0) - 1.0).abs() < 1e-4, "{asz}");
    }
}
