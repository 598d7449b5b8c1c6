//! `report.html` in a real browser: headless Chromium (Debian's `chromium`) loads the report
//! of a short run and of a small study, takes a screenshot, and the test checks that no
//! console error or failed load happened, that every figure (`<img>`, `<svg>`) has a non-zero
//! size, and that every number marked `data-key` shows the value `summary.json` has there.
//!
//! Chromium missing: the test fails with a message saying how to install it, unless
//! `HAULSIM_SKIP_BROWSER=1` is set (then it prints that it skipped). `CHROMIUM=/path` picks
//! the browser binary (default: `chromium`, then `chromium-browser`, on the PATH).

use std::path::{Path, PathBuf};
use std::process::Command;

fn haulsim(args: &[&str], cwd: &Path) {
    let o = Command::new(env!("CARGO_BIN_EXE_haulsim"))
        .args(args)
        .current_dir(cwd)
        .output()
        .expect("run haulsim");
    assert!(
        o.status.success(),
        "haulsim {args:?}: {}\n{}",
        String::from_utf8_lossy(&o.stdout),
        String::from_utf8_lossy(&o.stderr)
    );
}

fn chromium() -> Option<PathBuf> {
    if let Ok(p) = std::env::var("CHROMIUM") {
        return Some(PathBuf::from(p));
    }
    let path = std::env::var_os("PATH")?;
    for name in ["chromium", "chromium-browser"] {
        for dir in std::env::split_paths(&path) {
            let p = dir.join(name);
            if p.is_file() {
                return Some(p);
            }
        }
    }
    None
}

/// Records errors (script errors, failed loads, console.error) and, once the page has loaded,
/// the rendered size of every figure, into `<pre id="haulsim-check">` for `--dump-dom`.
const CHECK_SCRIPT: &str = r#"<script>
window.__errors = [];
window.addEventListener('error', function (e) {
  window.__errors.push(String(e.message || (e.target && (e.target.src || e.target.href)) || 'error'));
}, true);
window.addEventListener('unhandledrejection', function (e) { window.__errors.push('unhandled rejection: ' + e.reason); });
(function () {
  var orig = console.error;
  console.error = function () { window.__errors.push(Array.prototype.join.call(arguments, ' ')); orig.apply(console, arguments); };
})();
window.addEventListener('load', function () {
  var figs = [];
  document.querySelectorAll('img, svg').forEach(function (el) {
    if (el.parentElement && el.parentElement.closest('svg')) { return; }
    var r = el.getBoundingClientRect();
    figs.push({ tag: el.tagName.toLowerCase(), width: r.width, height: r.height,
                natural: el.tagName === 'IMG' ? el.naturalWidth : -1 });
  });
  var p = document.createElement('pre');
  p.id = 'haulsim-check';
  p.textContent = JSON.stringify({ errors: window.__errors, figures: figs });
  document.body.appendChild(p);
});
</script>"#;

struct Rendered {
    dom: String,
    errors: Vec<String>,
    figures: Vec<serde_json::Value>,
}

fn render(browser: &Path, html: &Path, screenshot: &Path, work: &Path) -> Rendered {
    let page = std::fs::read_to_string(html).expect("report.html");
    assert!(
        !page.contains("<script"),
        "the report itself must need no JavaScript"
    );
    assert!(
        !page.contains("src=\"http") && !page.contains("href=\"http") && !page.contains("url(http"),
        "the report must load nothing from the network"
    );
    let checked = work.join("checked.html");
    std::fs::write(
        &checked,
        page.replacen("<head>", &format!("<head>\n{CHECK_SCRIPT}"), 1),
    )
    .unwrap();
    let url = format!("file://{}", checked.display());
    let common = [
        "--headless",
        "--no-sandbox",
        "--disable-gpu",
        "--disable-quic",
        "--no-first-run",
        "--disable-background-networking",
        "--disable-component-update",
        "--disable-sync",
        "--hide-scrollbars",
        "--window-size=1200,2400",
        "--virtual-time-budget=10000",
    ];
    let run = |extra: &[String], profile: &str| {
        let mut args: Vec<String> = common.iter().map(|s| s.to_string()).collect();
        args.push(format!("--user-data-dir={}", work.join(profile).display()));
        args.extend(extra.iter().cloned());
        args.push(url.clone());
        let o = Command::new(browser)
            .args(&args)
            .output()
            .expect("start chromium");
        assert!(
            o.status.success(),
            "chromium {args:?} failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        o
    };
    let dump = run(&["--dump-dom".to_string()], "profile-dom");
    run(
        &[format!("--screenshot={}", screenshot.display())],
        "profile-shot",
    );
    let dom = String::from_utf8_lossy(&dump.stdout).into_owned();
    let start = dom
        .find("<pre id=\"haulsim-check\">")
        .expect("the check script ran (page loaded)");
    let rest = &dom[start + "<pre id=\"haulsim-check\">".len()..];
    let json = &rest[..rest.find("</pre>").unwrap()];
    let json = json
        .replace("&quot;", "\"")
        .replace("&amp;", "&")
        .replace("&lt;", "<")
        .replace("&gt;", ">");
    let v: serde_json::Value = serde_json::from_str(&json).expect("check JSON");
    Rendered {
        errors: v["errors"]
            .as_array()
            .unwrap()
            .iter()
            .map(|e| e.as_str().unwrap_or("").to_string())
            .collect(),
        figures: v["figures"].as_array().unwrap().clone(),
        dom,
    }
}

fn unescape(s: &str) -> String {
    s.replace("&quot;", "\"")
        .replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
}

/// Every `data-key="p" data-value="v">text<` of the DOM.
fn marked(dom: &str) -> Vec<(String, String, String)> {
    let mut out = Vec::new();
    let mut rest = dom;
    while let Some(i) = rest.find("data-key=\"") {
        rest = &rest[i + 10..];
        let key = &rest[..rest.find('"').unwrap()];
        let vi = rest.find("data-value=\"").unwrap();
        let r2 = &rest[vi + 12..];
        let value = &r2[..r2.find('"').unwrap()];
        let t = &r2[r2.find('>').unwrap() + 1..];
        let text = &t[..t.find('<').unwrap()];
        out.push((unescape(key), unescape(value), unescape(text)));
    }
    out
}

fn lookup<'a>(v: &'a serde_json::Value, path: &str) -> Option<&'a serde_json::Value> {
    let mut cur = v;
    for p in path.split('.') {
        cur = match cur {
            serde_json::Value::Array(a) => a.get(p.parse::<usize>().ok()?)?,
            serde_json::Value::Object(m) => m.get(p)?,
            _ => return None,
        };
    }
    Some(cur)
}

