//! Damage and life at frame locations, computed on the fly from the load chunks: stress by
//! unit-load superposition, streaming rainflow, mean-stress correction, S-N curve, Miner
//! damage, life in km. No time history is stored, except by the screened assessment of the
//! weakest location ([`LifeAccumulator::for_weakest`]), which holds at most
//! [`MAX_HELD_LOAD_VALUES`] load values and counts every location, streaming, beyond that.

use serde::Serialize;

use crate::error::{Error, Result};
use crate::loads::static_value;
use crate::scenario::{FatigueParams, Scenario, mean_stress_name, miner_name, residue_name};
use crate::sink::{Chunk, RecordSink, Schema};
use crate::stress::LocationTable;
use fatigue::{
    DamageAccumulator, LocationDamage, MeanStressCorrection, Method, MultiDamage, RainflowOptions,
    Superposition,
};
use vehicle::StaticLoads;

/// Life at one location.
#[derive(Debug, Clone, Serialize)]
pub struct LocationLife {
    /// Location name.
    pub location: String,
    /// Region.
    pub region: String,
    /// x rearwards from the CG [m].
    pub x_m: f64,
    /// y left [m].
    pub y_m: f64,
    /// z up [m].
    pub z_m: f64,
    /// Miner damage over the simulated distance [-].
    pub damage: f64,
    /// Damage per km [1/km].
    pub damage_per_km: f64,
    /// Life [km] (infinite where there is no damage; `null` in JSON).
    pub life_km: f64,
    /// Share of the damage from the rainflow residue [-].
    pub residue_share: f64,
    /// Rainflow cycles counted (sum of counts) [-].
    pub cycles: f64,
    /// Lowest total stress [Pa].
    #[serde(rename = "min_stress_Pa")]
    pub min_stress_pa: f64,
    /// Highest total stress [Pa].
    #[serde(rename = "max_stress_Pa")]
    pub max_stress_pa: f64,
    /// Static stress (from the static loads) [Pa].
    #[serde(rename = "static_stress_Pa")]
    pub static_stress_pa: f64,
    /// S-N detail class of the location (empty: the `[fatigue.sn]` curve).
    pub detail: String,
}

/// The fatigue settings in words and numbers (for `summary.json` and reports).
#[derive(Debug, Clone, Serialize)]
pub struct FatigueSettings {
    /// The S-N curve in words.
    pub sn_curve: String,
    /// Stress range at the reference life [Pa].
    #[serde(rename = "sn_reference_range_Pa")]
    pub sn_reference_range_pa: f64,
    /// Reference life [cycles].
    pub sn_reference_cycles: f64,
    /// Slope m1 above the knee [-].
    pub sn_slope: f64,
    /// Knee life [cycles].
    pub sn_knee_cycles: f64,
    /// Slope m2 after the knee (`two-slope`) [-].
    pub sn_slope_after_knee: f64,
    /// Cut-off life, 0 = none [cycles].
    pub sn_cutoff_cycles: f64,
    /// Rule below the knee (`two-slope`, `original`, `elementary`, `haibach`).
    pub miner: String,
    /// Mean-stress correction in words, with its parameter.
    pub mean_stress: String,
    /// Residue rule (`half`, `repeated`, `discard`) in words.
    pub residue: String,
    /// Rainflow hysteresis gate [Pa].
    #[serde(rename = "hysteresis_Pa")]
    pub hysteresis_pa: f64,
    /// Where the stress coefficients come from (`frame`, `rails`, `table`).
    pub structure: String,
    /// How normal and shear stress are combined (tables with shear columns).
    pub combination: String,
    /// The S-N detail classes used by the locations (name: categories and source); the
    /// locations without a detail use `sn_curve`.
    pub details: Vec<String>,
}

impl FatigueSettings {
    /// The settings of `p`.
    pub fn of(p: &FatigueParams) -> FatigueSettings {
        let mean_stress = match p.mean_stress {
            MeanStressCorrection::Goodman { ultimate_strength }
            | MeanStressCorrection::Gerber { ultimate_strength } => format!(
                "{} (ultimate strength {} MPa)",
                mean_stress_name(&p.mean_stress),
                ultimate_strength / 1e6
            ),
            MeanStressCorrection::Soderberg { yield_strength } => {
                format!("soderberg (yield strength {} MPa)", yield_strength / 1e6)
            }
            MeanStressCorrection::Fkm { sensitivity } => {
                format!("fkm (mean-stress sensitivity M = {sensitivity})")
            }
            _ => mean_stress_name(&p.mean_stress).to_string(),
        };
        let residue = match p.residue {
            fatigue::ResidueRule::HalfCycles => {
                "half: residue ranges count as half cycles (ASTM E1049-85)"
            }
            fatigue::ResidueRule::Repeated => {
                "repeated: the residue is repeated once and closed into full cycles (ISO 12110-2)"
            }
            fatigue::ResidueRule::Discard => "discard: the residue is not counted",
        };
        debug_assert!(residue.starts_with(residue_name(p.residue)));
        FatigueSettings {
            sn_curve: p.sn.describe(),
            sn_reference_range_pa: p.sn.reference_range,
            sn_reference_cycles: p.sn.reference_cycles,
            sn_slope: p.sn.slope,
            sn_knee_cycles: p.sn.knee_cycles,
            sn_slope_after_knee: p.sn.slope_after_knee,
            sn_cutoff_cycles: p.sn.cutoff_cycles,
            miner: miner_name(&p.sn.below_knee).to_string(),
            mean_stress,
            residue: residue.to_string(),
            hysteresis_pa: p.hysteresis,
            structure: p.structure.name().to_string(),
            combination: p.combination.name().to_string(),
            details: Vec::new(),
        }
    }

