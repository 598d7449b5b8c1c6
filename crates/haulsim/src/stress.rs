//! Stress at frame locations from the bearing loads: the unit-load superposition that FE
//! fatigue codes (nCode) perform.
//!
//! A [`LocationTable`] holds, for each location, one influence coefficient per load channel:
//! the stress there under a unit load in that channel [Pa/N]. The stress history is
//! `sigma(t) = sum_j c_j F_j(t)`, with `F_j` the *total* load (static + dynamic), so the mean
//! stress is right when a mean-stress correction is used.
//!
//! The table is the interface to any structural model: a CSV with the columns
//! `location, region, x_m, y_m, z_m` and then one column `<CHANNEL>_Pa_per_N` per load channel
//! (`FSA_Pa_per_N`, ...), where `<CHANNEL>_N` is a column of `loads.csv`. It can come from any
//! FE code (unit-load cases with inertia relief), from the built-in side-rail estimate
//! ([`builtin_table`], documented in `docs/fatigue.md`), or later from haulsim's own beam model.

use std::path::Path;

use crate::bounded::quote;
use crate::error::{Error, Result};

/// Suffix of an influence-coefficient column.
pub const COEFF_SUFFIX: &str = "_Pa_per_N";
/// Suffix of a shear-stress influence-coefficient column (`FSA_shear_Pa_per_N`).
pub const SHEAR_SUFFIX: &str = "_shear_Pa_per_N";
/// Name of the optional S-N detail column.
pub const DETAIL_COLUMN: &str = "detail";

/// One frame location.
#[derive(Debug, Clone, PartialEq)]
pub struct Location {
    /// Unique name.
    pub name: String,
    /// Region of the frame (for grouping and life maps).
    pub region: String,
    /// Position: x rearwards from the body CG [m].
    pub x: f64,
    /// Position: y to the left [m].
    pub y: f64,
    /// Position: z up from the side-rail neutral axis [m].
    pub z: f64,
    /// Stress per unit load, one per channel of the table [Pa/N].
    pub coeff: Vec<f64>,
    /// Shear stress per unit load at the same point, one per channel [Pa/N]; empty when the
    /// table has no shear columns (the normal stress alone is counted).
    pub shear: Vec<f64>,
    /// S-N detail class name (`[fatigue.details.<name>]`); empty = the `[fatigue.sn]` curve.
    pub detail: String,
}

/// Influence coefficients of a set of locations.
#[derive(Debug, Clone, PartialEq)]
pub struct LocationTable {
    /// Load channel names (without the `_N` unit suffix), e.g. `FSA`.
    pub channels: Vec<String>,
    /// The locations.
    pub locations: Vec<Location>,
    /// Where the table came from.
    pub source: String,
}

impl LocationTable {
    /// Reads a location table CSV of at most [`crate::bounded::MAX_TABLE_BYTES`].
    pub fn from_csv(path: &Path) -> Result<LocationTable> {
        Self::from_csv_limited(path, false)
    }

    /// Reads a location table CSV; without `allow_large` (`--allow-large`) it may have at
    /// most [`crate::bounded::MAX_TABLE_BYTES`].
    pub fn from_csv_limited(path: &Path, allow_large: bool) -> Result<LocationTable> {
        let limit = if allow_large {
            u64::MAX
        } else {
            crate::bounded::MAX_TABLE_BYTES
        };
        let text =
            crate::input::read_text(path, limit, "a location table", " (pass --allow-large)")?;
        Self::parse(&text, path)
    }

