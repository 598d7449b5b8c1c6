//! PNG figures with an embedded font (DejaVu Sans, see `assets/fonts/LICENSE-DejaVu.txt`), so
//! plots need no system fonts.
//!
//! A [`Figure`] is a column (or grid) of [`Panel`]s, each with line series on linear or
//! logarithmic axes. Long series are reduced to a min/max envelope per pixel column before
//! drawing, so a million-sample history plots as fast as a short one and looks the same.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;

use crate::error::{Error, Result};

static FONT: &[u8] = include_bytes!("../../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

pub(crate) fn register_font() {
    REGISTER.call_once(|| {
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
        let _ = plotters::style::register_font("sans-serif", FontStyle::Bold, FONT);
    });
}

/// One line (or marker) series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Ordinates.
    pub y: Vec<f64>,
    /// Colour index into the palette.
    pub color: usize,
    /// Dashed reference line (drawn thinner).
    pub dashed: bool,
    /// Draw markers instead of a line.
    pub markers: bool,
    /// Draw markers on the line too.
    pub line_markers: bool,
    /// Markers as crosses (else filled circles).
    pub cross: bool,
    /// A band: filled between `y` (lower) and these upper values, no line.
    pub upper: Option<Vec<f64>>,
}

impl Series {
    /// A solid line series.
    pub fn line(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: usize) -> Series {
        Series {
            label: label.into(),
            x,
            y,
            color,
            dashed: false,
            markers: false,
            line_markers: false,
            cross: false,
            upper: None,
        }
    }

    /// A line with a marker at every point.
    pub fn line_with_markers(
        label: impl Into<String>,
        x: Vec<f64>,
        y: Vec<f64>,
        color: usize,
    ) -> Series {
        Series {
            line_markers: true,
            ..Series::line(label, x, y, color)
        }
    }

    /// A translucent band between `lower` and `upper`.
    pub fn band(
        label: impl Into<String>,
        x: Vec<f64>,
        lower: Vec<f64>,
        upper: Vec<f64>,
        color: usize,
    ) -> Series {
        Series {
            upper: Some(upper),
            ..Series::line(label, x, lower, color)
        }
    }

    /// Cross markers (for points from a publication).
    pub fn crosses(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: usize) -> Series {
        Series {
            markers: true,
            cross: true,
            ..Series::line(label, x, y, color)
        }
    }

    /// A reference (target) line, drawn dashed.
    pub fn reference(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: usize) -> Series {
        Series {
            dashed: true,
            ..Series::line(label, x, y, color)
        }
    }

    /// A marker series.
    pub fn points(label: impl Into<String>, x: Vec<f64>, y: Vec<f64>, color: usize) -> Series {
        Series {
            markers: true,
            ..Series::line(label, x, y, color)
        }
    }
}

/// One panel of a figure.
#[derive(Debug, Clone, Default)]
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// Label of the x axis, with unit.
    pub x_label: String,
    /// Label of the y axis, with unit.
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The series.
    pub series: Vec<Series>,
    /// Legend where it covers the fewest drawn points (else the upper right).
    pub legend_auto: bool,
}

/// A figure: panels laid out in `columns` columns.
#[derive(Debug, Clone)]
pub struct Figure {
    /// Caption at the top (scenario and seed).
    pub caption: String,
    /// Panels, row by row.
    pub panels: Vec<Panel>,
    /// Number of columns.
    pub columns: usize,
    /// Width of one panel [px].
    pub panel_width: u32,
    /// Height of one panel [px].
    pub panel_height: u32,
}

const PALETTE: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(255, 127, 14),
    RGBColor(148, 103, 189),
    RGBColor(23, 190, 207),
    RGBColor(140, 86, 75),
    RGBColor(0, 0, 0),
];

/// Palette colour by index.
pub fn color(i: usize) -> RGBColor {
    PALETTE[i % PALETTE.len()]
}

impl Figure {
    /// A single-column figure.
    pub fn new(caption: impl Into<String>, panels: Vec<Panel>) -> Figure {
        Figure {
            caption: caption.into(),
            panels,
            columns: 1,
            panel_width: 1100,
            panel_height: 380,
        }
    }

