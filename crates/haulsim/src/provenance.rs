//! Provenance of every result: which haulsim made it, from which command line and which
//! resolved scenario. It goes into `summary.json` (or a `<file>.json` sidecar for a command
//! that writes a single file), never into the data files, so data files are byte-identical
//! for the same scenario and seed wherever the scenario file lives.

use std::path::Path;

use serde::{Deserialize, Serialize};

use crate::scenario::Scenario;

/// haulsim's version (the crate version).
pub const VERSION: &str = env!("CARGO_PKG_VERSION");

/// The git commit haulsim was built from, "unknown" when built outside a git checkout.
pub const GIT_COMMIT: &str = env!("HAULSIM_GIT_COMMIT");

/// Where a result came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Provenance {
    /// haulsim version.
    pub haulsim_version: String,
    /// Git commit of the build ("unknown" outside git).
    pub git_commit: String,
    /// The command line, one argument per entry.
    pub command_line: Vec<String>,
    /// The scenario file as given (or "embedded default scenario"); only here, never in
    /// data files.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario_file: Option<String>,
    /// The road seed.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
    /// SHA-256 of the resolved scenario TOML (`scenario_toml`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario_sha256: Option<String>,
    /// The resolved scenario, every key with its value, as TOML text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario_toml: Option<String>,
    /// The same resolved scenario as JSON.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub scenario: Option<serde_json::Value>,
    /// Input files and their own provenance.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub inputs: Vec<InputProvenance>,
}

/// An input file of a command and where it came from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InputProvenance {
    /// The file as given on the command line.
    pub file: String,
    /// Its provenance (from its sidecar or its directory's `summary.json`), or the string
    /// `"unknown: <file name>"`.
    pub provenance: serde_json::Value,
}

impl Provenance {
    /// The provenance of a command without a scenario (`rainflow`).
    pub fn bare(command_line: Vec<String>) -> Provenance {
        Provenance {
            haulsim_version: VERSION.to_string(),
            git_commit: GIT_COMMIT.to_string(),
            command_line,
            scenario_file: None,
            seed: None,
            scenario_sha256: None,
            scenario_toml: None,
            scenario: None,
            inputs: Vec::new(),
        }
    }

    /// The provenance of a command run on `scn`.
    pub fn of(scn: &Scenario, command_line: Vec<String>) -> Provenance {
        Provenance {
            scenario_file: Some(scn.origin().to_string()),
            seed: Some(scn.seed()),
            scenario_sha256: Some(scn.content_hash()),
            scenario_toml: Some(scn.resolved_toml()),
            scenario: Some(scn.resolved_json()),
            ..Provenance::bare(command_line)
        }
    }

    /// Adds an input file with the provenance found for it ([`input_provenance`]).
    pub fn with_input(mut self, file: &Path) -> Provenance {
        self.inputs.push(InputProvenance {
            file: file.display().to_string(),
            provenance: input_provenance(file),
        });
        self
    }
}

/// The provenance of a data file: its sidecar `<file>.json`, else the `summary.json` of
/// its directory when that directory's `manifest.json` lists the file, else
/// `"unknown: <file name>"`.
pub fn input_provenance(file: &Path) -> serde_json::Value {
    let read = |p: &Path| -> Option<serde_json::Value> {
        serde_json::from_str(&std::fs::read_to_string(p).ok()?).ok()
    };
    let name = file
        .file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_default();
    let mut sidecar = file.as_os_str().to_owned();
    sidecar.push(".json");
    if let Some(v) = read(Path::new(&sidecar)) {
        return v.get("provenance").cloned().unwrap_or(v);
    }
    let dir = file
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    if let Some(m) = crate::output::Manifest::read(dir)
        && m.files.iter().any(|f| f.name == name)
        && let Some(v) = read(&dir.join("summary.json"))
        && let Some(p) = v.get("provenance")
    {
        return p.clone();
    }
    serde_json::Value::String(format!("unknown: {name}"))
}

/// `summary.json`: the provenance and the typed results of one command (only the parts
/// the command produced).
#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    /// Where the result came from.
    pub provenance: Provenance,
    /// Road statistics (`road`, `run`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub road: Option<crate::RoadStats>,
    /// Simulation statistics, lift-off and contact (`simulate`, `run`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub simulation: Option<crate::SimReport>,
    /// PSD comparison (`psd`, `run`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub psd: Option<crate::PsdSummary>,
    /// Fatigue settings and the weakest locations (`fatigue`, `run`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fatigue: Option<crate::FatigueSummary>,
    /// The study (`study`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub study: Option<crate::StudyResult>,
}

impl Summary {
    /// A summary with the provenance only.
    pub fn new(provenance: Provenance) -> Summary {
        Summary {
            provenance,
            road: None,
            simulation: None,
            psd: None,
            fatigue: None,
            study: None,
        }
    }

    /// Pretty JSON text with a final newline (non-finite numbers become `null`).
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self)
            .map_or_else(|e| format!("{{\"error\": \"{e}\"}}\n"), |s| s + "\n")
    }
}