    /// Parses location table CSV text; `path` names it in messages.
    pub fn parse(text: &str, path: &Path) -> Result<LocationTable> {
        let mut rdr = csv::ReaderBuilder::new()
            .trim(csv::Trim::All)
            .comment(Some(b'#'))
            .from_reader(text.as_bytes());
        let headers = rdr
            .headers()
            .map_err(|e| {
                Error::input(
                    path,
                    format!("cannot read the header: {}", quote(&e.to_string())),
                )
            })?
            .clone();
        let header_line = headers.position().map_or(1, |p| p.line() as usize);
        crate::bounded::unique_headers(&headers.iter().collect::<Vec<_>>())
            .map_err(|m| Error::input_at(path, Some(header_line), None, m))?;
        let fixed = ["location", "region", "x_m", "y_m", "z_m"];
        for (i, want) in fixed.iter().enumerate() {
            match headers.get(i) {
                Some(h) if h == *want => {}
                Some(h) => {
                    return Err(Error::input_at(
                        path,
                        Some(header_line),
                        Some(&(i + 1).to_string()),
                        format!(
                            "column {} is `{}`, expected `{want}` (header: {})",
                            i + 1,
                            quote(h),
                            fixed.join(", ")
                        ),
                    ));
                }
                None => {
                    return Err(Error::input_at(
                        path,
                        Some(header_line),
                        Some(want),
                        format!("missing column `{want}`"),
                    ));
                }
            }
        }
        // After the fixed columns: an optional `detail` column, the normal-stress columns
        // `<CH>_Pa_per_N` and optionally one shear column `<CH>_shear_Pa_per_N` per channel.
        let mut channels: Vec<String> = Vec::new();
        let mut normal_col: Vec<usize> = Vec::new();
        let mut shear_cols: Vec<(String, usize)> = Vec::new();
        let mut detail_col = None;
        for (i, h) in headers.iter().enumerate().skip(fixed.len()) {
            if h == DETAIL_COLUMN {
                if detail_col.is_some() {
                    return Err(Error::input_at(
                        path,
                        Some(header_line),
                        Some(h),
                        "repeated column",
                    ));
                }
                detail_col = Some(i);
                continue;
            }
            if let Some(ch) = h.strip_suffix(SHEAR_SUFFIX) {
                if ch.is_empty() || shear_cols.iter().any(|(c, _)| c == ch) {
                    return Err(Error::input_at(
                        path,
                        Some(header_line),
                        Some(h),
                        "empty or repeated channel",
                    ));
                }
                shear_cols.push((ch.to_string(), i));
                continue;
            }
            let ch = h.strip_suffix(COEFF_SUFFIX).ok_or_else(|| {
                Error::input_at(
                    path,
                    Some(header_line),
                    Some(&quote(h)),
                    format!("expected a coefficient column named <CHANNEL>{COEFF_SUFFIX} (or <CHANNEL>{SHEAR_SUFFIX}, or `{DETAIL_COLUMN}`), e.g. FSA{COEFF_SUFFIX}"),
                )
            })?;
            if ch.is_empty() || channels.iter().any(|c| c == ch) {
                return Err(Error::input_at(
                    path,
                    Some(header_line),
                    Some(h),
                    "empty or repeated channel",
                ));
            }
            channels.push(ch.to_string());
            normal_col.push(i);
        }
        if channels.is_empty() {
            return Err(Error::input(
                path,
                "no coefficient columns (<CHANNEL>_Pa_per_N)",
            ));
        }
        // Shear columns: none, or exactly one per channel.
        let mut shear_col: Vec<usize> = Vec::new();
        if !shear_cols.is_empty() {
            for c in &channels {
                match shear_cols.iter().find(|(s, _)| s == c) {
                    Some((_, i)) => shear_col.push(*i),
                    None => {
                        return Err(Error::input_at(
                            path,
                            Some(header_line),
                            Some(&format!("{c}{SHEAR_SUFFIX}")),
                            format!(
                                "missing column: a table with shear columns needs one per channel ({})",
                                channels.join(", ")
                            ),
                        ));
                    }
                }
            }
            if let Some((c, _)) = shear_cols.iter().find(|(s, _)| !channels.contains(s)) {
                return Err(Error::input_at(
                    path,
                    Some(header_line),
                    Some(&format!("{c}{SHEAR_SUFFIX}")),
                    format!("shear column without the normal-stress column {c}{COEFF_SUFFIX}"),
                ));
            }
        }
        let mut locations: Vec<Location> = Vec::new();
        let mut names = std::collections::HashSet::new();
        let mut line = header_line;
        for rec in rdr.records() {
            line += 1;
            let rec = rec.map_err(|e| {
                let l = e.position().map_or(line, |p| p.line() as usize);
                Error::input_at(path, Some(l), None, quote(&e.to_string()))
            })?;
            line = rec.position().map_or(line, |p| p.line() as usize);
            if rec.len() != headers.len() {
                return Err(Error::input_at(
                    path,
                    Some(line),
                    None,
                    format!("{} fields, expected {}", rec.len(), headers.len()),
                ));
            }
            let num = |i: usize| -> Result<f64> {
                let s = rec.get(i).unwrap_or("");
                let column = headers.get(i).unwrap_or("");
                let v: f64 = s.parse().map_err(|_| {
                    Error::input_at(
                        path,
                        Some(line),
                        Some(&quote(column)),
                        format!("`{}` is not a number", quote(s)),
                    )
                })?;
                if !v.is_finite() {
                    return Err(Error::input_at(
                        path,
                        Some(line),
                        Some(&quote(column)),
                        format!("{v} is not finite"),
                    ));
                }
                crate::plausibility::check_column_value("location table", column, v)
                    .map_err(|m| Error::input_at(path, Some(line), Some(&quote(column)), m))?;
                Ok(v)
            };
            let name = rec.get(0).unwrap_or("").to_string();
            if name.is_empty() {
                return Err(Error::input_at(
                    path,
                    Some(line),
                    Some("location"),
                    "empty name",
                ));
            }
            if !names.insert(name.clone()) {
                return Err(Error::input_at(
                    path,
                    Some(line),
                    Some("location"),
                    format!("location `{}` repeated", quote(&name)),
                ));
            }
            let coeff = normal_col
                .iter()
                .map(|&i| num(i))
                .collect::<Result<Vec<f64>>>()?;
            let shear = shear_col
                .iter()
                .map(|&i| num(i))
                .collect::<Result<Vec<f64>>>()?;
            locations.push(Location {
                name,
                region: rec.get(1).unwrap_or("").to_string(),
                x: num(2)?,
                y: num(3)?,
                z: num(4)?,
                coeff,
                shear,
                detail: detail_col
                    .and_then(|i| rec.get(i))
                    .unwrap_or("")
                    .to_string(),
            });
        }
        if locations.is_empty() {
            return Err(Error::input(
                path,
                "no locations (the table has a header only)",
            ));
        }
        Ok(LocationTable {
            channels,
            locations,
            source: path.display().to_string(),
        })
    }