    fn size(&self) -> (u32, u32) {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        (
            self.panel_width * cols as u32,
            self.panel_height * rows as u32 + 40,
        )
    }

    /// Renders the figure as SVG text (line plots stay sharp when zoomed).
    pub fn to_svg(&self) -> Result<String> {
        register_font();
        let mut text = String::new();
        {
            let root = SVGBackend::with_string(&mut text, self.size()).into_drawing_area();
            self.draw(&root, "SVG")?;
            root.present()
                .map_err(|x| Error::internal(format!("plot SVG: {x}")))?;
        }
        Ok(text)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
        what: &str,
    ) -> Result<()> {
        let cols = self.columns.max(1);
        let rows = self.panels.len().div_ceil(cols).max(1);
        let e = |e: String| Error::internal(format!("plot {what}: {e}"));
        root.fill(&WHITE).map_err(|x| e(x.to_string()))?;
        let (top, body) = root.split_vertically(40);
        top.draw(&Text::new(
            self.caption.clone(),
            (10, 10),
            ("sans-serif", 18).into_font().color(&BLACK),
        ))
        .map_err(|x| e(x.to_string()))?;
        let areas = body.split_evenly((rows, cols));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(panel, area, self.panel_width).map_err(e)?;
        }
        Ok(())
    }

    /// Renders the figure as a PNG file.
    pub fn save(&self, path: &Path) -> Result<()> {
        register_font();
        let root = BitMapBackend::new(path, self.size()).into_drawing_area();
        self.draw(&root, &path.display().to_string())?;
        root.present()
            .map_err(|x| Error::write(path, std::io::Error::other(x.to_string())))?;
        Ok(())
    }
}

fn finite_range(vals: impl Iterator<Item = f64>, log: bool) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for v in vals {
        if v.is_finite() && (!log || v > 0.0) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
    }
    if lo > hi {
        return None;
    }
    if log {
        if hi / lo < 1.0001 {
            return Some((lo / 2.0, hi * 2.0));
        }
        // 4 % of the decades on either side, so that no line lies on the frame.
        let pad = (hi / lo).powf(0.04);
        return Some((lo / pad, hi * pad));
    }
    if hi - lo <= f64::EPSILON * hi.abs().max(1.0) {
        let d = if hi == 0.0 { 1.0 } else { hi.abs() * 0.1 };
        return Some((lo - d, hi + d));
    }
    let pad = 0.04 * (hi - lo);
    Some((lo - pad, hi + pad))
}

/// Reduces a series to at most `2 * columns` points (min and max per column), preserving peaks.
fn envelope(x: &[f64], y: &[f64], columns: usize) -> Vec<(f64, f64)> {
    let n = x.len().min(y.len());
    if n <= 2 * columns || columns == 0 {
        return x.iter().zip(y).map(|(a, b)| (*a, *b)).collect();
    }
    let per = n.div_ceil(columns);
    let mut out = Vec::with_capacity(2 * columns + 2);
    let mut i = 0;
    while i < n {
        let end = (i + per).min(n);
        let (mut imin, mut imax) = (i, i);
        for j in i..end {
            if y[j] < y[imin] {
                imin = j;
            }
            if y[j] > y[imax] {
                imax = j;
            }
        }
        let (a, b) = if imin <= imax {
            (imin, imax)
        } else {
            (imax, imin)
        };
        out.push((x[a], y[a]));
        if b != a {
            out.push((x[b], y[b]));
        }
        i = end;
    }
    out
}

