//! Frame drawings: a fatigue-life contour (`life.png`) and a region map (`frame.png`) of a beam
//! frame, drawn from a plain description ([`FrameDrawing`]) so any FE model can feed them.
//!
//! `life.png` shows the frame in top view (x-y) and side view (x-z) and, zoomed, the underside
//! of one area (by default the balance shaft), every element as a thick band coloured by the
//! log10 life of its worst recovery point on a red-yellow-blue scale (red = short life) with a
//! colour bar, region labels, and the ten weakest locations numbered in the views and listed
//! in a table. `frame.png` draws the same views with each region in its own colour and a
//! legend. Axes are to scale (equal metres per pixel in x and y of each view).
//!
//! Units: positions in metres in the frame's axes (x rearwards, y left, z up), lives in km.

use std::collections::BTreeMap;
use std::path::Path;

use plotters::coord::types::RangedCoordf64;
use plotters::coord::{ReverseCoordTranslate, Shift};
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};

use crate::error::{Error, Result};
use crate::frame_check::FrameFile;

/// One drawn element: a straight piece of a member.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Start point \[m\].
    pub a: [f64; 3],
    /// End point \[m\].
    pub b: [f64; 3],
    /// Region name.
    pub region: String,
    /// Whether the element has stress-recovery points (is assessed for fatigue); elements
    /// that are not (links, mass struts) are drawn thin.
    pub assessed: bool,
    /// Life of the element's worst recovery point \[km\]: `f64::INFINITY` = no damage, NaN =
    /// no result (drawn thin and grey in `life.png`).
    pub life_km: f64,
}

/// A recovery point with its life.
#[derive(Debug, Clone, PartialEq)]
pub struct LifePoint {
    /// Location name (e.g. `rail_L_07/1/j/tip_bot`).
    pub name: String,
    /// Region name.
    pub region: String,
    /// Position \[m\].
    pub pos: [f64; 3],
    /// Life \[km\] (`f64::INFINITY` = no damage).
    pub life_km: f64,
}

/// What to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameDrawing {
    /// Title (scenario, road, what the lives mean).
    pub title: String,
    /// The elements.
    pub segments: Vec<Segment>,
    /// The recovery points; the ten weakest are marked and listed.
    pub points: Vec<LifePoint>,
    /// The top view shows the segments with both ends at `z ≤ top_view_max_z` \[m\] (parts
    /// above the rails, such as a subframe, would hide them; the side view shows them).
    pub top_view_max_z: f64,
    /// Centre of the zoomed underside view, x \[m\].
    pub zoom_x: f64,
    /// Half length of the zoom window along x \[m\].
    pub zoom_half_length: f64,
    /// Name of the zoomed area (for the panel title).
    pub zoom_name: String,
}

impl FrameDrawing {
    /// A drawing of every member of a frame file, split into its elements, all lives NaN
    /// (no result yet); fill the lives with [`FrameDrawing::set_lives`]. The zoom window is
    /// centred on `zoom_x`.
    pub fn from_frame_file(f: &FrameFile, title: &str, zoom_x: f64, zoom_name: &str) -> Self {
        let mut segments = Vec::new();
        for m in &f.members {
            let (Some(a), Some(b)) = (f.node_pos(&m.from), f.node_pos(&m.to)) else {
                continue;
            };
            let assessed = f.section_is_assessed(&m.section);
            let n = m.divisions.unwrap_or(1).max(1);
            for k in 0..n {
                let t0 = k as f64 / n as f64;
                let t1 = (k + 1) as f64 / n as f64;
                let lerp = |t: f64| [0, 1, 2].map(|i| a[i] + t * (b[i] - a[i]));
                segments.push(Segment {
                    a: lerp(t0),
                    b: lerp(t1),
                    region: m.region.clone(),
                    assessed,
                    life_km: f64::NAN,
                });
            }
        }
        FrameDrawing {
            title: title.to_string(),
            segments,
            points: Vec::new(),
            top_view_max_z: 0.2,
            zoom_x,
            zoom_half_length: 0.85,
            zoom_name: zoom_name.to_string(),
        }
    }

    /// Sets every segment's life to the shortest life of the points within `radius` \[m\] of
    /// the segment (points of other regions do not count); segments without a point stay
    /// not assessed.
    pub fn set_lives(&mut self, radius: f64) {
        for s in &mut self.segments {
            let mut best = f64::NAN;
            for p in &self.points {
                if p.region == s.region && dist_to_segment(p.pos, s.a, s.b) <= radius {
                    best = if best.is_nan() {
                        p.life_km
                    } else {
                        best.min(p.life_km)
                    };
                }
            }
            s.life_km = best;
        }
    }