    /// Whether the locations carry shear coefficients.
    pub fn has_shear(&self) -> bool {
        self.locations.first().is_some_and(|l| !l.shear.is_empty())
    }

    /// Whether any location names an S-N detail class.
    pub fn has_details(&self) -> bool {
        self.locations.iter().any(|l| !l.detail.is_empty())
    }

    /// Writes the table as CSV text (`detail` and shear columns when the table has them);
    /// parsing it gives the same table.
    pub fn to_csv(&self) -> String {
        let mut s = String::from("location,region,x_m,y_m,z_m");
        let details = self.has_details();
        let shear = self.has_shear();
        if details {
            s.push_str(&format!(",{DETAIL_COLUMN}"));
        }
        for c in &self.channels {
            s.push_str(&format!(",{c}{COEFF_SUFFIX}"));
        }
        if shear {
            for c in &self.channels {
                s.push_str(&format!(",{c}{SHEAR_SUFFIX}"));
            }
        }
        s.push('\n');
        for l in &self.locations {
            s.push_str(&format!(
                "{},{},{},{},{}",
                crate::life::csv_text(&l.name),
                crate::life::csv_text(&l.region),
                l.x,
                l.y,
                l.z
            ));
            if details {
                s.push_str(&format!(",{}", crate::life::csv_text(&l.detail)));
            }
            for c in l.coeff.iter().chain(if shear { &l.shear[..] } else { &[] }) {
                s.push_str(&format!(",{c:e}"));
            }
            s.push('\n');
        }
        s
    }

    /// For each table channel, the index of `<CHANNEL>_N` among `load_columns`; an error names
    /// the channels the loads do not have.
    pub fn match_channels(&self, load_columns: &[&str], loads_name: &str) -> Result<Vec<usize>> {
        let mut idx = Vec::with_capacity(self.channels.len());
        let mut missing = Vec::new();
        for c in &self.channels {
            let want = format!("{c}_N");
            match load_columns.iter().position(|h| *h == want) {
                Some(i) => idx.push(i),
                None => missing.push(want),
            }
        }
        if missing.is_empty() {
            Ok(idx)
        } else {
            Err(Error::input(
                &self.source,
                format!(
                    "the location table's channels {} are not columns of {loads_name} (it has: {})",
                    missing.join(", "),
                    load_columns.join(", ")
                ),
            ))
        }
    }
}

/// Side-rail section: a channel (C-section) of height h, flange width b, thickness t, optionally
/// with an inner liner of the same shape nested inside it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RailSection {
    /// Web height h [m].
    pub height: f64,
    /// Flange width b [m].
    pub flange: f64,
    /// Wall thickness t [m].
    pub thickness: f64,
}