/// Tick label: powers of ten on log axes, plain decimals or scientific notation otherwise.
fn tick(v: f64, log: bool) -> String {
    if v == 0.0 {
        return "0".into();
    }
    let a = v.abs();
    if log || !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.1e}");
        return s.replace(".0e", "e");
    }
    let s = format!("{v:.3}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// Where the legend of `p` covers the fewest drawn points: of a grid of positions in the
/// plotting area (`dim` pixels; `pixel` maps data to area pixels), the first with the fewest
/// points of the lines (sampled every few pixels) and of the bands (their edges and inside)
/// under the legend's box, whose size comes from the labels' text sizes (`text`).
fn legend_spot(
    p: &Panel,
    dim: (u32, u32),
    pixel: &dyn Fn(f64, f64) -> Option<(f64, f64)>,
    text: impl Fn(&str) -> (u32, u32),
) -> SeriesLabelPosition {
    let labels: Vec<&str> = p
        .series
        .iter()
        .filter(|s| !s.label.is_empty())
        .map(|s| s.label.as_str())
        .collect();
    let (mut w, mut h) = (0u32, 0u32);
    for l in &labels {
        let (tw, th) = text(l);
        w = w.max(tw);
        h += th.max(14) + 4;
    }
    // plotters' legend: 30 px for the symbol and 10 px of margin on every side.
    let (w, h) = (w as f64 + 50.0, h as f64 + 20.0);
    let mut pts: Vec<(f64, f64)> = Vec::new();
    let mut line = |a: Option<(f64, f64)>, b: Option<(f64, f64)>| {
        if let (Some(a), Some(b)) = (a, b) {
            let steps = ((b.0 - a.0).hypot(b.1 - a.1) / 4.0)
                .ceil()
                .clamp(1.0, 2000.0) as usize;
            for k in 0..=steps {
                let f = k as f64 / steps as f64;
                pts.push((a.0 + f * (b.0 - a.0), a.1 + f * (b.1 - a.1)));
            }
        }
    };
    for s in &p.series {
        let n = s.x.len().min(s.y.len());
        match &s.upper {
            Some(up) => {
                for i in 0..n.min(up.len()) {
                    line(pixel(s.x[i], s.y[i]), pixel(s.x[i], up[i]));
                    if i + 1 < n.min(up.len()) {
                        line(pixel(s.x[i], s.y[i]), pixel(s.x[i + 1], s.y[i + 1]));
                        line(pixel(s.x[i], up[i]), pixel(s.x[i + 1], up[i + 1]));
                        // the inside: the middle of the band
                        let mid = |a: f64, b: f64| {
                            if p.log_y {
                                (a * b).sqrt()
                            } else {
                                0.5 * (a + b)
                            }
                        };
                        line(
                            pixel(s.x[i], mid(s.y[i], up[i])),
                            pixel(s.x[i + 1], mid(s.y[i + 1], up[i + 1])),
                        );
                    }
                }
            }
            None if s.markers => {
                for i in 0..n {
                    line(pixel(s.x[i], s.y[i]), pixel(s.x[i], s.y[i]));
                }
            }
            None => {
                for i in 0..n.saturating_sub(1) {
                    line(pixel(s.x[i], s.y[i]), pixel(s.x[i + 1], s.y[i + 1]));
                }
            }
        }
    }
    let (aw, ah) = (dim.0 as f64, dim.1 as f64);
    // Candidate corners: 9 columns (right first) x rows every 8 px (top first).
    let (free_w, free_h) = ((aw - w - 10.0).max(0.0), (ah - h - 10.0).max(0.0));
    let rows = (free_h / 8.0).floor() as usize;
    let mut best = (usize::MAX, SeriesLabelPosition::UpperRight);
    for xi in (0..=8).rev() {
        let x0 = 5.0 + free_w * xi as f64 / 8.0;
        for yi in 0..=rows {
            let y0 = 5.0 + 8.0 * yi as f64;
            let covered = pts
                .iter()
                .filter(|(u, v)| {
                    *u >= x0 - 6.0 && *u <= x0 + w + 6.0 && *v >= y0 - 6.0 && *v <= y0 + h + 6.0
                })
                .count();
            if covered < best.0 {
                best = (
                    covered,
                    SeriesLabelPosition::Coordinate(x0 as i32, y0 as i32),
                );
            }
        }
    }
    best.1
}

fn draw_panel<DB: DrawingBackend>(
    p: &Panel,
    area: &DrawingArea<DB, plotters::coord::Shift>,
    width: u32,
) -> std::result::Result<(), String> {
    let xr = finite_range(p.series.iter().flat_map(|s| s.x.iter().copied()), p.log_x)
        .unwrap_or((1.0, 10.0));
    let yr = finite_range(
        p.series.iter().flat_map(|s| {
            s.y.iter()
                .copied()
                .chain(s.upper.iter().flat_map(|u| u.iter().copied()))
        }),
        p.log_y,
    )
    .unwrap_or((1.0, 10.0));
    let mut b = ChartBuilder::on(area);
    b.caption(&p.title, ("sans-serif", 17))
        .margin(8)
        .x_label_area_size(42)
        .y_label_area_size(80);
    macro_rules! finish {
        ($chart:expr) => {{
            let mut chart = $chart;
            chart
                .configure_mesh()
                .x_label_formatter(&|v| tick(*v, p.log_x))
                .y_label_formatter(&|v| tick(*v, p.log_y))
                .x_desc(&p.x_label)
                .y_desc(&p.y_label)
                .label_style(("sans-serif", 14))
                .axis_desc_style(("sans-serif", 15))
                .light_line_style(RGBColor(235, 235, 235))
                .draw()
                .map_err(|e| e.to_string())?;
            let mut any_label = false;
            for s in &p.series {
                let c = color(s.color);
                let pts: Vec<(f64, f64)> = envelope(&s.x, &s.y, width as usize)
                    .into_iter()
                    .filter(|(x, y)| {
                        x.is_finite()
                            && y.is_finite()
                            && (!p.log_x || *x > 0.0)
                            && (!p.log_y || *y > 0.0)
                    })
                    .collect();
                // Thick strokes of plotters' bitmap backend overshoot on near-vertical segments
                // of dense signals: draw dense series one pixel wide.
                let dense = pts.len() > 400;
                let style = if s.dashed || dense {
                    c.stroke_width(1)
                } else {
                    c.stroke_width(2)
                };
                let drawn = if let Some(upper) = &s.upper {
                    let mut poly: Vec<(f64, f64)> = Vec::new();
                    let ok = |x: f64, y: f64| {
                        x.is_finite()
                            && y.is_finite()
                            && (!p.log_x || x > 0.0)
                            && (!p.log_y || y > 0.0)
                    };
                    for (i, (x, y)) in s.x.iter().zip(&s.y).enumerate() {
                        if ok(*x, *y) && upper.get(i).is_some_and(|u| ok(*x, *u)) {
                            poly.push((*x, *y));
                        }
                    }
                    for (i, (x, y)) in s.x.iter().zip(&s.y).enumerate().rev() {
                        if ok(*x, *y) && upper.get(i).is_some_and(|u| ok(*x, *u)) {
                            poly.push((*x, upper[i]));
                        }
                    }
                    let fill = c.mix(0.18).filled();
                    let d = chart
                        .draw_series(std::iter::once(Polygon::new(poly, fill)))
                        .map_err(|e| e.to_string())?;
                    if !s.label.is_empty() {
                        any_label = true;
                        d.label(s.label.clone()).legend(move |(x, y)| {
                            Rectangle::new([(x, y - 5), (x + 18, y + 5)], c.mix(0.3).filled())
                        });
                    }
                    continue;
                } else if s.markers && s.cross {
                    let d = chart
                        .draw_series(pts.iter().map(|pt| Cross::new(*pt, 7, c.stroke_width(3))))
                        .map_err(|e| e.to_string())?;
                    if !s.label.is_empty() {
                        any_label = true;
                        d.label(s.label.clone())
                            .legend(move |(x, y)| Cross::new((x + 9, y), 6, c.stroke_width(3)));
                    }
                    continue;
                } else if s.markers {
                    let d = chart
                        .draw_series(pts.iter().map(|pt| Circle::new(*pt, 4, c.filled())))
                        .map_err(|e| e.to_string())?;
                    if !s.label.is_empty() {
                        any_label = true;
                        d.label(s.label.clone())
                            .legend(move |(x, y)| Circle::new((x + 9, y), 4, c.filled()));
                    }
                    continue;
                } else if s.line_markers {
                    chart
                        .draw_series(pts.iter().map(|pt| Circle::new(*pt, 4, c.filled())))
                        .map_err(|e| e.to_string())?;
                    let d = chart
                        .draw_series(LineSeries::new(pts, style))
                        .map_err(|e| e.to_string())?;
                    if !s.label.is_empty() {
                        any_label = true;
                        d.label(s.label.clone()).legend(move |(x, y)| {
                            EmptyElement::at((x, y))
                                + PathElement::new(vec![(0, 0), (18, 0)], c.stroke_width(3))
                                + Circle::new((9, 0), 4, c.filled())
                        });
                    }
                    continue;
                } else if s.dashed {
                    chart
                        .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                        .map_err(|e| e.to_string())?
                } else {
                    chart
                        .draw_series(LineSeries::new(pts, style))
                        .map_err(|e| e.to_string())?
                };
                if !s.label.is_empty() {
                    any_label = true;
                    drawn.label(s.label.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(3))
                    });
                }
            }
            if any_label {
                let position = if p.legend_auto {
                    let area = chart.plotting_area();
                    let base = area.get_base_pixel();
                    let dim = area.dim_in_pixel();
                    let pixel = |x: f64, y: f64| -> Option<(f64, f64)> {
                        let ok = x.is_finite()
                            && y.is_finite()
                            && (!p.log_x || x > 0.0)
                            && (!p.log_y || y > 0.0);
                        ok.then(|| {
                            let (u, v) = chart.backend_coord(&(x, y));
                            ((u - base.0) as f64, (v - base.1) as f64)
                        })
                    };
                    legend_spot(p, dim, &pixel, |t| {
                        area.estimate_text_size(t, &TextStyle::from(("sans-serif", 14).into_font()))
                            .map_or((8 * t.len() as u32, 16), |d| d)
                    })
                } else {
                    SeriesLabelPosition::UpperRight
                };
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.85))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 14))
                    .position(position)
                    .draw()
                    .map_err(|e| e.to_string())?;
            }
        }};
    }
    match (p.log_x, p.log_y) {
        (false, false) => finish!(
            b.build_cartesian_2d(xr.0..xr.1, yr.0..yr.1)
                .map_err(|e| e.to_string())?
        ),
        (true, false) => finish!(
            b.build_cartesian_2d((xr.0..xr.1).log_scale(), yr.0..yr.1)
                .map_err(|e| e.to_string())?
        ),
        (false, true) => finish!(
            b.build_cartesian_2d(xr.0..xr.1, (yr.0..yr.1).log_scale())
                .map_err(|e| e.to_string())?
        ),
        (true, true) => finish!(
            b.build_cartesian_2d((xr.0..xr.1).log_scale(), (yr.0..yr.1).log_scale())
                .map_err(|e| e.to_string())?
        ),
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn envelope_keeps_extremes() {
        let x: Vec<f64> = (0..10_000).map(|i| i as f64).collect();
        let mut y = vec![0.0; 10_000];
        y[5_123] = 7.0;
        y[777] = -3.0;
        let e = envelope(&x, &y, 100);
        assert!(e.len() <= 200);
        assert!(e.iter().any(|p| p.1 == 7.0) && e.iter().any(|p| p.1 == -3.0));
    }

    #[test]
    fn figure_renders_png() {
        let dir = std::env::temp_dir().join(format!("haulsim-plot-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let p = dir.join("t.png");
        let x: Vec<f64> = (1..200).map(|i| i as f64 * 0.01).collect();
        let y: Vec<f64> = x.iter().map(|v| v.powi(-2)).collect();
        let f = Figure::new(
            "test",
            vec![Panel {
                title: "PSD".into(),
                x_label: "n [cycles/m]".into(),
                y_label: "Gd [m^3]".into(),
                log_x: true,
                log_y: true,
                series: vec![
                    Series::line("a", x.clone(), y.clone(), 0),
                    Series::reference("b", x, y, 1),
                ],
                legend_auto: true,
            }],
        );
        f.save(&p).unwrap();
        let bytes = std::fs::read(&p).unwrap();
        assert_eq!(&bytes[1..4], b"PNG");
        std::fs::remove_dir_all(&dir).unwrap();
    }
}
