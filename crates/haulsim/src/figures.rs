//! Figures of the stage results, drawn by the caller from the typed results
//! ([`road_png`], [`psd_png`], [`life_png`], [`study_png`]) or, for the loads time history,
//! by a record sink ([`LoadsPlot`]).

use std::path::{Path, PathBuf};

use crate::error::Result;
use crate::life::{DamageResult, LocationLife};
use crate::plot::{Figure, Panel, Series};
use crate::psd_stage::{PSD_CHANNELS, PsdResult};
use crate::road_stage::RoadReport;
use crate::sink::{Chunk, RecordSink, Schema};
use crate::study_stage::{PAPER_POINTS_H012, StudyPlan, StudyResult};

/// Channels shown in `loads.png`.
pub const PLOT_CHANNELS: [&str; 10] = [
    "FSA_N", "FSB_N", "FSC_N", "FSD_N", "FCH_N", "FDH_N", "Fd1_N", "Fd2_N", "Fd5_N", "Fd6_N",
];

/// `loads.png` as a record sink: buffers the first 120 s of ten load channels and draws
/// them when the history is complete.
pub struct LoadsPlot {
    path: PathBuf,
    caption: String,
    limit_s: f64,
    index: Vec<usize>,
    t: Vec<f64>,
    values: Vec<Vec<f64>>,
}

impl LoadsPlot {
    /// A plot of the first 120 s into `path` with `caption`.
    pub fn new(path: &Path, caption: impl Into<String>) -> LoadsPlot {
        LoadsPlot {
            path: path.to_path_buf(),
            caption: caption.into(),
            limit_s: 120.0,
            index: Vec::new(),
            t: Vec::new(),
            values: vec![Vec::new(); PLOT_CHANNELS.len()],
        }
    }
}

impl RecordSink for LoadsPlot {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        self.index = PLOT_CHANNELS
            .iter()
            .map(|c| schema.require(c, "loads.png"))
            .collect::<Result<_>>()?;
        let dt = schema.sample_rate_hz.map_or(0.005, |f| 1.0 / f);
        let keep = (self.limit_s / dt).ceil() as usize;
        self.t.reserve(keep);
        Ok(())
    }

    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        let t = chunk.column(0);
        let n = t.iter().take_while(|&&x| x < self.limit_s).count();
        if n == 0 {
            return Ok(());
        }
        self.t.extend_from_slice(&t[..n]);
        for (v, &i) in self.values.iter_mut().zip(&self.index) {
            v.extend_from_slice(&chunk.column(i)[..n]);
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        let kn = |k: usize| self.values[k].iter().map(|v| v / 1e3).collect::<Vec<_>>();
        let panel = |title: &str, ks: &[usize]| Panel {
            title: title.to_string(),
            x_label: "t [s]".into(),
            y_label: "dynamic load [kN]".into(),
            series: ks
                .iter()
                .enumerate()
                .map(|(c, &k)| {
                    Series::line(
                        PLOT_CHANNELS[k].trim_end_matches("_N"),
                        self.t.clone(),
                        kn(k),
                        c,
                    )
                })
                .collect(),
            ..Default::default()
        };
        let span = self.t.last().copied().unwrap_or(0.0);
        Figure::new(
            format!("{}; first {span:.0} s", self.caption),
            vec![
                panel("Front spring seats (vertical)", &[0, 1]),
                panel("Balance-shaft seats (vertical)", &[2, 3]),
                panel(
                    "Balance-shaft seats (horizontal, positive rearwards)",
                    &[4, 5],
                ),
                panel("Dynamic tire loads (compression positive)", &[6, 7, 8, 9]),
            ],
        )
        .save(&self.path)
    }
}

/// `road.png`: the first sections of the profile, the PSDs and the coherence against their
/// targets.
pub fn road_png(r: &RoadReport, n_max: f64, path: &Path, caption: &str) -> Result<()> {
    road_figure(r, n_max, caption).save(path)
}

/// `road.png` as SVG text.
pub fn road_svg(r: &RoadReport, n_max: f64, caption: &str) -> Result<String> {
    road_figure(r, n_max, caption).to_svg()
}