impl RailSection {
    /// Second moment of area about the horizontal centroidal axis [m^4] (thin-walled channel:
    /// web t h^3/12 plus two flanges of area b t at distance (h - t)/2).
    pub fn second_moment(&self) -> f64 {
        let (h, b, t) = (self.height, self.flange, self.thickness);
        let hw = h - 2.0 * t;
        t * hw.powi(3) / 12.0 + 2.0 * (b * t.powi(3) / 12.0 + b * t * ((h - t) / 2.0).powi(2))
    }

    /// Cross-section area [m^2].
    pub fn area(&self) -> f64 {
        let (h, b, t) = (self.height, self.flange, self.thickness);
        (h - 2.0 * t) * t + 2.0 * b * t
    }
}

/// Geometry of the built-in side-rail estimate. Positions x rearwards from the body CG [m].
#[derive(Debug, Clone, PartialEq)]
pub struct RailModel {
    /// Front end of the rails [m].
    pub front_end: f64,
    /// Rear end of the rails [m].
    pub rear_end: f64,
    /// Where the inner liner (main-sub frame connection) begins [m].
    pub liner_start: f64,
    /// Main rail section.
    pub rail: RailSection,
    /// Inner liner section (added behind `liner_start`).
    pub liner: RailSection,
    /// Distance of the balance-shaft axis below the rail neutral axis [m].
    pub shaft_drop: f64,
    /// Half spacing of the two rails (y of the left rail) [m].
    pub half_rail_spacing: f64,
    /// Front spring seat x (= -a) [m].
    pub x_front: f64,
    /// Balance shaft x (= b) [m].
    pub x_shaft: f64,
}

impl RailModel {
    /// The estimate for a truck with CG-to-front-axle `a` and CG-to-balance-shaft `b` [m].
    pub fn for_truck(a: f64, b: f64) -> RailModel {
        RailModel {
            front_end: -a - 1.3,
            rear_end: b + 1.8,
            liner_start: 0.8,
            rail: RailSection {
                height: 0.300,
                flange: 0.080,
                thickness: 0.008,
            },
            liner: RailSection {
                height: 0.284,
                flange: 0.072,
                thickness: 0.006,
            },
            shaft_drop: 0.30,
            half_rail_spacing: 0.43,
            x_front: -a,
            x_shaft: b,
        }
    }

    fn length(&self) -> f64 {
        self.rear_end - self.front_end
    }

    /// Section modulus and area at x (rail, plus liner behind `liner_start`) [m^3], [m^2],
    /// and the extreme-fibre distance [m].
    fn section_at(&self, x: f64) -> (f64, f64, f64) {
        let c = self.rail.height / 2.0;
        let (i, a) = if x >= self.liner_start {
            (
                self.rail.second_moment() + self.liner.second_moment(),
                self.rail.area() + self.liner.area(),
            )
        } else {
            (self.rail.second_moment(), self.rail.area())
        };
        (i / c, a, c)
    }

    /// Sagging bending moment [N m] at `x` in a free-free rail of uniform mass under a unit
    /// upward force at `xj`, balanced by its rigid-body inertia (inertia relief). Closed form of
    /// twice integrating the load `delta(x - xj) - (1/l) [1 + 12 (sj - l/2)(s - l/2) / l^2]`.
    pub fn moment_unit_force(&self, xj: f64, x: f64) -> f64 {
        let l = self.length();
        let s = (x - self.front_end).clamp(0.0, l);
        let sj = xj - self.front_end;
        let c = sj - l / 2.0;
        (s - sj).max(0.0)
            - (s * s / 2.0 + 12.0 * c / (l * l) * (s.powi(3) / 6.0 - l * s * s / 4.0)) / l
    }

    /// Sagging bending moment [N m] at `x` under a unit couple at `xj` (internal moment jumps
    /// by +1 there), balanced by pitch inertia relief.
    pub fn moment_unit_couple(&self, xj: f64, x: f64) -> f64 {
        let l = self.length();
        let s = (x - self.front_end).clamp(0.0, l);
        let sj = xj - self.front_end;
        let step = if s >= sj { 1.0 } else { 0.0 };
        step + 12.0 / l.powi(3) * (s.powi(3) / 6.0 - l * s * s / 4.0)
    }

