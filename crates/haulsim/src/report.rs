//! `report.html`: one self-contained page per `run` or `study` (figures as inline SVG, no
//! network, no JavaScript), for a person to read, send and archive.
//!
//! Every key number is printed from `summary.json`'s own value and marked with
//! `data-key="<dotted path in summary.json>"` and `data-value="<the JSON value>"`, so a test
//! (and a reader) can check that the page says what the summary says.

use serde_json::Value;

use crate::error::{Error, Result};
use crate::life::DamageResult;
use crate::provenance::Summary;
use crate::study_stage::{StudyPlan, StudyResult};

/// HTML-escapes text.
pub fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn lookup<'a>(v: &'a Value, path: &str) -> Option<&'a Value> {
    let mut cur = v;
    for p in path.split('.') {
        cur = match cur {
            Value::Array(a) => a.get(p.parse::<usize>().ok()?)?,
            Value::Object(m) => m.get(p)?,
            _ => return None,
        };
    }
    Some(cur)
}

/// Formats a number with 4 significant digits (scientific outside 1e-3..1e5).
fn fmt_num(x: f64) -> String {
    if !x.is_finite() {
        return format!("{x}");
    }
    let a = x.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e5).contains(&a) {
        let digits = (3 - a.log10().floor() as i32).max(0) as usize;
        format!("{x:.digits$}")
    } else {
        format!("{x:.3e}")
    }
}

struct Page {
    summary: Value,
    body: String,
}

impl Page {
    /// A number of `summary.json` at `path`, marked for the checks; "—" when absent.
    fn key(&self, path: &str) -> String {
        match lookup(&self.summary, path) {
            Some(v @ Value::Number(n)) => {
                let x = n.as_f64().unwrap_or(f64::NAN);
                let shown = if n.is_u64() || n.is_i64() {
                    n.to_string()
                } else {
                    fmt_num(x)
                };
                format!(
                    "<span class=\"num\" data-key=\"{}\" data-value=\"{}\">{}</span>",
                    esc(path),
                    esc(&v.to_string()),
                    shown
                )
            }
            Some(Value::String(s)) => format!(
                "<span data-key=\"{}\" data-value=\"{}\">{}</span>",
                esc(path),
                esc(&Value::String(s.clone()).to_string()),
                esc(s)
            ),
            Some(Value::Null) => "∞ / undefined".into(),
            Some(other) => esc(&other.to_string()),
            None => "—".into(),
        }
    }

    fn h2(&mut self, id: &str, title: &str) {
        self.body
            .push_str(&format!("<h2 id=\"{id}\">{}</h2>\n", esc(title)));
    }

    fn p(&mut self, html: &str) {
        self.body.push_str(&format!("<p>{html}</p>\n"));
    }

    fn table(&mut self, head: &[&str], rows: Vec<Vec<String>>) {
        self.body.push_str("<table><thead><tr>");
        for h in head {
            self.body.push_str(&format!("<th>{}</th>", esc(h)));
        }
        self.body.push_str("</tr></thead><tbody>\n");
        for r in rows {
            self.body.push_str("<tr>");
            for c in r {
                self.body.push_str(&format!("<td>{c}</td>"));
            }
            self.body.push_str("</tr>\n");
        }
        self.body.push_str("</tbody></table>\n");
    }

    fn figure(&mut self, svg: &str, caption: &str) {
        // The SVG's own size is kept as its aspect; CSS scales it to the page width.
        let svg = svg
            .trim_start_matches("<?xml version=\"1.0\" encoding=\"UTF-8\"?>")
            .trim();
        self.body.push_str(&format!(
            "<figure>{svg}<figcaption>{}</figcaption></figure>\n",
            esc(caption)
        ));
    }