fn road_figure(r: &RoadReport, n_max: f64, caption: &str) -> Figure {
    let check = &r.check;
    let p = &r.preview;
    let span = p.x.last().copied().unwrap_or(0.0);
    let mm = |v: &[f64]| v.iter().map(|q| q * 1e3).collect::<Vec<_>>();
    let keep: Vec<usize> = (1..check.n.len())
        .filter(|&i| check.n[i] > 0.0 && check.n[i] <= n_max)
        .collect();
    let pick = |v: &[f64]| keep.iter().map(|&i| v[i]).collect::<Vec<_>>();
    let band: Vec<usize> = keep
        .iter()
        .copied()
        .filter(|&i| check.psd_target[i] > 0.0)
        .collect();
    Figure::new(
        caption,
        vec![
            Panel {
                title: format!("Profiles (first {span:.0} m): {}", p.what),
                x_label: "x [m]".into(),
                y_label: "q [mm]".into(),
                series: vec![
                    Series::line("left", p.x.clone(), mm(&p.left), 0),
                    Series::line("right", p.x.clone(), mm(&p.right), 1),
                ],
                ..Default::default()
            },
            Panel {
                title:
                    "Displacement PSD of the tracks without bosses (Welch, one-sided) vs ISO 8608 target"
                        .into(),
                x_label: "n [cycles/m]".into(),
                y_label: "Gd [m^3]".into(),
                log_x: true,
                log_y: true,
                series: vec![
                    Series::line("left", pick(&check.n), pick(&check.psd_left), 0),
                    Series::line("right", pick(&check.n), pick(&check.psd_right), 1),
                    Series::reference(
                        "target Gd(n)",
                        band.iter().map(|&i| check.n[i]).collect(),
                        band.iter().map(|&i| check.psd_target[i]).collect(),
                        7,
                    ),
                ],
                ..Default::default()
            },
            Panel {
                title: "Left/right magnitude-squared coherence".into(),
                x_label: "n [cycles/m]".into(),
                y_label: "coherence [-]".into(),
                log_x: true,
                series: vec![
                    Series::line("estimated", pick(&check.n), pick(&check.msc), 2),
                    Series::reference("target", pick(&check.n), pick(&check.msc_target), 7),
                ],
                ..Default::default()
            },
        ],
    )
}

/// `psd.png`: the three PSDs on both roads up to `fmax` [Hz].
pub fn psd_png(r: &PsdResult, fmax: f64, path: &Path, caption: &str) -> Result<()> {
    psd_figure(r, fmax, caption).save(path)
}

/// `psd.png` as SVG text.
pub fn psd_svg(r: &PsdResult, fmax: f64, caption: &str) -> Result<String> {
    psd_figure(r, fmax, caption).to_svg()
}

fn psd_figure(r: &PsdResult, fmax: f64, caption: &str) -> Figure {
    let cut = |s: &signal::Spectrum| -> (Vec<f64>, Vec<f64>) {
        s.freq
            .iter()
            .zip(&s.density)
            .filter(|(f, _)| **f > 0.0 && **f <= fmax)
            .map(|(f, d)| (*f, *d))
            .unzip()
    };
    let titles = [
        "PSD of the front wheel load Fd1",
        "PSD of the front axle acceleration (AccF, axle end 1)",
        "PSD of the balance-shaft seat acceleration (AccBS, seat C)",
    ];
    let s = &r.summary;
    let panels = (0..3)
        .map(|c| {
            let (fa, da) = cut(&r.class[c]);
            let (fb, db) = cut(&r.long[c]);
            Panel {
                title: titles[c].into(),
                x_label: "f [Hz]".into(),
                y_label: format!("PSD [{}]", PSD_CHANNELS[c].2),
                log_y: true,
                series: vec![
                    Series::line("class B road", fa, da, 0),
                    Series::line(
                        format!(
                            "long-waved road (H = {} m, {:.0} %)",
                            s.boss_height_m,
                            100.0 * s.boss_ratio
                        ),
                        fb,
                        db,
                        1,
                    ),
                ],
                ..Default::default()
            }
        })
        .collect();
    Figure::new(caption, panels)
}

/// Life classes of the map: decades of km.
fn class_of(life_km: f64, lo: i32) -> usize {
    if !life_km.is_finite() {
        return usize::MAX;
    }
    (life_km.log10().floor() as i32 - lo).max(0) as usize
}

/// `life.png`: a top view of the two side rails with each station coloured by its life
/// decade (the shorter of its two flanges), and life along each rail.
pub fn life_png(r: &DamageResult, path: &Path, caption: &str) -> Result<()> {
    life_figure(r, caption).save(path)
}

/// `life.png` as SVG text.
pub fn life_svg(r: &DamageResult, caption: &str) -> Result<String> {
    life_figure(r, caption).to_svg()
}