    /// The `n` weakest points with finite life, at least `min_gap` \[m\] apart (of points
    /// closer together only the weakest is kept), weakest first.
    pub fn weakest(&self, n: usize, min_gap: f64) -> Vec<&LifePoint> {
        let mut v: Vec<&LifePoint> = self
            .points
            .iter()
            .filter(|p| p.life_km.is_finite() && p.life_km > 0.0)
            .collect();
        v.sort_by(|a, b| a.life_km.total_cmp(&b.life_km).then(a.name.cmp(&b.name)));
        let mut out: Vec<&LifePoint> = Vec::new();
        for p in v {
            if out.len() == n {
                break;
            }
            if out.iter().all(|q| dist(q.pos, p.pos) >= min_gap) {
                out.push(p);
            }
        }
        out
    }
}

fn dist(a: [f64; 3], b: [f64; 3]) -> f64 {
    ((a[0] - b[0]).powi(2) + (a[1] - b[1]).powi(2) + (a[2] - b[2]).powi(2)).sqrt()
}

fn dist_to_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> f64 {
    let ab = [b[0] - a[0], b[1] - a[1], b[2] - a[2]];
    let l2 = ab[0] * ab[0] + ab[1] * ab[1] + ab[2] * ab[2];
    let t = if l2 > 0.0 {
        (((p[0] - a[0]) * ab[0] + (p[1] - a[1]) * ab[1] + (p[2] - a[2]) * ab[2]) / l2)
            .clamp(0.0, 1.0)
    } else {
        0.0
    };
    dist(p, [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]])
}

// ---------------------------------------------------------------- colours

/// ColorBrewer RdYlBu (11 classes), red (short life) to blue (long life).
const RDYLBU: [(u8, u8, u8); 11] = [
    (165, 0, 38),
    (215, 48, 39),
    (244, 109, 67),
    (253, 174, 97),
    (254, 224, 144),
    (255, 255, 191),
    (224, 243, 248),
    (171, 217, 233),
    (116, 173, 209),
    (69, 117, 180),
    (49, 54, 149),
];

/// The colour of `t` in [0, 1] on the red-yellow-blue scale (0 red, 1 blue).
pub fn life_colour(t: f64) -> RGBColor {
    let t = if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        1.0
    };
    let x = t * (RDYLBU.len() - 1) as f64;
    let i = (x.floor() as usize).min(RDYLBU.len() - 2);
    let f = x - i as f64;
    let (a, b) = (RDYLBU[i], RDYLBU[i + 1]);
    let mix = |p: u8, q: u8| (p as f64 + f * (q as f64 - p as f64)).round() as u8;
    RGBColor(mix(a.0, b.0), mix(a.1, b.1), mix(a.2, b.2))
}

/// Qualitative palette for regions (Tableau 20, darker tones first).
const REGION_PALETTE: [(u8, u8, u8); 20] = [
    (31, 119, 180),
    (255, 127, 14),
    (44, 160, 44),
    (214, 39, 40),
    (148, 103, 189),
    (140, 86, 75),
    (227, 119, 194),
    (127, 127, 127),
    (188, 189, 34),
    (23, 190, 207),
    (174, 199, 232),
    (255, 187, 120),
    (152, 223, 138),
    (255, 152, 150),
    (197, 176, 213),
    (196, 156, 148),
    (247, 182, 210),
    (199, 199, 199),
    (219, 219, 141),
    (158, 218, 229),
];

const NOT_ASSESSED: RGBColor = RGBColor(170, 170, 170);
const FONT: &str = "sans-serif";

/// The decades of the colour scale: `(lo, hi)` in log10 km, integers, at most 8 decades from
/// the shortest life up; `None` when no segment has a finite life.
fn life_scale(d: &FrameDrawing) -> Option<(f64, f64)> {
    let logs = d
        .segments
        .iter()
        .map(|s| s.life_km)
        .chain(d.points.iter().map(|p| p.life_km))
        .filter(|l| l.is_finite() && *l > 0.0)
        .map(f64::log10);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for l in logs {
        lo = lo.min(l);
        hi = hi.max(l);
    }
    if !lo.is_finite() {
        return None;
    }
    let lo = lo.floor();
    let hi = hi.ceil().max(lo + 1.0).min(lo + 8.0);
    Some((lo, hi))
}

fn segment_colour(s: &Segment, scale: Option<(f64, f64)>) -> Option<RGBColor> {
    let life = s.life_km;
    if !s.assessed || life.is_nan() {
        return None;
    }
    let (lo, hi) = scale?;
    if life == f64::INFINITY {
        return Some(life_colour(1.0));
    }
    Some(life_colour((life.max(1e-300).log10() - lo) / (hi - lo)))
}

fn superscript(n: i64) -> String {
    const S: [char; 10] = ['⁰', '¹', '²', '³', '⁴', '⁵', '⁶', '⁷', '⁸', '⁹'];
    let mut s = String::new();
    if n < 0 {
        s.push('⁻');
    }
    for c in n.unsigned_abs().to_string().chars() {
        s.push(S[c.to_digit(10).unwrap_or(0) as usize]);
    }
    s
}