fn check_page(r: &Rendered, summary: &Path, must: &[&str]) {
    assert!(r.errors.is_empty(), "errors in the page: {:?}", r.errors);
    assert!(!r.figures.is_empty(), "no figures");
    for f in &r.figures {
        let (w, h) = (f["width"].as_f64().unwrap(), f["height"].as_f64().unwrap());
        assert!(w > 0.0 && h > 0.0, "a figure without size: {f}");
        assert!(
            f["natural"].as_f64().unwrap() != 0.0,
            "an image that did not load: {f}"
        );
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(summary).unwrap()).unwrap();
    let marks = marked(&r.dom);
    for m in must {
        assert!(
            marks.iter().any(|(k, _, _)| k == m),
            "the page does not show {m}"
        );
    }
    for (key, value, text) in &marks {
        let want = lookup(&s, key).unwrap_or_else(|| panic!("{key} is not in summary.json"));
        let got: serde_json::Value = serde_json::from_str(value).unwrap();
        assert_eq!(
            &got, want,
            "{key}: the page's value differs from summary.json"
        );
        if let Some(x) = want.as_f64() {
            // Shown with 4 significant digits: within half a unit of the 4th digit.
            let shown: f64 = text
                .trim()
                .parse()
                .unwrap_or_else(|_| panic!("{key}: \"{text}\" is not a number"));
            assert!(
                (shown - x).abs() <= 5e-4 * x.abs() + 1e-300,
                "{key}: the page shows {text}, summary.json has {x}"
            );
        } else if let Some(t) = want.as_str() {
            assert_eq!(text, t, "{key}");
        }
    }
}

fn browser_or_skip() -> Option<PathBuf> {
    match chromium() {
        Some(b) => Some(b),
        None if std::env::var("HAULSIM_SKIP_BROWSER").is_ok_and(|v| v == "1") => {
            eprintln!("val_report_in_chromium: skipped (HAULSIM_SKIP_BROWSER=1, no chromium)");
            None
        }
        None => panic!(
            "chromium not found: install Debian's chromium (apt-get install -y chromium; .ci/run does this), point CHROMIUM=/path at a Chromium binary, or set HAULSIM_SKIP_BROWSER=1 to skip the browser test"
        ),
    }
}

#[test]
fn val_report_in_chromium() {
    let Some(browser) = browser_or_skip() else {
        return;
    };
    let d = tempfile::tempdir().unwrap();
    let w = d.path();
    haulsim(&["run", "--set", "road.length=300", "--out", "run"], w);
    let r = render(&browser, &w.join("run/report.html"), &w.join("run.png"), w);
    check_page(
        &r,
        &w.join("run/summary.json"),
        &[
            "fatigue.worst.0.life_km",
            "fatigue.distance_km",
            "road.rms_left_m",
            "simulation.channels.FSA_N.rms",
            "simulation.static_loads.FSA_N",
        ],
    );
    assert!(
        std::fs::metadata(w.join("run.png")).unwrap().len() > 10_000,
        "screenshot"
    );
    haulsim(
        &[
            "study",
            "--set",
            "road.length=150",
            "--set",
            "study.seeds=2",
            "--out",
            "st",
        ],
        w,
    );
    let r = render(&browser, &w.join("st/report.html"), &w.join("st.png"), w);
    check_page(
        &r,
        &w.join("st/summary.json"),
        &[
            "study.cases.0.mean_log10_life",
            "study.trends.0.pearson_life",
        ],
    );
}