fn life_figure(r: &DamageResult, caption: &str) -> Figure {
    let lives: &[LocationLife] = &r.lives;
    // Worst flange per station (x, y).
    let mut stations: Vec<(f64, f64, f64)> = Vec::new();
    for l in lives {
        match stations
            .iter_mut()
            .find(|s| (s.0 - l.x_m).abs() < 1e-9 && (s.1 - l.y_m).abs() < 1e-9)
        {
            Some(s) => s.2 = s.2.min(l.life_km),
            None => stations.push((l.x_m, l.y_m, l.life_km)),
        }
    }
    let finite: Vec<f64> = stations
        .iter()
        .map(|s| s.2)
        .filter(|v| v.is_finite() && *v > 0.0)
        .collect();
    let lo = finite
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min)
        .log10()
        .floor() as i32;
    let lo = if finite.is_empty() { 0 } else { lo };
    let mut series = Vec::new();
    let xs: Vec<f64> = stations.iter().map(|s| s.0).collect();
    let (xmin, xmax) = xs
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
            (a.min(x), b.max(x))
        });
    for y in stations
        .iter()
        .map(|s| s.1)
        .fold(Vec::<f64>::new(), |mut v, y| {
            if !v.iter().any(|w| (w - y).abs() < 1e-9) {
                v.push(y);
            }
            v
        })
    {
        series.push(Series::reference(
            "",
            vec![xmin - 0.3, xmax + 0.3],
            vec![y, y],
            7,
        ));
    }
    let classes: Vec<usize> = stations.iter().map(|s| class_of(s.2, lo)).collect();
    let mut uniq: Vec<usize> = classes.clone();
    uniq.sort_unstable();
    uniq.dedup();
    for (ci, c) in uniq.iter().enumerate() {
        let pts: Vec<&(f64, f64, f64)> = stations
            .iter()
            .zip(&classes)
            .filter(|(_, k)| *k == c)
            .map(|(s, _)| s)
            .collect();
        let label = if *c == usize::MAX {
            "no damage".to_string()
        } else {
            let d = lo + *c as i32;
            format!("life 1e{d}-1e{} km", d + 1)
        };
        series.push(Series::points(
            label,
            pts.iter().map(|s| s.0).collect(),
            pts.iter().map(|s| s.1).collect(),
            if *c == usize::MAX {
                5
            } else {
                [1, 3, 2, 0, 4, 6][ci.min(5)]
            },
        ));
    }
    // Life along the rails (bottom and top flange of each side).
    let mut along = Vec::new();
    let mut groups: Vec<(String, Vec<f64>, Vec<f64>)> = Vec::new();
    for l in lives {
        let side = if l.y_m >= 0.0 { "left" } else { "right" };
        let flange = if l.z_m < 0.0 { "bottom" } else { "top" };
        let key = format!("{side} rail, {flange} flange");
        if !l.life_km.is_finite() {
            continue;
        }
        match groups.iter_mut().find(|g| g.0 == key) {
            Some(g) => {
                g.1.push(l.x_m);
                g.2.push(l.life_km);
            }
            None => groups.push((key, vec![l.x_m], vec![l.life_km])),
        }
    }
    for (i, (k, x, y)) in groups.into_iter().enumerate() {
        let mut idx: Vec<usize> = (0..x.len()).collect();
        idx.sort_by(|a, b| x[*a].total_cmp(&x[*b]));
        along.push(Series::line(
            k,
            idx.iter().map(|&j| x[j]).collect(),
            idx.iter().map(|&j| y[j]).collect(),
            i,
        ));
    }
    Figure::new(
        caption,
        vec![
            Panel {
                title: "Life map, top view of the side rails (front to the left; worst flange per station)".into(),
                x_label: "x rearwards from the CG [m]".into(),
                y_label: "y, left positive [m]".into(),
                series,
                ..Default::default()
            },
            Panel {
                title: "Life along the side rails".into(),
                x_label: "x rearwards from the CG [m]".into(),
                y_label: "life [km]".into(),
                log_y: true,
                series: along,
                ..Default::default()
            },
        ],
    )
}

/// `study.png`: the paper's Fig. 9 with replicates ([`study_figure`]).
pub fn study_png(r: &StudyResult, plan: &StudyPlan, path: &Path, caption: &str) -> Result<()> {
    study_figure(r, plan, caption).save(path)
}

/// `study.svg`: the same figure as SVG text.
pub fn study_svg(r: &StudyResult, plan: &StudyPlan, caption: &str) -> Result<String> {
    study_figure(r, plan, caption).to_svg()
}