fn fmt_life(l: f64) -> String {
    if l.is_infinite() {
        "no damage".into()
    } else {
        let e = l.log10().floor() as i64;
        let m = l / 10f64.powi(e as i32);
        format!("{m:.2} × 10{}", superscript(e))
    }
}

// ---------------------------------------------------------------- views

#[derive(Debug, Clone, Copy, PartialEq)]
enum View {
    /// x right, y up; higher parts on top.
    Top,
    /// x right, z up; the left side (+y) on top.
    Side,
    /// x right, y down (seen from below); lower parts on top.
    Under,
}

impl View {
    fn project(self, p: [f64; 3]) -> (f64, f64) {
        match self {
            View::Top => (p[0], p[1]),
            View::Side => (p[0], p[2]),
            View::Under => (p[0], -p[1]),
        }
    }

    /// Depth key: segments are drawn in ascending order.
    fn depth(self, s: &Segment) -> f64 {
        match self {
            View::Top => 0.5 * (s.a[2] + s.b[2]),
            View::Side => 0.5 * (s.a[1] + s.b[1]),
            View::Under => -0.5 * (s.a[2] + s.b[2]),
        }
    }
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

struct Panel<'a> {
    view: View,
    title: String,
    x: (f64, f64),
    y: (f64, f64),
    x_desc: &'a str,
    y_desc: &'a str,
    /// Segment filter (in the window and shown in this view).
    keep: Box<dyn Fn(&Segment) -> bool + 'a>,
}

fn plot_err(path: &Path, x: impl std::fmt::Display) -> Error {
    Error::internal(format!("plot {}: {x}", path.display()))
}

/// Builds a chart whose data ranges are widened so that one metre is the same number of
/// pixels on both axes.
fn equal_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    p: &Panel,
) -> std::result::Result<Chart<'a, DB>, String> {
    let build = |x: (f64, f64), y: (f64, f64)| {
        ChartBuilder::on(area)
            .caption(&p.title, (FONT, 17))
            .margin(6)
            .margin_right(14)
            .x_label_area_size(34)
            .y_label_area_size(48)
            .build_cartesian_2d(x.0..x.1, y.0..y.1)
            .map_err(|e| e.to_string())
    };
    let probe = build(p.x, p.y)?;
    let (w, h) = probe.plotting_area().dim_in_pixel();
    drop(probe);
    let (dx, dy) = (p.x.1 - p.x.0, p.y.1 - p.y.0);
    let sx = w as f64 / dx;
    let sy = h as f64 / dy;
    let s = sx.min(sy);
    let (nx, ny) = (w as f64 / s, h as f64 / s);
    let cx = 0.5 * (p.x.0 + p.x.1);
    let cy = 0.5 * (p.y.0 + p.y.1);
    build(
        (cx - 0.5 * nx, cx + 0.5 * nx),
        (cy - 0.5 * ny, cy + 0.5 * ny),
    )
}

fn px_per_m<DB: DrawingBackend>(c: &Chart<DB>) -> f64 {
    let (w, _) = c.plotting_area().dim_in_pixel();
    let r = c.x_range();
    w as f64 / (r.end - r.start)
}