    /// Axial force [N] (tension positive) at `x` under a unit rearward (+x) force at `xj`,
    /// balanced by longitudinal inertia relief.
    pub fn axial_unit_force(&self, xj: f64, x: f64) -> f64 {
        let l = self.length();
        let s = (x - self.front_end).clamp(0.0, l);
        let sj = xj - self.front_end;
        let step = if s >= sj { 1.0 } else { 0.0 };
        -(step - s / l)
    }
}

/// Stations of the built-in table: (name, region, x [m] given a and b).
fn stations(a: f64, b: f64) -> Vec<(&'static str, &'static str, f64)> {
    vec![
        ("front_hanger", "front spring bracket", -a - 0.6),
        ("front_spring_seat", "front spring bracket", -a),
        ("front_rear_hanger", "front spring bracket", -a + 0.6),
        ("engine_support", "engine support beam", -a + 1.1),
        ("second_crossmember", "second crossmember", -0.6),
        ("third_crossmember", "third crossmember", 0.3),
        ("liner_front_end", "main-sub frame connecting plate", 0.8),
        ("fourth_crossmember", "fourth crossmember", b - 0.6),
        ("shaft_bracket_front", "balance shaft bracket", b - 0.25),
        ("shaft_bracket", "balance shaft bracket", b),
        ("shaft_bracket_rear", "balance shaft bracket", b + 0.25),
        ("rear_crossmember", "rear crossmember", b + 1.2),
    ]
}