    fn provenance(&mut self) {
        self.h2("provenance", "Provenance");
        let prov = lookup(&self.summary, "provenance")
            .cloned()
            .unwrap_or(Value::Null);
        let cmd = prov["command_line"]
            .as_array()
            .map(|a| {
                a.iter()
                    .map(|v| v.as_str().unwrap_or("").to_string())
                    .collect::<Vec<_>>()
                    .join(" ")
            })
            .unwrap_or_default();
        let rows = vec![
            vec!["haulsim".into(), self.key("provenance.haulsim_version")],
            vec!["git commit".into(), self.key("provenance.git_commit")],
            vec!["command line".into(), format!("<code>{}</code>", esc(&cmd))],
            vec!["scenario file".into(), self.key("provenance.scenario_file")],
            vec!["road seed".into(), self.key("provenance.seed")],
            vec![
                "scenario SHA-256".into(),
                format!("<code>{}</code>", self.key("provenance.scenario_sha256")),
            ],
        ];
        self.table(&["", ""], rows);
        if let Some(inputs) = prov["inputs"].as_array().filter(|a| !a.is_empty()) {
            let rows = inputs
                .iter()
                .map(|i| vec![esc(i["file"].as_str().unwrap_or(""))])
                .collect();
            self.table(&["input files"], rows);
        }
    }

    fn scenario(&mut self) {
        self.h2("scenario", "Scenario (full, resolved)");
        let toml = lookup(&self.summary, "provenance.scenario_toml")
            .and_then(|v| v.as_str())
            .unwrap_or("")
            .to_string();
        self.body
            .push_str(&format!("<pre class=\"scenario\">{}</pre>\n", esc(&toml)));
    }

    fn finish(self, title: &str) -> String {
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n<meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n<title>{}</title>\n<style>\n{CSS}</style>\n</head>\n<body>\n<main>\n<h1>{}</h1>\n{}</main>\n</body>\n</html>\n",
            esc(title),
            esc(title),
            self.body
        )
    }
}