    /// The settings of `p` with the detail classes the locations of `table` use.
    pub fn of_table(p: &FatigueParams, table: &LocationTable) -> FatigueSettings {
        let mut s = FatigueSettings::of(p);
        let mut used: Vec<&str> = table
            .locations
            .iter()
            .map(|l| l.detail.as_str())
            .filter(|d| !d.is_empty())
            .collect();
        used.sort_unstable();
        used.dedup();
        s.details = used
            .into_iter()
            .map(|name| match p.details.classes.get(name) {
                Some(c) => format!(
                    "{name}: direct {} MPa, shear {} MPa at 2e6 cycles, slopes 3/5 (knee 5e6), cut-off {}; {}",
                    c.direct_mpa,
                    c.shear_mpa,
                    match c.cutoff {
                        fatigue::detail::CutOff::None => "none",
                        fatigue::detail::CutOff::Code => "at 1e8 cycles",
                    },
                    c.source
                ),
                None => format!("{name}: unknown"),
            })
            .collect();
        s
    }
}

/// Damage at every location of a table, as a [`RecordSink`] of load chunks: stress
/// `sigma = sum_j c_j (static_j + F_j)` per sample, rainflow and damage per location,
/// streaming (bounded memory), by the multi-location kernel [`fatigue::MultiDamage`].
pub struct LifeAccumulator {
    table: LocationTable,
    /// Static value of each table channel [N].
    offsets: Vec<f64>,
    /// The kernel until [`RecordSink::finish`].
    kernel: Option<MultiDamage>,
    /// The critical-plane assessment instead of the kernel, until [`RecordSink::finish`].
    critical: Option<CriticalPlanes>,
    /// The held loads of a screened assessment ([`LifeAccumulator::for_weakest`]), until
    /// [`RecordSink::finish`].
    screen: Option<Screen>,
    /// Per location, after [`RecordSink::finish`].
    results: Vec<LocationDamage>,
    /// After a screened assessment: which locations were counted.
    counted: Option<Vec<bool>>,
    /// Column of each table channel in the history's schema.
    index: Vec<usize>,
    samples: u64,
}

/// The superposition, accumulators and held loads of a screened assessment.
struct Screen {
    sup: Superposition,
    accumulators: Vec<DamageAccumulator>,
    options: RainflowOptions,
    /// One column per table channel.
    held: Vec<Vec<f64>>,
    /// Most values held ([`MAX_HELD_LOAD_VALUES`]).
    limit: usize,
}

impl Screen {
    /// The streaming kernel over every location, with the held loads pushed into it.
    fn into_kernel(self) -> Result<MultiDamage> {
        let kernel_err = |e| Error::internal_from("fatigue kernel", e);
        let mut kernel =
            MultiDamage::new(self.sup, self.accumulators, self.options).map_err(kernel_err)?;
        kernel.set_parallel(true);
        let cols: Vec<&[f64]> = self.held.iter().map(|c| &c[..]).collect();
        kernel.push_held(&cols).map_err(kernel_err)?;
        Ok(kernel)
    }
}

/// Most load values ([`LifeAccumulator::for_weakest`] holds `samples × channels` of them)
/// for which the screened assessment is used: 64 MB.
pub const MAX_HELD_LOAD_VALUES: usize = 1 << 23;

impl LifeAccumulator {
    /// An accumulator for `table` with the fatigue settings of `scn`; `static_loads` gives
    /// the static part of each channel.
    pub fn new(
        table: LocationTable,
        scn: &Scenario,
        static_loads: &StaticLoads,
    ) -> Result<LifeAccumulator> {
        Self::build(table, scn, static_loads, None)
    }