/// Draws the segments of a view as bands (rectangles with round caps).
fn draw_segments<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    view: View,
    segs: &[&Segment],
    colour: &dyn Fn(&Segment) -> (RGBColor, bool),
    width_px: f64,
) -> std::result::Result<(), String> {
    let ppm = px_per_m(c);
    let mut order: Vec<&&Segment> = segs.iter().collect();
    order.sort_by(|a, b| view.depth(a).total_cmp(&view.depth(b)));
    // Thin segments first (underneath).
    for pass in [false, true] {
        for s in &order {
            let (c0, thick) = colour(s);
            if thick != pass {
                continue;
            }
            let w = if thick { width_px } else { 0.35 * width_px };
            let (a, b) = (view.project(s.a), view.project(s.b));
            let half = 0.5 * w / ppm;
            let (dx, dy) = (b.0 - a.0, b.1 - a.1);
            let len = (dx * dx + dy * dy).sqrt();
            // Caps one pixel inside the band so that joints do not bulge.
            let r = (0.5 * (w - 1.0)).floor().max(1.0) as i32;
            if len * ppm > 0.5 {
                let (nx, ny) = (-dy / len * half, dx / len * half);
                let poly = vec![
                    (a.0 + nx, a.1 + ny),
                    (b.0 + nx, b.1 + ny),
                    (b.0 - nx, b.1 - ny),
                    (a.0 - nx, a.1 - ny),
                ];
                c.draw_series(std::iter::once(Polygon::new(poly, c0.filled())))
                    .map_err(|e| e.to_string())?;
                c.draw_series(std::iter::once(Circle::new(b, r, c0.filled())))
                    .map_err(|e| e.to_string())?;
            }
            c.draw_series(std::iter::once(Circle::new(a, r, c0.filled())))
                .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

/// A region label with a leader line, placed above or below the frame without overlapping
/// other labels.
struct Placed {
    rect: (i32, i32, i32, i32),
}

fn overlaps(a: (i32, i32, i32, i32), b: (i32, i32, i32, i32)) -> bool {
    a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3
}

/// Labels each region of `segs` once, at the segment nearest the region's centroid, in a
/// lane above (anchors with y ≥ mid) or below the drawing, shifted sideways until it clears
/// the labels already placed.
fn draw_region_labels<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    view: View,
    segs: &[&Segment],
    skip: &dyn Fn(&str) -> bool,
    placed: &mut Vec<Placed>,
) -> std::result::Result<(), String> {
    let mut by_region: BTreeMap<&str, Vec<&Segment>> = BTreeMap::new();
    for s in segs {
        if !skip(&s.region) && !s.region.is_empty() {
            by_region.entry(s.region.as_str()).or_default().push(s);
        }
    }
    let (xr, yr) = (c.x_range(), c.y_range());
    let ymid = 0.5 * (yr.start + yr.end);
    // Data extent of the drawn segments (to put the lanes outside it).
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in segs {
        for p in [view.project(s.a), view.project(s.b)] {
            lo = lo.min(p.1);
            hi = hi.max(p.1);
        }
    }
    let mut anchors: Vec<(&str, (f64, f64))> = by_region
        .iter()
        .map(|(r, ss)| {
            let n = ss.len() as f64;
            let cen = ss.iter().fold((0.0, 0.0), |acc, s| {
                let (a, b) = (view.project(s.a), view.project(s.b));
                (acc.0 + 0.5 * (a.0 + b.0) / n, acc.1 + 0.5 * (a.1 + b.1) / n)
            });
            // Nearest segment midpoint to the centroid.
            let best = ss
                .iter()
                .map(|s| {
                    let (a, b) = (view.project(s.a), view.project(s.b));
                    (0.5 * (a.0 + b.0), 0.5 * (a.1 + b.1))
                })
                .min_by(|p, q| {
                    let dp = (p.0 - cen.0).powi(2) + (p.1 - cen.1).powi(2);
                    let dq = (q.0 - cen.0).powi(2) + (q.1 - cen.1).powi(2);
                    dp.total_cmp(&dq)
                })
                .unwrap_or(cen);
            (*r, best)
        })
        .collect();
    anchors.sort_by(|a, b| a.1.0.total_cmp(&b.1.0));
    let font = TextStyle::from((FONT, 14).into_font());
    let (left_px, _) = c.backend_coord(&(xr.start, 0.0));
    let (right_px, _) = c.backend_coord(&(xr.end, 0.0));
    let top_edge = c.backend_coord(&(xr.start, hi)).1 - 16;
    let bottom_edge = c.backend_coord(&(xr.start, lo)).1 + 16;
    // Right end of the last label in each lane, above and below [px].
    let mut lane_end = [[i32::MIN; 6]; 2];
    let mut centre_toggle = false;
    for (region, anchor) in anchors.iter() {
        let (tw, th) = c
            .plotting_area()
            .estimate_text_size(region, &font)
            .map_err(|e| format!("{e:?}"))?;
        let (tw, th) = (tw as i32 + 8, th as i32 + 4);
        let above = if (anchor.1 - ymid).abs() < 0.12 * (hi - lo).max(1e-9) {
            centre_toggle = !centre_toggle;
            centre_toggle
        } else {
            anchor.1 > ymid
        };
        let side = usize::from(!above);
        let ap = c.backend_coord(anchor);
        // Lanes outward from the drawing; in a lane, left to right in anchor order (leaders
        // then do not cross), moved right at most 300 px past the anchor.
        let mut chosen = None;
        for (lane, end) in lane_end[side].iter_mut().enumerate() {
            let y0 = if above {
                top_edge - (lane as i32 + 1) * (th + 4)
            } else {
                bottom_edge + lane as i32 * (th + 4)
            };
            let want = ap.0 - tw / 2;
            let earliest = end.saturating_add(10);
            let x0 = want.max(earliest).max(left_px).min(right_px - tw);
            if x0 - want > 300 || x0 < earliest {
                continue;
            }
            let rect = (x0, y0, x0 + tw, y0 + th);
            if placed.iter().all(|p| !overlaps(p.rect, rect)) {
                *end = rect.2;
                chosen = Some(rect);
                break;
            }
        }
        let Some(rect) = chosen else { continue };
        placed.push(Placed { rect });
        let edge = if above { rect.3 } else { rect.1 };
        let lx = ap.0.clamp(rect.0 + 4, rect.2 - 4);
        let spec = c.as_coord_spec();
        let leader = (
            spec.reverse_translate((lx, edge)),
            spec.reverse_translate(ap),
        );
        let centre = spec.reverse_translate(((rect.0 + rect.2) / 2, (rect.1 + rect.3) / 2));
        if let (Some(p0), Some(p1)) = leader {
            c.draw_series(std::iter::once(PathElement::new(
                vec![p0, p1],
                RGBColor(90, 90, 90).stroke_width(1),
            )))
            .map_err(|e| e.to_string())?;
        }
        if let Some(tp) = centre {
            c.draw_series(std::iter::once(Text::new(
                region.to_string(),
                tp,
                font.clone()
                    .color(&RGBColor(40, 40, 40))
                    .pos(Pos::new(HPos::Center, VPos::Center)),
            )))
            .map_err(|e| e.to_string())?;
        }
    }
    Ok(())
}

fn draw_markers<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    view: View,
    pts: &[&LifePoint],
    keep: &dyn Fn(&LifePoint) -> bool,
) -> std::result::Result<(), String> {
    let (xr, yr) = (c.x_range(), c.y_range());
    for (k, p) in pts.iter().enumerate() {
        if !keep(p) {
            continue;
        }
        let q = view.project(p.pos);
        if q.0 < xr.start || q.0 > xr.end || q.1 < yr.start || q.1 > yr.end {
            continue;
        }
        c.draw_series(std::iter::once(Circle::new(q, 9, WHITE.filled())))
            .map_err(|e| e.to_string())?;
        c.draw_series(std::iter::once(Circle::new(q, 9, BLACK.stroke_width(2))))
            .map_err(|e| e.to_string())?;
        c.draw_series(std::iter::once(Text::new(
            format!("{}", k + 1),
            q,
            (FONT, 12)
                .into_font()
                .color(&BLACK)
                .pos(Pos::new(HPos::Center, VPos::Center)),
        )))
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn panels(d: &FrameDrawing) -> (Panel<'_>, Panel<'_>, Panel<'_>) {
    let (mut x0, mut x1) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY);
    let (mut z0, mut z1) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in &d.segments {
        for p in [s.a, s.b] {
            x0 = x0.min(p[0]);
            x1 = x1.max(p[0]);
            y0 = y0.min(p[1]);
            y1 = y1.max(p[1]);
            z0 = z0.min(p[2]);
            z1 = z1.max(p[2]);
        }
    }
    if !x0.is_finite() {
        (x0, x1, y0, y1, z0, z1) = (0.0, 1.0, -0.5, 0.5, -0.5, 0.5);
    }
    let pad = 0.25;
    let maxz = d.top_view_max_z;
    let (zx0, zx1) = (d.zoom_x - d.zoom_half_length, d.zoom_x + d.zoom_half_length);
    let top = Panel {
        view: View::Top,
        title: format!("top view (parts up to z = {maxz:.2} m; left side up)"),
        x: (x0 - pad, x1 + pad),
        y: (y0 - 0.55, y1 + 0.55),
        x_desc: "x [m], rearwards from the front axle",
        y_desc: "y [m]",
        keep: Box::new(move |s: &Segment| s.a[2] <= maxz + 1e-9 && s.b[2] <= maxz + 1e-9),
    };
    let side = Panel {
        view: View::Side,
        title: "side view from the left".into(),
        x: (x0 - pad, x1 + pad),
        y: (z0 - 0.45, z1 + 0.45),
        x_desc: "x [m], rearwards from the front axle",
        y_desc: "z [m]",
        keep: Box::new(|_| true),
    };
    let under = Panel {
        view: View::Under,
        title: format!("{} seen from below", d.zoom_name),
        x: (zx0, zx1),
        y: (-(y1 + 0.45), -(y0 - 0.45)),
        x_desc: "x [m]",
        y_desc: "y [m] (left side down)",
        keep: Box::new(move |s: &Segment| {
            s.a[0].max(s.b[0]) >= zx0 - 0.05 && s.a[0].min(s.b[0]) <= zx1 + 0.05
        }),
    };
    (top, side, under)
}

fn mesh<DB: DrawingBackend>(
    c: &mut Chart<DB>,
    p: &Panel,
    negate_y: bool,
) -> std::result::Result<(), String> {
    let fy = move |v: &f64| {
        let v = if negate_y { -*v } else { *v };
        format!("{:.1}", if v == 0.0 { 0.0 } else { v })
    };
    c.configure_mesh()
        .x_desc(p.x_desc)
        .y_desc(p.y_desc)
        .x_label_formatter(&|v| format!("{v:.1}"))
        .y_label_formatter(&fy)
        .label_style((FONT, 14))
        .axis_desc_style((FONT, 15))
        .light_line_style(RGBColor(238, 238, 238))
        .bold_line_style(RGBColor(215, 215, 215))
        .draw()
        .map_err(|e| e.to_string())
}

fn life_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    d: &FrameDrawing,
    p: &Panel,
    scale: Option<(f64, f64)>,
    weakest: &[&LifePoint],
    label_skip: &dyn Fn(&str) -> bool,
) -> std::result::Result<(), String> {
    let mut c = equal_chart(area, p)?;
    mesh(&mut c, p, p.view == View::Under)?;
    let segs: Vec<&Segment> = d.segments.iter().filter(|s| (p.keep)(s)).collect();
    let width = if p.view == View::Under { 11.0 } else { 8.0 };
    draw_segments(
        &mut c,
        p.view,
        &segs,
        &|s| match segment_colour(s, scale) {
            Some(c) => (c, true),
            None => (NOT_ASSESSED, false),
        },
        width,
    )?;
    let mut placed = Vec::new();
    draw_region_labels(&mut c, p.view, &segs, label_skip, &mut placed)?;
    let maxz = d.top_view_max_z;
    let view = p.view;
    // The underside view shows the zoomed x range only (the chart's axis may be wider to
    // keep the scale equal): points outside it are not in that view.
    let (zx0, zx1) = (d.zoom_x - d.zoom_half_length, d.zoom_x + d.zoom_half_length);
    draw_markers(&mut c, p.view, weakest, &|q| match view {
        View::Top => q.pos[2] <= maxz + 0.2,
        View::Under => q.pos[0] >= zx0 - 0.05 && q.pos[0] <= zx1 + 0.05,
        View::Side => true,
    })?;
    Ok(())
}

fn colour_bar<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scale: Option<(f64, f64)>,
) -> std::result::Result<(), String> {
    let (w, h) = area.dim_in_pixel();
    let (x0, x1) = (70i32, w as i32 - 260);
    let (y0, y1) = (26i32, (h as i32 - 30).min(50));
    let font = TextStyle::from((FONT, 13).into_font());
    let Some((lo, hi)) = scale else {
        area.draw(&Text::new(
            "no finite lives to colour",
            (x0, y0),
            font.color(&BLACK),
        ))
        .map_err(|e| e.to_string())?;
        return Ok(());
    };
    let n = (x1 - x0).max(1);
    for i in 0..n {
        let c = life_colour(i as f64 / (n - 1).max(1) as f64);
        area.draw(&Rectangle::new(
            [(x0 + i, y0), (x0 + i + 1, y1)],
            c.filled(),
        ))
        .map_err(|e| e.to_string())?;
    }
    area.draw(&Rectangle::new([(x0, y0), (x1, y1)], BLACK.stroke_width(1)))
        .map_err(|e| e.to_string())?;
    let decades = (hi - lo).round() as i64;
    for k in 0..=decades {
        let x = x0 + ((x1 - x0) as f64 * k as f64 / decades as f64).round() as i32;
        area.draw(&PathElement::new(vec![(x, y1), (x, y1 + 5)], BLACK))
            .map_err(|e| e.to_string())?;
        area.draw(&Text::new(
            format!("10{}", superscript(lo as i64 + k)),
            (x, y1 + 7),
            font.clone().pos(Pos::new(HPos::Center, VPos::Top)),
        ))
        .map_err(|e| e.to_string())?;
    }
    area.draw(&Text::new(
        "fatigue life [km] of the element's worst point, log scale (red = short)",
        (x0, y0 - 6),
        font.clone().pos(Pos::new(HPos::Left, VPos::Bottom)),
    ))
    .map_err(|e| e.to_string())?;
    // Legend: not assessed; beyond the scale.
    let lx = x1 + 24;
    area.draw(&Rectangle::new(
        [(lx, y0 + 2), (lx + 26, y0 + 8)],
        NOT_ASSESSED.filled(),
    ))
    .map_err(|e| e.to_string())?;
    area.draw(&Text::new(
        "not assessed",
        (lx + 32, y0 + 5),
        font.clone().pos(Pos::new(HPos::Left, VPos::Center)),
    ))
    .map_err(|e| e.to_string())?;
    area.draw(&Text::new(
        format!(
            "lives ≥ 10{} km and no damage: dark blue",
            superscript(hi as i64)
        ),
        (lx, y0 + 24),
        font.clone().pos(Pos::new(HPos::Left, VPos::Center)),
    ))
    .map_err(|e| e.to_string())?;
    Ok(())
}