/// The built-in location table: bending (and axial) stress in the flanges of the two side rails
/// at twelve stations, per unit bearing load, from [`RailModel`]. Channels FSA, FSB, FSC, FSD
/// (vertical, upward on the frame) and FCH, FDH (horizontal at the balance shaft, rearward).
/// Each rail carries the loads of its own side; the crossmembers' torsional coupling is
/// neglected (a later 3-D beam model replaces this estimate). Derivation: `docs/fatigue.md`.
pub fn builtin_table(a: f64, b: f64) -> LocationTable {
    let m = RailModel::for_truck(a, b);
    let channels: Vec<String> = ["FSA", "FSB", "FSC", "FSD", "FCH", "FDH"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    let mut locations = Vec::new();
    for (side, y, sign_idx) in [
        ("L", m.half_rail_spacing, 0usize),
        ("R", -m.half_rail_spacing, 1usize),
    ] {
        for (name, region, x) in stations(a, b) {
            let (w, area, c) = m.section_at(x);
            for (flange, z, fibre) in [("bottom", -c, 1.0), ("top", c, -1.0)] {
                // Bending stress at a fibre: sagging moment puts the bottom flange in tension.
                let bend = |moment: f64| fibre * moment / w;
                let fv = bend(m.moment_unit_force(m.x_front, x));
                let fc = bend(m.moment_unit_force(m.x_shaft, x));
                // Rearward force at the shaft, shaft_drop below the neutral axis: an axial force
                // and a couple -shaft_drop (N m per N) about the rail axis.
                let fh = m.axial_unit_force(m.x_shaft, x) / area
                    + bend(-m.shaft_drop * m.moment_unit_couple(m.x_shaft, x));
                let mut coeff = vec![0.0; 6];
                coeff[sign_idx] = fv; // FSA (left) or FSB (right)
                coeff[2 + sign_idx] = fc; // FSC or FSD
                coeff[4 + sign_idx] = fh; // FCH or FDH
                locations.push(Location {
                    name: format!("{side}_{name}_{flange}"),
                    region: region.to_string(),
                    x,
                    y,
                    z,
                    coeff,
                    shear: Vec::new(),
                    detail: String::new(),
                });
            }
        }
    }
    LocationTable {
        channels,
        locations,
        source: "built-in side-rail estimate (docs/fatigue.md)".to_string(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn model() -> RailModel {
        RailModel::for_truck(2.46, 2.015)
    }

    /// Slow reference: bending moment by numerically integrating the load twice (midpoint rule
    /// on a fine grid), with the inertia relief computed from the rigid-body equations.
    fn moment_numeric(m: &RailModel, xj: f64, x: f64) -> f64 {
        let n = 200_000;
        let l = m.length();
        let h = l / n as f64;
        let mass = 1.0;
        let mu = mass / l;
        let xbar = m.front_end + l / 2.0;
        let a0 = 1.0 / mass;
        let alpha = (xj - xbar) / (mass * l * l / 12.0);
        let mut v = 0.0;
        let mut mom = 0.0;
        let mut passed = false;
        for i in 0..n {
            let xs = m.front_end + (i as f64 + 0.5) * h;
            if xs > x {
                break;
            }
            if !passed && xs >= xj {
                v += 1.0;
                passed = true;
            }
            v -= mu * (a0 + alpha * (xs - xbar)) * h;
            mom += v * h;
        }
        mom
    }

    #[test]
    fn val_unit_force_moment_matches_numeric_integration() {
        let m = model();
        for xj in [m.x_front, m.x_shaft, 0.0] {
            for x in [-3.0, -2.0, -0.5, 0.7, 1.9, 2.5, 3.5] {
                let a = m.moment_unit_force(xj, x);
                let b = moment_numeric(&m, xj, x);
                // Midpoint integration with h = l/2e5 ~ 4e-5 m: error below 1e-4 N m per N.
                assert!((a - b).abs() < 1e-4, "xj {xj} x {x}: {a} vs {b}");
            }
        }
    }

    #[test]
    fn free_ends_carry_no_moment() {
        // Equilibrium with inertia relief: shear and moment vanish at both free ends.
        let m = model();
        for xj in [m.x_front, m.x_shaft, 0.3] {
            assert!(m.moment_unit_force(xj, m.front_end).abs() < 1e-12);
            assert!(m.moment_unit_force(xj, m.rear_end).abs() < 1e-12);
            assert!(m.moment_unit_couple(xj, m.rear_end).abs() < 1e-12);
            assert!(m.axial_unit_force(xj, m.rear_end).abs() < 1e-12);
        }
    }

    #[test]
    fn val_channel_section_properties() {
        // 300 x 80 x 8 channel: hand calculation. Web 284 x 8: 8*284^3/12 = 15.27e6 mm^4;
        // flanges: 2*(80*8^3/12 + 640*146^2) = 27.29e6 mm^4; total 42.56e6 mm^4 = 4.256e-5 m^4.
        let r = model().rail;
        assert!(
            (r.second_moment() - 4.2562e-5).abs() < 2e-8,
            "{}",
            r.second_moment()
        );
        assert!((r.area() - (0.284 * 0.008 + 2.0 * 0.08 * 0.008)).abs() < 1e-15);
    }

    #[test]
    fn builtin_table_roundtrips_through_csv() {
        let t = builtin_table(2.46, 2.015);
        assert_eq!(t.locations.len(), 48);
        let back = LocationTable::parse(&t.to_csv(), Path::new("t.csv")).unwrap();
        assert_eq!(back.channels, t.channels);
        for (a, b) in back.locations.iter().zip(&t.locations) {
            assert_eq!(a.name, b.name);
            for (x, y) in a.coeff.iter().zip(&b.coeff) {
                assert!((x - y).abs() <= 1e-15 * x.abs().max(1e-30));
            }
        }
    }

    #[test]
    fn bad_tables_name_row_and_column() {
        let p = Path::new("loc.csv");
        let cases = [
            ("location,region,x_m,y_m\n", "z_m"),
            ("location,region,x_m,y_m,z_m\n", "no coefficient"),
            ("location,region,x_m,y_m,z_m,FSA\n", "FSA"),
            ("location,region,x_m,y_m,z_m,FSA_Pa_per_N\n", "no locations"),
            (
                "location,region,x_m,y_m,z_m,FSA_Pa_per_N\na,r,0,0,0,abc\n",
                "line 2, column `FSA_Pa_per_N`",
            ),
            (
                "location,region,x_m,y_m,z_m,FSA_Pa_per_N\na,r,0,0,0,NaN\n",
                "not finite",
            ),
            (
                "location,region,x_m,y_m,z_m,FSA_Pa_per_N\na,r,0,0,0,1\na,r,0,0,0,1\n",
                "repeated",
            ),
        ];
        for (text, want) in cases {
            let e = LocationTable::parse(text, p).expect_err(text);
            assert!(e.to_string().contains(want), "{text:?}: {e}");
            assert!(e.is_input_error());
        }
        let t = LocationTable::parse("location,region,x_m,y_m,z_m,FXX_Pa_per_N\na,r,0,0,0,1\n", p)
            .unwrap();
        let e = t
            .match_channels(&["t_s", "FSA_N"], "loads.csv")
            .unwrap_err();
        assert!(e.to_string().contains("FXX_N"), "{e}");
    }
}