    /// An accumulator that needs only the weakest location: with `samples` load samples to
    /// come and a table of many locations, it holds the loads (at most
    /// [`MAX_HELD_LOAD_VALUES`]) and counts only the locations that an exact damage bound
    /// cannot exclude ([`fatigue::screen`]); [`LifeAccumulator::lives`] then lists those
    /// locations, whose results are bit for bit those of [`LifeAccumulator::new`], and
    /// every location left out has a longer life than the shortest listed. Otherwise (a
    /// short table, too many samples, a mean-stress correction, the critical-plane
    /// assessment) the same as [`LifeAccumulator::new`]. While the loads are held, a
    /// non-finite load is reported by [`RecordSink::finish`] rather than by the chunk that
    /// carries it (the same error).
    pub fn for_weakest(
        table: LocationTable,
        scn: &Scenario,
        static_loads: &StaticLoads,
        samples: usize,
    ) -> Result<LifeAccumulator> {
        let fits = table.locations.len() > 4 * fatigue::screen::FIRST_COUNT
            && samples.saturating_mul(table.channels.len()) <= MAX_HELD_LOAD_VALUES;
        Self::build(table, scn, static_loads, fits.then_some(samples))
    }

    fn build(
        table: LocationTable,
        scn: &Scenario,
        static_loads: &StaticLoads,
        screen_samples: Option<usize>,
    ) -> Result<LifeAccumulator> {
        let fat = &scn.fatigue;
        let curve = fat.sn.curve().map_err(|e| scn.fatigue_error(e))?;
        let opts = RainflowOptions {
            method: Method::ThreePoint,
            residue: fat.residue,
            hysteresis: fat.hysteresis,
        };
        opts.validate().map_err(|e| match e {
            fatigue::RainflowError::Param(p) => scn.fatigue_error(p),
            other => Error::internal_from("rainflow options", other),
        })?;
        let default_curve = curve;
        let damage = DamageAccumulator::new(default_curve, fat.mean_stress)
            .map_err(|e| scn.fatigue_error(e))?;
        // One S-N curve per location when the table names detail classes: the combined
        // scalar is assessed on the class's direct-stress curve (EN 1993-1-9 Δσ_C).
        let curves: Vec<fatigue::SnCurve> = if table.has_details() {
            let mut by_name: std::collections::BTreeMap<&str, fatigue::SnCurve> =
                std::collections::BTreeMap::new();
            let mut v = Vec::with_capacity(table.locations.len());
            for l in &table.locations {
                if l.detail.is_empty() {
                    v.push(default_curve);
                    continue;
                }
                if let Some(c) = by_name.get(l.detail.as_str()) {
                    v.push(*c);
                    continue;
                }
                let class = fat.details.get(&l.detail).map_err(|e| {
                    Error::input(
                        &table.source,
                        format!(
                            "location `{}`: S-N detail \"{}\": expected {}",
                            l.name, l.detail, e.expected
                        ),
                    )
                })?;
                let c = class.direct_curve().map_err(|e| {
                    scn.fatigue_error(e.with_prefix(&format!("details.{}", l.detail)))
                })?;
                by_name.insert(l.detail.as_str(), c);
                v.push(c);
            }
            v
        } else {
            Vec::new()
        };
        let offsets: Vec<f64> = table
            .channels
            .iter()
            .map(|c| static_value(&format!("{c}_N"), static_loads))
            .collect();
        let critical_plane = table.has_shear() && fat.combination.scalar().is_none();
        if critical_plane {
            let critical =
                CriticalPlanes::new(&table, &offsets, &curves, default_curve, fat, opts, scn)?;
            return Ok(LifeAccumulator {
                table,
                offsets,
                kernel: None,
                critical: Some(critical),
                screen: None,
                results: Vec::new(),
                counted: None,
                index: Vec::new(),
                samples: 0,
            });
        }
        let coefficients = table
            .locations
            .iter()
            .flat_map(|l| l.coeff.iter().copied())
            .collect();
        let mut sup = Superposition::new(table.channels.len(), coefficients, offsets.clone())
            .map_err(|e| Error::internal_from("location table", e))?;
        if table.has_shear() {
            let shear = table
                .locations
                .iter()
                .flat_map(|l| l.shear.iter().copied())
                .collect();
            let c = fat
                .combination
                .scalar()
                .unwrap_or(fatigue::multiaxial::Combination::Normal);
            sup = sup
                .with_shear(shear, vec![c; table.locations.len()])
                .map_err(|e| Error::internal_from("location table", e))?;
        }
        let accumulators = if curves.is_empty() {
            vec![damage]
        } else {
            curves
                .iter()
                .map(|c| DamageAccumulator::new(*c, fat.mean_stress))
                .collect::<std::result::Result<Vec<_>, _>>()
                .map_err(|e| scn.fatigue_error(e))?
        };
        if let Some(samples) = screen_samples
            && accumulators.iter().all(fatigue::screen::bound_applies)
        {
            let held = (0..table.channels.len())
                .map(|_| Vec::with_capacity(samples))
                .collect();
            return Ok(LifeAccumulator {
                table,
                offsets,
                kernel: None,
                critical: None,
                screen: Some(Screen {
                    sup,
                    accumulators,
                    options: opts,
                    held,
                    limit: MAX_HELD_LOAD_VALUES,
                }),
                results: Vec::new(),
                counted: None,
                index: Vec::new(),
                samples: 0,
            });
        }
        let mut kernel = MultiDamage::new(sup, accumulators, opts)
            .map_err(|e| Error::internal_from("fatigue kernel", e))?;
        kernel.set_parallel(true);
        Ok(LifeAccumulator {
            table,
            offsets,
            kernel: Some(kernel),
            critical: None,
            screen: None,
            results: Vec::new(),
            counted: None,
            index: Vec::new(),
            samples: 0,
        })
    }