fn weakest_table<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    pts: &[&LifePoint],
) -> std::result::Result<(), String> {
    let (w, _) = area.dim_in_pixel();
    let head = TextStyle::from((FONT, 15).into_font().style(FontStyle::Bold));
    let font = TextStyle::from((FONT, 13).into_font());
    let small = TextStyle::from((FONT, 11).into_font()).color(&RGBColor(90, 90, 90));
    area.draw(&Text::new(
        "the ten weakest locations",
        (12, 8),
        head.color(&BLACK),
    ))
    .map_err(|e| e.to_string())?;
    let cols = [12i32, 40, 250, 305, 360, 415];
    let y = 36;
    for (t, x) in ["#", "region", "x [m]", "y [m]", "z [m]", "life [km]"]
        .iter()
        .zip(cols)
    {
        area.draw(&Text::new(
            t.to_string(),
            (x, y),
            TextStyle::from((FONT, 13).into_font().style(FontStyle::Bold)),
        ))
        .map_err(|e| e.to_string())?;
    }
    area.draw(&PathElement::new(
        vec![(10, y + 19), (w as i32 - 10, y + 19)],
        BLACK,
    ))
    .map_err(|e| e.to_string())?;
    let row_h = 33;
    for (k, p) in pts.iter().enumerate() {
        let yy = y + 26 + k as i32 * row_h;
        let region: String = p.region.chars().take(30).collect();
        let vals = [
            format!("{}", k + 1),
            region,
            format!("{:.2}", p.pos[0]),
            format!("{:.2}", p.pos[1]),
            format!("{:.2}", p.pos[2]),
            fmt_life(p.life_km),
        ];
        for (v, x) in vals.iter().zip(cols) {
            area.draw(&Text::new(v.clone(), (x, yy), font.clone()))
                .map_err(|e| e.to_string())?;
        }
        let name: String = p.name.chars().take(60).collect();
        area.draw(&Text::new(name, (cols[1], yy + 15), small.clone()))
            .map_err(|e| e.to_string())?;
    }
    if pts.is_empty() {
        area.draw(&Text::new(
            "no location with a finite life",
            (cols[1], y + 30),
            font,
        ))
        .map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// Writes `life.png`: top, side and zoomed underside views coloured by life, colour bar,
/// region labels, the ten weakest locations marked and listed.
pub fn draw_life(d: &FrameDrawing, path: &Path) -> Result<()> {
    crate::plot::register_font();
    let (w, h) = (1900u32, 1080u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| plot_err(path, x))?;
    let (title, body) = root.split_vertically(44);
    title
        .draw(&Text::new(
            d.title.clone(),
            (14, 12),
            (FONT, 20).into_font().color(&BLACK),
        ))
        .map_err(|x| plot_err(path, x))?;
    let (left, right) = body.split_horizontally(1300);
    let (views, bar) = left.split_vertically(h - 44 - 96);
    let (top_a, side_a) = views.split_vertically(470);
    let (zoom_a, table_a) = right.split_vertically(560);
    let scale = life_scale(d);
    let weakest = d.weakest(10, 0.05);
    let (top, side, under) = panels(d);
    let mounts = |r: &str| {
        r.ends_with("mount")
            || r.ends_with("support")
            || r.ends_with("box bracket")
            || r.ends_with("tank bracket")
    };
    life_panel(&top_a, d, &top, scale, &weakest, &mounts).map_err(|x| plot_err(path, x))?;
    // The side view labels what the top view cannot show.
    let top_regions: Vec<String> = d
        .segments
        .iter()
        .filter(|s| (top.keep)(s))
        .map(|s| s.region.clone())
        .collect();
    life_panel(&side_a, d, &side, scale, &weakest, &|r: &str| {
        mounts(r) || top_regions.iter().any(|t| t == r) || r == "U-bolt joint"
    })
    .map_err(|x| plot_err(path, x))?;
    life_panel(&zoom_a, d, &under, scale, &weakest, &|r: &str| {
        // Vertical members (plates, U-bolts) are dots from below; the rails need no label.
        mounts(r)
            || r == "side rail"
            || r == "subframe"
            || r == "U-bolt joint"
            || r == "main-sub frame connecting plate"
    })
    .map_err(|x| plot_err(path, x))?;
    colour_bar(&bar, scale).map_err(|x| plot_err(path, x))?;
    weakest_table(&table_a, &weakest).map_err(|x| plot_err(path, x))?;
    root.present().map_err(|x| plot_err(path, x))?;
    Ok(())
}

/// Writes `frame.png`: top and side views with each region in its own colour, and a legend.
pub fn draw_regions(d: &FrameDrawing, path: &Path) -> Result<()> {
    crate::plot::register_font();
    let (w, h) = (1900u32, 880u32);
    let root = BitMapBackend::new(path, (w, h)).into_drawing_area();
    root.fill(&WHITE).map_err(|x| plot_err(path, x))?;
    let (title, body) = root.split_vertically(44);
    title
        .draw(&Text::new(
            d.title.clone(),
            (14, 12),
            (FONT, 20).into_font().color(&BLACK),
        ))
        .map_err(|x| plot_err(path, x))?;
    let (left, legend) = body.split_horizontally(1480);
    let (top_a, side_a) = left.split_vertically(430);
    let mut regions: Vec<String> = Vec::new();
    for s in &d.segments {
        if !regions.contains(&s.region) {
            regions.push(s.region.clone());
        }
    }
    let colour_of = |r: &str| {
        let i = regions.iter().position(|x| x == r).unwrap_or(0);
        let (a, b, c) = REGION_PALETTE[i % REGION_PALETTE.len()];
        RGBColor(a, b, c)
    };
    let (top, side, _) = panels(d);
    for (area, p) in [(&top_a, &top), (&side_a, &side)] {
        let mut c = equal_chart(area, p).map_err(|x| plot_err(path, x))?;
        mesh(&mut c, p, false).map_err(|x| plot_err(path, x))?;
        let segs: Vec<&Segment> = d.segments.iter().filter(|s| (p.keep)(s)).collect();
        // Not-assessed segments (NaN life) thin and grey, as in life.png.
        draw_segments(
            &mut c,
            p.view,
            &segs,
            &|s| (colour_of(&s.region), s.assessed),
            8.0,
        )
        .map_err(|x| plot_err(path, x))?;
    }
    let font = TextStyle::from((FONT, 14).into_font());
    legend
        .draw(&Text::new(
            "regions",
            (16, 40),
            (FONT, 16).into_font().style(FontStyle::Bold),
        ))
        .map_err(|x| plot_err(path, x))?;
    for (k, r) in regions.iter().enumerate() {
        let y = 72 + 26 * k as i32;
        legend
            .draw(&Rectangle::new(
                [(16, y), (46, y + 12)],
                colour_of(r).filled(),
            ))
            .map_err(|x| plot_err(path, x))?;
        let assessed = d.segments.iter().any(|s| s.region == *r && s.assessed);
        let label = if assessed {
            r.clone()
        } else {
            format!("{r} (not assessed, thin)")
        };
        legend
            .draw(&Text::new(
                label,
                (56, y + 6),
                font.clone().pos(Pos::new(HPos::Left, VPos::Center)),
            ))
            .map_err(|x| plot_err(path, x))?;
    }
    root.present().map_err(|x| plot_err(path, x))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn colour_scale_ends_and_middle() {
        assert_eq!(life_colour(0.0), RGBColor(165, 0, 38));
        assert_eq!(life_colour(1.0), RGBColor(49, 54, 149));
        assert_eq!(life_colour(0.5), RGBColor(255, 255, 191));
        assert_eq!(life_colour(f64::NAN), RGBColor(49, 54, 149));
        assert_eq!(superscript(-12), "⁻¹²");
        assert_eq!(fmt_life(1.391e6), "1.39 × 10⁶");
        assert_eq!(fmt_life(f64::INFINITY), "no damage");
    }

    #[test]
    fn renders_the_builtin_frame() {
        let f = FrameFile::builtin_6x4().unwrap();
        let mut d = FrameDrawing::from_frame_file(&f, "test", 4.475, "balance-shaft area");
        assert!(d.segments.iter().any(|s| !s.assessed));
        for (k, s) in d.segments.iter().enumerate() {
            if s.assessed {
                d.points.push(LifePoint {
                    name: format!("p{k}"),
                    region: s.region.clone(),
                    pos: s.a,
                    life_km: 1e5 * (1.0 + k as f64),
                });
            }
        }
        d.set_lives(1e-9);
        let dir = std::env::temp_dir().join(format!("haulsim-frame-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        for (name, r) in [
            ("life.png", draw_life(&d, &dir.join("life.png"))),
            ("frame.png", draw_regions(&d, &dir.join("frame.png"))),
        ] {
            r.unwrap();
            let bytes = std::fs::read(dir.join(name)).unwrap();
            assert_eq!(&bytes[1..4], b"PNG");
        }
        // An empty drawing does not fail either.
        let empty = FrameDrawing {
            segments: vec![],
            points: vec![],
            ..d
        };
        draw_life(&empty, &dir.join("empty.png")).unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
    }

    #[test]
    fn weakest_keeps_distinct_locations() {
        let p = |n: &str, x: f64, l: f64| LifePoint {
            name: n.into(),
            region: "r".into(),
            pos: [x, 0.0, 0.0],
            life_km: l,
        };
        let d = FrameDrawing {
            title: String::new(),
            segments: vec![Segment {
                a: [0.0, 0.0, 0.0],
                b: [1.0, 0.0, 0.0],
                region: "r".into(),
                assessed: true,
                life_km: f64::NAN,
            }],
            points: vec![
                p("a", 0.0, 5.0),
                p("b", 0.01, 1.0),
                p("c", 0.5, 3.0),
                p("d", 0.9, f64::INFINITY),
            ],
            top_view_max_z: 0.2,
            zoom_x: 0.5,
            zoom_half_length: 0.5,
            zoom_name: "z".into(),
        };
        let w: Vec<&str> = d
            .weakest(10, 0.05)
            .iter()
            .map(|p| p.name.as_str())
            .collect();
        assert_eq!(w, ["b", "c"]);
        let mut d2 = d.clone();
        d2.set_lives(0.1);
        assert_eq!(d2.segments[0].life_km, 1.0);
        assert_eq!(life_scale(&d), Some((0.0, 1.0)));
    }
}