/// One line with markers per group of the first axis (the geometric-mean life over the
/// seeds, i.e. the mean of log10 life) and its 95 % band, against the second axis (ratio
/// in %); the reference case as a labelled band; the paper's points for H = 0.12 m; and a
/// second panel of life against the first axis (H), one line per value of the second.
fn study_figure(r: &StudyResult, plan: &StudyPlan, caption: &str) -> Figure {
    let paper = plan.is_paper_grid();
    let grid: Vec<&crate::StudyCase> = plan.cases.iter().filter(|c| !c.reference).collect();
    let scale = |a: usize, v: f64| {
        if plan.axes.get(a).map(String::as_str) == Some("road.bosses.ratio") {
            100.0 * v
        } else {
            v
        }
    };
    let axis_label = |a: usize| match plan.axes.get(a).map(String::as_str) {
        Some("road.bosses.ratio") => "boss-length ratio road.bosses.ratio [%]".to_string(),
        Some("road.bosses.height") => "boss height H, road.bosses.height [m]".to_string(),
        Some(k) => crate::study_stage::axis_column(k),
        None => "case".into(),
    };
    let ten = |v: f64| 10f64.powf(v);
    // Lines of cases grouped by axis `g`, abscissa axis `x`.
    let panel_of = |g: usize, x: usize, title: String| -> Panel {
        let mut groups: Vec<(String, Vec<&crate::StudyCase>)> = Vec::new();
        for c in &grid {
            let key = c
                .axis_values
                .get(g)
                .map_or(String::new(), |v| format!("{v}"));
            match groups.iter_mut().find(|q| q.0 == key) {
                Some(q) => q.1.push(c),
                None => groups.push((key, vec![*c])),
            }
        }
        let mut series = Vec::new();
        let mut xs_all = Vec::new();
        for (i, (key, members)) in groups.iter().enumerate() {
            let pts: Vec<(f64, &crate::CaseSummary)> = members
                .iter()
                .enumerate()
                .map(|(j, c)| {
                    (
                        c.axis_number(x).map_or(j as f64, |v| scale(x, v)),
                        &r.cases[c.index],
                    )
                })
                .collect();
            let xs: Vec<f64> = pts.iter().map(|p| p.0).collect();
            xs_all.extend(xs.iter().copied());
            let name = plan
                .axes
                .get(g)
                .map_or(String::new(), |k| match k.as_str() {
                    "road.bosses.height" => format!("H = {key} m"),
                    "road.bosses.ratio" => {
                        format!("ratio = {:.0} %", key.parse::<f64>().unwrap_or(0.0) * 100.0)
                    }
                    k => format!("{k} = {key}"),
                });
            if r.seeds > 1 {
                series.push(Series::band(
                    "",
                    xs.clone(),
                    pts.iter().map(|p| ten(p.1.ci95_low_log10_life)).collect(),
                    pts.iter().map(|p| ten(p.1.ci95_high_log10_life)).collect(),
                    i,
                ));
            }
            series.push(Series::line_with_markers(
                name,
                xs,
                pts.iter().map(|p| p.1.geometric_mean_life_km).collect(),
                i,
            ));
        }
        if let Some(refc) = plan.reference() {
            let c = &r.cases[refc.index];
            let lo = xs_all.iter().copied().fold(f64::INFINITY, f64::min);
            let hi = xs_all.iter().copied().fold(f64::NEG_INFINITY, f64::max);
            let name = if refc.label == "road.bosses.height = 0" {
                "reference: random road alone".to_string()
            } else {
                format!("reference: {}", refc.label)
            };
            if r.seeds > 1 {
                series.push(Series::band(
                    format!("{name} (95 % CI)"),
                    vec![lo, hi],
                    vec![ten(c.ci95_low_log10_life); 2],
                    vec![ten(c.ci95_high_log10_life); 2],
                    7,
                ));
            }
            series.push(Series::reference(
                if r.seeds > 1 { String::new() } else { name },
                vec![lo, hi],
                vec![c.geometric_mean_life_km; 2],
                7,
            ));
        }
        Panel {
            title,
            x_label: axis_label(x),
            y_label: "life of the weakest location [km]".into(),
            log_y: true,
            series,
            legend_auto: true,
            ..Default::default()
        }
    };
    let n = r.seeds;
    let mut panels = Vec::new();
    if plan.axes.len() >= 2 {
        let mut p1 = panel_of(
            0,
            1,
            format!(
                "Life against {} (geometric mean over {n} seeds, 95 % band), one line per {}",
                axis_label(1),
                axis_label(0)
            ),
        );
        if paper {
            p1.series.push(Series::crosses(
                "paper, H = 0.12 m (its Fig. 9)",
                PAPER_POINTS_H012.iter().map(|p| 100.0 * p.0).collect(),
                PAPER_POINTS_H012.iter().map(|p| p.1).collect(),
                7,
            ));
        }
        panels.push(p1);
        panels.push(panel_of(
            1,
            0,
            format!(
                "Life against {} (geometric mean over {n} seeds, 95 % band)",
                axis_label(0)
            ),
        ));
    } else {
        panels.push(panel_of(
            usize::MAX,
            0,
            format!(
                "Life against {} (geometric mean over {n} seeds, 95 % band)",
                axis_label(0)
            ),
        ));
    }
    let mut f = Figure::new(caption, panels);
    f.panel_height = 460;
    f
}