    /// Test hook: hold at most `values` load values before counting every location
    /// (streaming), instead of [`MAX_HELD_LOAD_VALUES`]; `false` when not screening.
    #[doc(hidden)]
    pub fn set_held_limit(&mut self, values: usize) -> bool {
        match self.screen.as_mut() {
            Some(s) => {
                s.limit = values;
                true
            }
            None => false,
        }
    }

    /// After [`RecordSink::finish`]: how many locations were counted (all of them unless
    /// screened).
    pub fn counted(&self) -> usize {
        self.counted
            .as_ref()
            .map_or(self.table.locations.len(), |c| {
                c.iter().filter(|&&c| c).count()
            })
    }

    /// The table.
    pub fn table(&self) -> &LocationTable {
        &self.table
    }

    /// The lives after [`RecordSink::finish`]; `distance_m` is the distance the loads were
    /// accumulated over [m]. After a screened assessment ([`LifeAccumulator::for_weakest`])
    /// only the counted locations, in table order.
    pub fn lives(&self, distance_m: f64) -> Vec<LocationLife> {
        let km = distance_m / 1e3;
        self.table
            .locations
            .iter()
            .enumerate()
            .filter(|(i, _)| self.counted.as_ref().is_none_or(|c| c[*i]))
            .map(|(i, loc)| {
                let st = self.results.get(i).copied().unwrap_or_default();
                let r = st.damage;
                let static_stress: f64 = loc
                    .coeff
                    .iter()
                    .zip(&self.offsets)
                    .map(|(c, f)| c * f)
                    .sum();
                LocationLife {
                    location: loc.name.clone(),
                    region: loc.region.clone(),
                    x_m: loc.x,
                    y_m: loc.y,
                    z_m: loc.z,
                    damage: r.damage,
                    damage_per_km: if km > 0.0 { r.damage / km } else { 0.0 },
                    life_km: if r.damage > 0.0 {
                        km / r.damage
                    } else {
                        f64::INFINITY
                    },
                    residue_share: r.residue_share,
                    cycles: r.cycles,
                    min_stress_pa: if self.samples > 0 { st.min } else { 0.0 },
                    max_stress_pa: if self.samples > 0 { st.max } else { 0.0 },
                    static_stress_pa: static_stress,
                    detail: loc.detail.clone(),
                }
            })
            .collect()
    }
}

impl RecordSink for LifeAccumulator {
    fn begin(&mut self, schema: &Schema) -> Result<()> {
        let names = schema.names();
        self.index = self
            .table
            .match_channels(&names, &format!("the {}", schema.name))?;
        Ok(())
    }

    fn chunk(&mut self, chunk: &Chunk<'_>) -> Result<()> {
        self.samples += chunk.len() as u64;
        let cols: Vec<&[f64]> = self.index.iter().map(|&i| chunk.column(i)).collect();
        if let Some(s) = self.screen.as_mut() {
            let held = s.held.first().map_or(0, Vec::len) + chunk.len();
            if held.saturating_mul(s.held.len()) <= s.limit {
                for (h, c) in s.held.iter_mut().zip(&cols) {
                    h.extend_from_slice(c);
                }
                return Ok(());
            }
            // More samples than there is room for: count every location from here on,
            // streaming, starting with the held ones (the same results: the kernel does not
            // depend on the chunking).
            if let Some(s) = self.screen.take() {
                self.kernel = Some(s.into_kernel()?);
            }
        }
        if let Some(k) = self.kernel.as_mut() {
            k.push_chunk(&cols)
                .map_err(|e| Error::internal_from("fatigue kernel", e))?;
        }
        if let Some(c) = self.critical.as_mut() {
            c.push(&cols)?;
        }
        Ok(())
    }