const CSS: &str = "body{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;margin:0;background:#fafafa;color:#222}
main{max-width:1150px;margin:0 auto;padding:1em 2em;background:#fff}
h1{font-size:1.6em;border-bottom:2px solid #1f77b4;padding-bottom:.3em}
h2{font-size:1.25em;margin-top:1.6em;border-bottom:1px solid #ddd}
table{border-collapse:collapse;margin:.6em 0;font-size:.9em}
th,td{border:1px solid #ccc;padding:.2em .6em;text-align:left;vertical-align:top}
th{background:#f0f4f8}
td .num,.num{font-variant-numeric:tabular-nums}
figure{margin:1em 0}
figure svg{width:100%;height:auto;display:block;border:1px solid #eee}
figcaption{font-size:.85em;color:#555}
pre.scenario{background:#f6f6f6;padding:.8em;font-size:.8em;overflow-x:auto;border:1px solid #ddd}
.key{background:#eef6ee;border:1px solid #9c9;padding:.6em 1em;margin:1em 0}
.verdict{background:#fff6e6;border:1px solid #e5b567;padding:.6em 1em}
nav a{margin-right:1em}
";

/// Figures of a run as inline SVG.
pub struct RunFigures {
    /// `road.png` as SVG.
    pub road: String,
    /// `psd.png` as SVG.
    pub psd: String,
    /// `life.png` as SVG.
    pub life: String,
}

/// `report.html` of `run`: the summary's numbers, the typed damage for the ranked table,
/// and the figures.
pub fn run_html(summary: &Summary, damage: &DamageResult, figures: &RunFigures) -> Result<String> {
    let value = serde_json::to_value(summary).map_err(|e| Error::internal_from("report", e))?;
    let mut pg = Page {
        summary: value,
        body: String::new(),
    };
    pg.body.push_str("<nav><a href=\"#result\">result</a><a href=\"#road\">road</a><a href=\"#loads\">loads</a><a href=\"#liftoff\">lift-off</a><a href=\"#psd\">PSD</a><a href=\"#life\">life</a><a href=\"#weak\">weak points</a><a href=\"#provenance\">provenance</a><a href=\"#scenario\">scenario</a></nav>\n");
    pg.h2("result", "Result");
    let k = |pg: &Page, p: &str| pg.key(p);
    let html = format!(
        "<div class=\"key\">Weakest location <b>{}</b> ({}): life <b>{} km</b>, damage {} over {} km of road at {} locations.</div>",
        k(&pg, "fatigue.worst.0.location"),
        k(&pg, "fatigue.worst.0.region"),
        k(&pg, "fatigue.worst.0.life_km"),
        k(&pg, "fatigue.worst.0.damage"),
        k(&pg, "fatigue.distance_km"),
        k(&pg, "fatigue.locations"),
    );
    pg.body.push_str(&html);
    pg.p(&format!(
        "S-N curve: {}; Miner: {}; mean stress: {}; residue: {}.",
        k(&pg, "fatigue.settings.sn_curve"),
        k(&pg, "fatigue.settings.miner"),
        k(&pg, "fatigue.settings.mean_stress"),
        k(&pg, "fatigue.settings.residue"),
    ));

    pg.h2("road", "Road check");
    let rows = vec![
        vec!["length [m]".into(), k(&pg, "road.length_m")],
        vec!["grid points".into(), k(&pg, "road.points")],
        vec!["RMS left [m]".into(), k(&pg, "road.rms_left_m")],
        vec!["RMS right [m]".into(), k(&pg, "road.rms_right_m")],
        vec!["RMS of the band [m]".into(), k(&pg, "road.rms_band_m")],
        vec!["bosses".into(), k(&pg, "road.boss_count")],
        vec![
            "boss ratio target [-]".into(),
            k(&pg, "road.boss_ratio_target"),
        ],
        vec![
            "boss ratio achieved [-]".into(),
            k(&pg, "road.boss_ratio_achieved"),
        ],
        vec!["distance driven [m]".into(), k(&pg, "road.distance_m")],
    ];
    pg.table(&["quantity", "value"], rows);
    let bands = lookup(&pg.summary, "road.coherence")
        .and_then(|v| v.as_array())
        .map_or(0, |a| a.len());
    let rows = (0..bands)
        .map(|i| {
            vec![
                k(&pg, &format!("road.coherence.{i}.n_lo")),
                k(&pg, &format!("road.coherence.{i}.n_hi")),
                k(&pg, &format!("road.coherence.{i}.achieved")),
                k(&pg, &format!("road.coherence.{i}.target")),
            ]
        })
        .collect();
    pg.table(
        &[
            "n from [cycles/m]",
            "to [cycles/m]",
            "coherence achieved",
            "target",
        ],
        rows,
    );
    pg.figure(
        &figures.road,
        "Road profiles, displacement PSD and coherence against their targets (road.png).",
    );

    pg.h2("loads", "Static loads, dynamic RMS and peaks");
    let statics: Vec<String> = lookup(&pg.summary, "simulation.static_loads")
        .and_then(|v| v.as_object())
        .map(|m| m.keys().cloned().collect())
        .unwrap_or_default();
    let rows = statics
        .iter()
        .map(|c| vec![esc(c), k(&pg, &format!("simulation.static_loads.{c}"))])
        .collect();
    pg.table(&["static load", "value [N]"], rows);
    let channels: Vec<String> = lookup(&pg.summary, "simulation.channels")
        .and_then(|v| v.as_object())
        .map(|m| {
            m.keys()
                .filter(|c| c.ends_with("_N") || c.ends_with("_mps2"))
                .cloned()
                .collect()
        })
        .unwrap_or_default();
    let rows = channels
        .iter()
        .map(|c| {
            let p = format!("simulation.channels.{c}");
            vec![
                esc(c),
                k(&pg, &format!("{p}.rms")),
                k(&pg, &format!("{p}.std")),
                k(&pg, &format!("{p}.min")),
                k(&pg, &format!("{p}.max")),
            ]
        })
        .collect();
    pg.p("Dynamic values about static equilibrium; loads positive in compression.");
    pg.table(&["channel", "RMS", "std", "min", "max"], rows);

    pg.h2("liftoff", "Lift-off");
    let wheels = lookup(&pg.summary, "simulation.contact_per_wheel")
        .and_then(|v| v.as_array())
        .map_or(0, |a| a.len());
    if wheels > 0 {
        let rows = (0..wheels)
            .map(|i| {
                let p = format!("simulation.contact_per_wheel.{i}");
                vec![
                    k(&pg, &format!("{p}.wheel")),
                    k(&pg, &format!("{p}.airborne_s")),
                    k(&pg, &format!("{p}.airborne_share")),
                    k(&pg, &format!("{p}.flights")),
                    k(&pg, &format!("{p}.landings")),
                    k(&pg, &format!("{p}.largest_landing_load_n")),
                ]
            })
            .collect();
        pg.table(
            &[
                "wheel",
                "airborne [s]",
                "airborne share [-]",
                "flights",
                "landings",
                "largest landing load [N]",
            ],
            rows,
        );
    }
    let events = lookup(&pg.summary, "simulation.lift_off")
        .and_then(|v| v.as_array())
        .map_or(0, |a| a.len());
    pg.p(&format!(
        "Events of negative total tire load (where the linear model does not hold): {events}{}",
        if events > 20 { "; the first 20:" } else { "" }
    ));
    if events > 0 {
        let rows = (0..events.min(20))
            .map(|i| {
                let p = format!("simulation.lift_off.{i}");
                vec![
                    k(&pg, &format!("{p}.wheel")),
                    k(&pg, &format!("{p}.start_s")),
                    k(&pg, &format!("{p}.duration_s")),
                    k(&pg, &format!("{p}.min_total_load_N")),
                ]
            })
            .collect();
        pg.table(
            &[
                "wheel",
                "start [s]",
                "duration [s]",
                "lowest total load [N]",
            ],
            rows,
        );
    }

    pg.h2("psd", "Power spectral densities (the paper's Fig. 8)");
    pg.figure(&figures.psd, "PSDs of the front wheel load, the front axle and the balance-shaft seat accelerations: class B road against the long-waved road (psd.png).");

    pg.h2("life", "Life map");
    pg.figure(&figures.life, "Life decade of every station of the side rails (top view) and life along the rails (life.png).");

    pg.h2("weak", "Weak points, ranked, by region");
    let mut regions: Vec<String> = Vec::new();
    let ranked = damage.ranked();
    for l in &ranked {
        if !regions.contains(&l.region) {
            regions.push(l.region.clone());
        }
    }
    let mut rows = Vec::new();
    for reg in &regions {
        for (i, l) in ranked
            .iter()
            .filter(|l| &l.region == reg)
            .take(3)
            .enumerate()
        {
            let overall = ranked
                .iter()
                .position(|x| std::ptr::eq(*x, *l))
                .unwrap_or(0)
                + 1;
            rows.push(vec![
                if i == 0 {
                    format!("<b>{}</b>", esc(reg))
                } else {
                    String::new()
                },
                overall.to_string(),
                esc(&l.location),
                fmt_num(l.life_km),
                fmt_num(l.damage),
                fmt_num(l.residue_share),
            ]);
        }
    }
    pg.table(
        &[
            "region",
            "overall rank",
            "location",
            "life [km]",
            "damage [-]",
            "residue share [-]",
        ],
        rows,
    );
    pg.provenance();
    pg.scenario();
    Ok(pg.finish("haulsim run report"))
}

/// `report.html` of `study` (and `merge`).
pub fn study_html(
    summary: &Summary,
    plan: &StudyPlan,
    r: &StudyResult,
    svg: &str,
) -> Result<String> {
    let value = serde_json::to_value(summary).map_err(|e| Error::internal_from("report", e))?;
    let mut pg = Page {
        summary: value,
        body: String::new(),
    };
    let k = |pg: &Page, p: &str| pg.key(p);
    pg.body.push_str("<nav><a href=\"#claims\">the paper's claims</a><a href=\"#fig9\">Fig. 9</a><a href=\"#cases\">cases</a><a href=\"#trends\">correlations</a><a href=\"#fits\">fits in H</a><a href=\"#provenance\">provenance</a><a href=\"#scenario\">scenario</a></nav>\n");
    pg.p(&format!(
        "{} cases x {} seeds = {} runs; axes: {}.",
        plan.cases.len(),
        k(&pg, "study.seeds"),
        plan.jobs(),
        esc(&plan.axes.join(", "))
    ));
    if let Some(v) = &r.verdict {
        pg.h2("claims", "The paper's claims on these replicates");
        // Each claim with its per-case lines nested under it.
        let mut s = String::from("<div class=\"verdict\"><ul>");
        let mut open = false;
        for l in &v.lines {
            let l = l.trim();
            if l.starts_with("claim") || !open {
                if open {
                    s.push_str("</ul></li>");
                }
                s.push_str(&format!("<li>{}<ul>", esc(l)));
                open = true;
            } else {
                s.push_str(&format!("<li>{}</li>", esc(l)));
            }
        }
        if open {
            s.push_str("</ul></li>");
        }
        s.push_str("</ul></div>\n");
        pg.body.push_str(&s);
    }
    pg.h2("fig9", "Fig. 9 with replicates");
    pg.figure(svg, "Top: life of the weakest location against the boss-length ratio, one line per boss height (geometric mean over the seeds, 95 % band); the reference road as a band; the paper's points for H = 0.12 m as crosses. Bottom: life against H (study.png, study.svg).");
    pg.h2("cases", "Cases (study_summary.csv)");
    let mut head: Vec<String> = vec!["case".into()];
    head.extend(plan.axes.iter().cloned());
    head.extend(
        [
            "mean log10 life [km]",
            "95 % CI",
            "median log10 life",
            "geometric mean life [km]",
            "weakest region (share)",
        ]
        .map(String::from),
    );
    let rows = r
        .cases
        .iter()
        .enumerate()
        .map(|(i, c)| {
            let p = format!("study.cases.{i}");
            let mut row = vec![if c.reference {
                format!("{} (reference)", c.case)
            } else {
                c.case.to_string()
            }];
            row.extend(c.axis_values.iter().map(|v| esc(v)));
            row.push(k(&pg, &format!("{p}.mean_log10_life")));
            row.push(format!(
                "{} .. {}",
                k(&pg, &format!("{p}.ci95_low_log10_life")),
                k(&pg, &format!("{p}.ci95_high_log10_life"))
            ));
            row.push(k(&pg, &format!("{p}.median_log10_life")));
            row.push(k(&pg, &format!("{p}.geometric_mean_life_km")));
            row.push(format!(
                "{} ({})",
                k(&pg, &format!("{p}.weakest_region")),
                k(&pg, &format!("{p}.weakest_region_share"))
            ));
            row
        })
        .collect();
    let head_ref: Vec<&str> = head.iter().map(String::as_str).collect();
    pg.table(&head_ref, rows);
    if !r.trends.is_empty() {
        pg.h2(
            "trends",
            "Correlation of life with the second axis (study_trends.csv)",
        );
        let rows = (0..r.trends.len())
            .map(|i| {
                let p = format!("study.trends.{i}");
                vec![
                    esc(&r.trends[i].group),
                    k(&pg, &format!("{p}.pearson_life")),
                    format!(
                        "{} .. {}",
                        k(&pg, &format!("{p}.pearson_life_ci95.0")),
                        k(&pg, &format!("{p}.pearson_life_ci95.1"))
                    ),
                    k(&pg, &format!("{p}.pearson_log_life")),
                    format!(
                        "{} .. {}",
                        k(&pg, &format!("{p}.pearson_log_life_ci95.0")),
                        k(&pg, &format!("{p}.pearson_log_life_ci95.1"))
                    ),
                    format!(
                        "{} .. {}",
                        k(&pg, &format!("{p}.single_seed_range.0")),
                        k(&pg, &format!("{p}.single_seed_range.1"))
                    ),
                    k(&pg, &format!("{p}.paper_r")),
                ]
            })
            .collect();
        pg.table(
            &[
                "group",
                "r (life)",
                "95 % bootstrap",
                "r (log10 life)",
                "95 % bootstrap",
                "single seeds",
                "paper",
            ],
            rows,
        );
    }
    if !r.fits.is_empty() {
        pg.h2("fits", "Fits of life against the first axis");
        let rows = (0..r.fits.len())
            .map(|i| {
                let p = format!("study.fits.{i}");
                vec![
                    esc(&r.fits[i].at),
                    k(&pg, &format!("{p}.logarithmic.r2")),
                    k(&pg, &format!("{p}.power_law.r2")),
                    k(&pg, &format!("{p}.power_law.slope")),
                    k(&pg, &format!("{p}.exponential.r2")),
                ]
            })
            .collect();
        pg.table(
            &[
                "at",
                "R² life = a + b ln H",
                "R² power law",
                "exponent",
                "R² log10 life = a + b H",
            ],
            rows,
        );
    }
    pg.provenance();
    pg.scenario();
    Ok(pg.finish("haulsim study report"))
}