    fn finish(&mut self) -> Result<()> {
        if let Some(k) = self.kernel.take() {
            self.results = k.finish();
        }
        if let Some(c) = self.critical.take() {
            self.results = c.finish();
        }
        if let Some(s) = self.screen.take() {
            let cols: Vec<&[f64]> = s.held.iter().map(|c| &c[..]).collect();
            let screened =
                fatigue::screen::most_damaged(&s.sup, &s.accumulators, s.options, &cols, true)
                    .map_err(|e| Error::internal_from("fatigue kernel", e))?;
            self.counted = Some(screened.results.iter().map(Option::is_some).collect());
            self.results = screened
                .results
                .into_iter()
                .map(Option::unwrap_or_default)
                .collect();
        }
        Ok(())
    }
}

/// Planes of the critical-plane search [deg].
pub const CRITICAL_PLANE_STEP_DEG: f64 = 10.0;

/// Most location-planes of a critical-plane assessment (each keeps its own rainflow counter,
/// about 28 kB): 1 GB.
pub const MAX_CRITICAL_PLANE_COUNTERS: usize = 36_000;

/// The critical-plane assessment of beam recovery points: per location the normal and shear
/// stress by superposition (the kernel's order of operations), the normal stress on planes
/// every [`CRITICAL_PLANE_STEP_DEG`] counted and damaged plane by plane
/// ([`fatigue::multiaxial::CriticalPlaneDamage`]), the worst plane kept.
struct CriticalPlanes {
    channels: usize,
    normal: Vec<f64>,
    shear: Vec<f64>,
    offsets: Vec<f64>,
    stations: Vec<CriticalStation>,
}

struct CriticalStation {
    planes: fatigue::multiaxial::CriticalPlaneDamage,
    buf: Vec<fatigue::multiaxial::PlaneStress>,
    min: f64,
    max: f64,
}

impl CriticalPlanes {
    fn new(
        table: &LocationTable,
        offsets: &[f64],
        curves: &[fatigue::SnCurve],
        default_curve: fatigue::SnCurve,
        fat: &FatigueParams,
        opts: RainflowOptions,
        scn: &Scenario,
    ) -> Result<CriticalPlanes> {
        let planes = (180.0 / CRITICAL_PLANE_STEP_DEG).round() as usize;
        let m = table.locations.len();
        if m * planes > MAX_CRITICAL_PLANE_COUNTERS {
            return Err(scn.config_error(
                "fatigue.combination",
                format!(
                    "\"critical-plane\" keeps a rainflow counter per plane and location: {m} locations x {planes} planes is over the limit of {MAX_CRITICAL_PLANE_COUNTERS} (about 1 GB); use \"abs-max-principal\" or a table with at most {} locations",
                    MAX_CRITICAL_PLANE_COUNTERS / planes
                ),
            ));
        }
        let mut stations = Vec::with_capacity(m);
        for k in 0..m {
            let curve = curves.get(k).copied().unwrap_or(default_curve);
            let planes = fatigue::multiaxial::CriticalPlaneDamage::new(
                CRITICAL_PLANE_STEP_DEG,
                opts,
                curve,
                fat.mean_stress,
            )
            .map_err(|e| Error::internal_from("critical plane", e))?;
            stations.push(CriticalStation {
                planes,
                buf: Vec::new(),
                min: f64::INFINITY,
                max: f64::NEG_INFINITY,
            });
        }
        Ok(CriticalPlanes {
            channels: table.channels.len(),
            normal: table
                .locations
                .iter()
                .flat_map(|l| l.coeff.iter().copied())
                .collect(),
            shear: table
                .locations
                .iter()
                .flat_map(|l| l.shear.iter().copied())
                .collect(),
            offsets: offsets.to_vec(),
            stations,
        })
    }

    // index loops over samples and channels read like the superposition they implement
    #[allow(clippy::needless_range_loop)]
    fn push(&mut self, cols: &[&[f64]]) -> Result<()> {
        use rayon::prelude::*;
        let n = cols.first().map_or(0, |c| c.len());
        let nc = self.channels;
        let (normal, shear, offsets) = (&self.normal, &self.shear, &self.offsets);
        self.stations
            .par_iter_mut()
            .enumerate()
            .try_for_each(|(k, st)| {
                let c = &normal[k * nc..(k + 1) * nc];
                let d = &shear[k * nc..(k + 1) * nc];
                st.buf.clear();
                for i in 0..n {
                    let (mut sig, mut tau) = (0.0, 0.0);
                    for j in 0..nc {
                        let f = cols[j][i] + offsets[j];
                        sig += c[j] * f;
                        tau += d[j] * f;
                    }
                    st.min = st.min.min(sig);
                    st.max = st.max.max(sig);
                    st.buf
                        .push(fatigue::multiaxial::PlaneStress::beam(sig, tau));
                }
                st.planes
                    .push(&st.buf)
                    .map_err(|e| Error::internal_from(format!("critical plane, location {k}"), e))
            })
    }

    fn finish(self) -> Vec<LocationDamage> {
        self.stations
            .into_iter()
            .map(|st| LocationDamage {
                damage: st.planes.finish().worst,
                min: st.min,
                max: st.max,
            })
            .collect()
    }
}

/// Damage and life at every location: the result of the fatigue stage.
#[derive(Debug, Clone, Serialize)]
pub struct DamageResult {
    /// Per location, in table order.
    pub lives: Vec<LocationLife>,
    /// Distance the damage was accumulated over [m].
    pub distance_m: f64,
    /// Where the location table came from.
    pub table: String,
    /// The fatigue settings.
    pub settings: FatigueSettings,
}

impl DamageResult {
    /// Locations ranked from the shortest life (largest damage; ties by name).
    pub fn ranked(&self) -> Vec<&LocationLife> {
        ranked(&self.lives)
    }

    /// The weakest location (largest damage), `None` for an empty table.
    pub fn weakest(&self) -> Option<&LocationLife> {
        self.ranked().first().copied()
    }

    /// `damage.csv`: one row per location, header on line 1, table order.
    pub fn to_csv(&self) -> String {
        let mut s = String::from(
            "location,region,x_m,y_m,z_m,damage,damage_per_km,life_km,residue_share,cycles,static_stress_Pa,min_stress_Pa,max_stress_Pa,detail\n",
        );
        for l in &self.lives {
            s.push_str(&format!(
                "{},{},{},{},{},{:e},{:e},{:e},{},{},{:e},{:e},{:e},{}\n",
                csv_text(&l.location),
                csv_text(&l.region),
                l.x_m,
                l.y_m,
                l.z_m,
                l.damage,
                l.damage_per_km,
                l.life_km,
                l.residue_share,
                l.cycles,
                l.static_stress_pa,
                l.min_stress_pa,
                l.max_stress_pa,
                csv_text(&l.detail)
            ));
        }
        s
    }

    /// `damage.parquet`: the columns of `damage.csv` ([`DamageResult::to_csv`], same names
    /// and order, same values; location, region and detail as UTF-8 text, the numbers
    /// DOUBLE with `inf` kept for a location without damage), provenance of `scn` and the
    /// columns' units in the footer.
    pub fn to_parquet(&self, scn: &Scenario) -> Result<Vec<u8>> {
        use haulsim_io::{ColumnValues as V, TypedColumn as C};
        let l = &self.lives;
        let text =
            |f: fn(&LocationLife) -> &str| V::Utf8(l.iter().map(|x| f(x).to_string()).collect());
        let num = |f: fn(&LocationLife) -> f64| V::Double(l.iter().map(f).collect());
        // name, unit, description, values: one entry per column of `damage.csv`.
        let table = [
            ("location", "", "location name", text(|x| &x.location)),
            ("region", "", "frame region", text(|x| &x.region)),
            ("x_m", "m", "x rearwards from the CG", num(|x| x.x_m)),
            ("y_m", "m", "y left", num(|x| x.y_m)),
            ("z_m", "m", "z up", num(|x| x.z_m)),
            (
                "damage",
                "-",
                "Miner damage over the simulated distance",
                num(|x| x.damage),
            ),
            (
                "damage_per_km",
                "1/km",
                "damage per km",
                num(|x| x.damage_per_km),
            ),
            ("life_km", "km", "life (inf: no damage)", num(|x| x.life_km)),
            (
                "residue_share",
                "-",
                "share of the damage from the rainflow residue",
                num(|x| x.residue_share),
            ),
            ("cycles", "-", "rainflow cycles counted", num(|x| x.cycles)),
            (
                "static_stress_Pa",
                "Pa",
                "static stress",
                num(|x| x.static_stress_pa),
            ),
            (
                "min_stress_Pa",
                "Pa",
                "lowest total stress",
                num(|x| x.min_stress_pa),
            ),
            (
                "max_stress_Pa",
                "Pa",
                "highest total stress",
                num(|x| x.max_stress_pa),
            ),
            (
                "detail",
                "",
                "S-N detail class (empty: the [fatigue.sn] curve)",
                text(|x| &x.detail),
            ),
        ];
        let described: serde_json::Map<String, serde_json::Value> = table
            .iter()
            .map(|(n, u, d, _)| {
                (
                    n.to_string(),
                    serde_json::json!({"unit": u, "description": d}),
                )
            })
            .collect();
        let columns: Vec<C> = table.into_iter().map(|(n, _, _, v)| C::new(n, v)).collect();
        let mut meta = crate::table_sink::file_metadata(scn, "damage");
        meta.set(
            crate::table_sink::COLUMNS_KEY,
            serde_json::Value::Object(described).to_string(),
        );
        meta.set("haulsim.distance_m", self.distance_m.to_string());
        let mut bytes = Vec::new();
        haulsim_io::write_columns(
            &mut bytes,
            std::path::Path::new("damage.parquet"),
            &columns,
            &meta,
            &haulsim_io::ParquetOptions::default(),
        )
        .map_err(crate::table_sink::io_error)?;
        Ok(bytes)
    }

    /// The regions ranked from the shortest life: per region its weakest location.
    pub fn regions(&self) -> Vec<RegionLife> {
        let mut out: Vec<RegionLife> = Vec::new();
        for l in self.ranked() {
            match out.iter_mut().find(|r| r.region == l.region) {
                Some(r) => r.locations += 1,
                None => out.push(RegionLife {
                    region: l.region.clone(),
                    location: l.location.clone(),
                    damage: l.damage,
                    life_km: l.life_km,
                    locations: 1,
                }),
            }
        }
        out
    }

    /// `regions.csv`: the regions ranked from the shortest life (one row per region: its
    /// weakest location, damage and life, the number of locations in it).
    pub fn regions_csv(&self) -> String {
        let mut s = String::from("rank,region,weakest_location,damage,life_km,locations\n");
        for (i, r) in self.regions().iter().enumerate() {
            s.push_str(&format!(
                "{},{},{},{:e},{:e},{}\n",
                i + 1,
                csv_text(&r.region),
                csv_text(&r.location),
                r.damage,
                r.life_km,
                r.locations
            ));
        }
        s
    }

    /// The summary for `summary.json`: settings and the ten weakest locations.
    pub fn summary(&self) -> FatigueSummary {
        FatigueSummary {
            distance_km: self.distance_m / 1e3,
            locations: self.lives.len(),
            table: self.table.clone(),
            settings: self.settings.clone(),
            worst: self
                .ranked()
                .into_iter()
                .take(10)
                .map(|l| WorstLocation {
                    location: l.location.clone(),
                    region: l.region.clone(),
                    damage: l.damage,
                    life_km: l.life_km.is_finite().then_some(l.life_km),
                    residue_share: l.residue_share,
                })
                .collect(),
        }
    }
}

/// One region of [`DamageResult::regions`].
#[derive(Debug, Clone, Serialize)]
pub struct RegionLife {
    /// Region name.
    pub region: String,
    /// Its weakest location.
    pub location: String,
    /// Damage there over the distance [-].
    pub damage: f64,
    /// Life there [km] (infinite without damage).
    pub life_km: f64,
    /// Number of locations in the region [-].
    pub locations: usize,
}

/// Quotes a CSV text field when it needs it.
pub(crate) fn csv_text(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One of the weakest locations in `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct WorstLocation {
    /// Location name.
    pub location: String,
    /// Region.
    pub region: String,
    /// Damage over the distance [-].
    pub damage: f64,
    /// Life [km]; `null` without damage.
    pub life_km: Option<f64>,
    /// Residue share of the damage [-].
    pub residue_share: f64,
}

/// `summary.json`'s `fatigue`.
#[derive(Debug, Clone, Serialize)]
pub struct FatigueSummary {
    /// Distance [km].
    pub distance_km: f64,
    /// Number of locations.
    pub locations: usize,
    /// Location table source.
    pub table: String,
    /// Settings in words and numbers.
    pub settings: FatigueSettings,
    /// The ten weakest locations, weakest first.
    pub worst: Vec<WorstLocation>,
}

/// Locations ranked from the shortest life.
pub fn ranked(lives: &[LocationLife]) -> Vec<&LocationLife> {
    let mut v: Vec<&LocationLife> = lives.iter().collect();
    v.sort_by(|a, b| {
        b.damage
            .total_cmp(&a.damage)
            .then_with(|| a.location.cmp(&b.location))
    });
    v
}

impl std::fmt::Display for DamageResult {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(
            f,
            "fatigue over {:.3} km at {} locations ({}):",
            self.distance_m / 1e3,
            self.lives.len(),
            self.table
        )?;
        writeln!(
            f,
            "{:>3} {:<36} {:<32} {:>11} {:>12} {:>9} {:>9}",
            "#", "location", "region", "damage", "life [km]", "residue", "range MPa"
        )?;
        for (i, l) in self.ranked().iter().take(10).enumerate() {
            writeln!(
                f,
                "{:>3} {:<36} {:<32} {:>11.3e} {:>12.4e} {:>8.1}% {:>9.1}",
                i + 1,
                l.location,
                l.region,
                l.damage,
                l.life_km,
                100.0 * l.residue_share,
                (l.max_stress_pa - l.min_stress_pa) / 1e6
            )?;
        }
        let regions = self.regions();
        if regions.len() > 1 {
            writeln!(f, "regions, weakest first:")?;
            for (i, r) in regions.iter().take(12).enumerate() {
                writeln!(
                    f,
                    "{:>3} {:<36} {:>12.4e} km at {} ({} locations)",
                    i + 1,
                    r.region,
                    r.life_km,
                    r.location,
                    r.locations
                )?;
            }
        }
        if let Some(w) = self.weakest() {
            write!(
                f,
                "weakest: {} ({}), life {:.4e} km, damage {:.3e} per km",
                w.location, w.region, w.life_km, w.damage_per_km
            )?;
        }
        Ok(())
    }
}

/// The location table the scenario asks for: `override_path` when given, else by
/// `[fatigue] structure` (the frame FE model, the side-rail estimate or the table file).
pub fn scenario_table(
    scn: &Scenario,
    override_path: Option<&std::path::Path>,
) -> Result<LocationTable> {
    if let Some(p) = override_path {
        return LocationTable::from_csv(p);
    }
    match scn.fatigue.structure {
        crate::scenario::StructureKind::Table => match scn.fatigue.locations.as_deref() {
            Some(p) => LocationTable::from_csv(p),
            None => Err(scn.config_error(
                "fatigue.locations",
                "structure = \"table\" needs the location table file",
            )),
        },
        crate::scenario::StructureKind::Rails => Ok(crate::stress::builtin_table(
            scn.vehicle.cg_to_front_axle,
            scn.vehicle.cg_to_balance_shaft,
        )),
        crate::scenario::StructureKind::Frame => {
            let src = crate::frame_stage::FrameSource::of(scn.frame.file.as_deref())?;
            Ok(crate::frame_stage::FrameAnalysis::new(src, scn.frame.torsion)?.location_table())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sink::Column;

    #[test]
    fn val_default_sn_curve_is_en1993_category_90() {
        // EN 1993-1-9 Fig. 7.1: dS_D = (2/5)^(1/3) dS_C at 5e6, dS_L = (5/100)^(1/5) dS_D at 1e8.
        let mut p = FatigueParams::default();
        p.sn.cutoff_cycles = 1e8;
        let c = p.sn.curve().unwrap();
        let d = 90e6 * (2.0_f64 / 5.0).powf(1.0 / 3.0);
        assert!((c.knee_stress - d).abs() < 1e-6 * d, "{}", c.knee_stress);
        let l = d * (0.05_f64).powf(0.2);
        assert!((c.cutoff.unwrap() - l).abs() < 1e-6 * l);
        // Hand values: N(90 MPa) = 2e6; N(50 MPa) = 5e6 (66.3/50)^5; below 36.4 MPa no damage.
        assert!((c.cycles_to_failure(90e6) / 2e6 - 1.0).abs() < 1e-12);
        let n50 = 5e6 * (d / 50e6).powi(5);
        assert!((c.cycles_to_failure(50e6) / n50 - 1.0).abs() < 1e-12);
        assert!(c.cycles_to_failure(30e6).is_infinite());
    }

    #[test]
    fn val_constant_amplitude_damage_by_hand() {
        // A stress history alternating between 0 and 100 MPa on one channel with coefficient
        // 1 Pa/N: 1000 full cycles of 100 MPa range -> D = 1000 / (2e6 (90/100)^3).
        let table = LocationTable::parse(
            "location,region,x_m,y_m,z_m,FCH_Pa_per_N\np,r,0,0,0,1\n",
            std::path::Path::new("t.csv"),
        )
        .unwrap();
        let scn = Scenario::from_toml("[fatigue]\nhysteresis = 0.0\n", "t").unwrap();
        let statics = StaticLoads {
            fs: [0.0; 8],
            tire: [0.0; 6],
        };
        let mut acc = LifeAccumulator::new(table, &scn, &statics).unwrap();
        let schema = Schema::new(
            "loads",
            vec![Column::new("t_s", "s", ""), Column::new("FCH_N", "N", "")],
        );
        acc.begin(&schema).unwrap();
        let f: Vec<f64> = (0..2001)
            .map(|i| if i % 2 == 0 { 0.0 } else { 100e6 })
            .collect();
        let t = vec![0.0; f.len()];
        // In two chunks of odd sizes: the result does not depend on the chunking.
        acc.chunk(&Chunk::new(0, vec![&t[..777], &f[..777]]))
            .unwrap();
        acc.chunk(&Chunk::new(777, vec![&t[777..], &f[777..]]))
            .unwrap();
        acc.finish().unwrap();
        let lives = acc.lives(1000.0);
        let want = 1000.0 / (2e6 * (0.9_f64).powi(3));
        assert!(
            (lives[0].damage / want - 1.0).abs() < 1e-12,
            "{} vs {want}",
            lives[0].damage
        );
        assert!((lives[0].life_km - 1.0 / want).abs() < 1e-6 / want);
    }
}
