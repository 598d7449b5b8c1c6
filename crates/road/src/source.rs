//! What the wheels drive on: the synthesized random road, or a measured profile with
//! optional bosses and random roughness on top.
//!
//! ```
//! use std::sync::Arc;
//! use road::{AxleLayout, BossParams, MeasuredProfile, ProfileRoad, RoadParams, RoadSource,
//!            WheelInputStream};
//! let x: Vec<f64> = (0..=400).map(|i| 0.05 * i as f64).collect();
//! let left: Vec<f64> = x.iter().map(|&x| 0.01 * (0.5 * x).sin()).collect();
//! let right = left.clone();
//! let profile = Arc::new(MeasuredProfile::new(x, left, right)?);
//! let params = RoadParams { bosses: BossParams::none(), ..RoadParams::default() };
//! let source = RoadSource::Profile(ProfileRoad::new(profile, params, true));
//! let mut wheels = WheelInputStream::from_source(&source, 2.78, 200.0, AxleLayout::default())?;
//! assert!(wheels.next_chunk(100).is_some());
//! # Ok::<(), road::RoadError>(())
//! ```

use std::sync::Arc;

use crate::Track;
use crate::boss::{BossLayout, BossParams};
use crate::error::{RoadError, non_negative};
use crate::profile::MeasuredProfile;
use crate::road::{GridRow, Road, RoadParams, rows_over};
use crate::tiles::Tiling;

/// A measured profile with what is added on top of it.
///
/// The total road under a wheel is `profile + random + bosses` (in that order of addition),
/// all in the profile's road coordinate `s = x_m - x_m[0]`: the bosses are laid out from
/// s = 0 as on a synthesized road of the profile's length, the random roughness is the
/// synthesized road of `params` with `length` replaced by the profile's length.
#[derive(Debug, Clone, PartialEq)]
pub struct ProfileRoad {
    /// The profile (shared; cheap to clone).
    pub profile: Arc<MeasuredProfile>,
    /// What is taken from the road parameters: `bosses` (superposed when their height is
    /// above 0), `contact_length`, and when `superimpose_random` is set the random roughness
    /// (`psd`, `coherence`, `seed`, `spacing`). `length` is not used: the road is as long as
    /// the profile.
    pub params: RoadParams,
    /// Add the ISO 8608 random roughness of `params` to both tracks.
    pub superimpose_random: bool,
}

impl ProfileRoad {
    /// A profile road from its parts.
    pub fn new(
        profile: Arc<MeasuredProfile>,
        params: RoadParams,
        superimpose_random: bool,
    ) -> ProfileRoad {
        ProfileRoad {
            profile,
            params,
            superimpose_random,
        }
    }
}

/// Where the road under the wheels comes from.
#[derive(Debug, Clone, PartialEq)]
pub enum RoadSource {
    /// The synthesized road: ISO 8608 random tracks plus the bosses of the parameters.
    Random(RoadParams),
    /// A measured or externally generated profile, optionally with bosses and random
    /// roughness superposed.
    Profile(ProfileRoad),
}

impl From<RoadParams> for RoadSource {
    fn from(p: RoadParams) -> RoadSource {
        RoadSource::Random(p)
    }
}

impl RoadSource {
    /// Road length [m]: `params.length`, or the profile's length.
    pub fn length(&self) -> f64 {
        match self {
            RoadSource::Random(p) => p.length,
            RoadSource::Profile(r) => r.profile.length(),
        }
    }

    /// The same source with other bosses (`bosses` replaces the parameters' bosses).
    pub fn with_bosses(&self, bosses: &BossParams) -> RoadSource {
        match self {
            RoadSource::Random(p) => RoadSource::Random(RoadParams {
                bosses: *bosses,
                ..*p
            }),
            RoadSource::Profile(r) => RoadSource::Profile(ProfileRoad {
                params: RoadParams {
                    bosses: *bosses,
                    ..r.params
                },
                ..r.clone()
            }),
        }
    }

    /// Tire contact length Lc [m].
    pub fn contact_length(&self) -> f64 {
        match self {
            RoadSource::Random(p) => p.contact_length,
            RoadSource::Profile(r) => r.params.contact_length,
        }
    }

    /// The boss parameters (height 0: none).
    pub fn bosses(&self) -> BossParams {
        match self {
            RoadSource::Random(p) => p.bosses,
            RoadSource::Profile(r) => r.params.bosses,
        }
    }

    /// The profile, if any.
    pub fn profile(&self) -> Option<&Arc<MeasuredProfile>> {
        match self {
            RoadSource::Random(_) => None,
            RoadSource::Profile(r) => Some(&r.profile),
        }
    }

    /// Parameters of the random part, if there is one: the road's own for
    /// [`RoadSource::Random`] (bosses included); for a profile with `superimpose_random`,
    /// `params` with the profile's length and no bosses (they are laid out separately).
    pub fn random_params(&self) -> Option<RoadParams> {
        match self {
            RoadSource::Random(p) => Some(*p),
            RoadSource::Profile(r) if r.superimpose_random => Some(RoadParams {
                length: r.profile.length(),
                bosses: BossParams::none(),
                ..r.params
            }),
            RoadSource::Profile(_) => None,
        }
    }

    /// Checks the parameters that are used; errors name their scenario keys
    /// (`road.bosses.*`, `road.tire.contact_length`, and the random road's keys when there is
    /// a random part).
    pub fn validate(&self) -> Result<(), RoadError> {
        match self {
            RoadSource::Random(p) => p.validate(),
            RoadSource::Profile(r) => {
                if let Some(p) = self.random_params() {
                    p.validate()?;
                }
                r.params.bosses.validate()?;
                let lc = r.params.contact_length;
                non_negative("road.tire.contact_length", lc)?;
                if lc >= r.profile.length() {
                    return Err(RoadError::invalid(
                        "road.tire.contact_length",
                        format!(
                            "{lc} m must be shorter than the profile (road.profile), {} m",
                            r.profile.length()
                        ),
                    ));
                }
                Ok(())
            }
        }
    }
}

/// The grid row at `x` without bosses from the profile's value and slope pair `profile` and
/// the random node `node` (either may be absent): profile + random, track by track.
fn base_row(x: f64, profile: Option<[(f64, f64); 2]>, node: Option<crate::tiles::Node>) -> GridRow {
    let [(l, dl), (r, dr)] = match (profile, node) {
        (Some(p), Some(n)) => [
            (p[0].0 + n[0], p[0].1 + n[2]),
            (p[1].0 + n[1], p[1].1 + n[3]),
        ],
        (Some(p), None) => p,
        (None, Some(n)) => [(n[0], n[2]), (n[1], n[3])],
        (None, None) => [(0.0, 0.0); 2],
    };
    GridRow {
        x,
        left: l,
        right: r,
        left_slope: dl,
        right_slope: dr,
    }
}

/// `row` with the bosses of `layout` added at its position.
fn with_bosses(mut row: GridRow, layout: &BossLayout) -> GridRow {
    let (bl, dbl) = layout.eval(Track::Left, row.x);
    let (br, dbr) = layout.eval(Track::Right, row.x);
    row.left += bl;
    row.right += br;
    row.left_slope += dbl;
    row.right_slope += dbr;
    row
}

/// A road source held in memory and evaluable at any x: the slow, random-access counterpart
/// of [`crate::WheelInputStream`] (same arithmetic, same bits), for tests and for writing the
/// road out.
#[derive(Debug, Clone)]
pub struct SourceRoad {
    source: RoadSource,
    profile: Option<Arc<MeasuredProfile>>,
    random: Option<Road>,
    bosses: BossLayout,
    length: f64,
    spacing: f64,
}

impl SourceRoad {
    /// The road of `source` with the default tiling of its random part.
    pub fn new(source: &RoadSource) -> Result<SourceRoad, RoadError> {
        let tiling = source
            .random_params()
            .map(|p| p.tiling())
            .unwrap_or(Tiling {
                tile_points: Tiling::MIN_TILE_POINTS,
                overlap: 0.0,
            });
        SourceRoad::with_tiling(source, &tiling)
    }

    /// As [`SourceRoad::new`] with an explicit tiling of the random part.
    pub fn with_tiling(source: &RoadSource, tiling: &Tiling) -> Result<SourceRoad, RoadError> {
        source.validate()?;
        let random = source
            .random_params()
            .map(|p| Road::generate_with(&p, tiling))
            .transpose()?;
        let length = source.length();
        let spacing = match source {
            RoadSource::Random(p) => p.spacing,
            RoadSource::Profile(r) => r.params.spacing,
        };
        crate::error::positive("road.spacing", spacing)?;
        Ok(SourceRoad {
            source: source.clone(),
            profile: source.profile().cloned(),
            random,
            bosses: BossLayout::new(&source.bosses(), length)?,
            length,
            spacing,
        })
    }

    /// The source this road was built from.
    pub fn source(&self) -> &RoadSource {
        &self.source
    }

    /// The source with other bosses (what [`crate::WheelInputStream::over_road`] drives).
    pub fn source_with_bosses(&self, bosses: &BossParams) -> RoadSource {
        self.source.with_bosses(bosses)
    }

    /// Tire contact length Lc [m].
    pub fn contact_length(&self) -> f64 {
        self.source.contact_length()
    }

    /// The shared profile, if any.
    pub fn profile_arc(&self) -> Option<&Arc<MeasuredProfile>> {
        self.profile.as_ref()
    }

    /// Spacing of the grid rows [m]: `road.spacing` (the random part's grid).
    pub fn grid_spacing(&self) -> f64 {
        self.spacing
    }

    /// Number of grid rows `x_j = j dx` inside `[0, length]` [-].
    pub fn grid_row_count(&self) -> usize {
        let max = match &self.random {
            Some(r) => r.n_intervals(),
            None => usize::MAX - 1,
        };
        rows_over(self.length, self.spacing, max)
    }

    /// The profile without bosses (profile + random) on the grid rows `x_j = j dx`; the
    /// random part is its node there (exactly the synthesized values and slopes), the
    /// profile its interpolant at x_j.
    pub fn base_rows(&self) -> impl Iterator<Item = GridRow> + '_ {
        (0..self.grid_row_count()).map(move |j| {
            let x = j as f64 * self.spacing;
            let node = self
                .random
                .as_ref()
                .and_then(|r| r.random_nodes().get(j).copied());
            base_row(x, self.profile.as_ref().map(|p| p.eval_pair(x)), node)
        })
    }

    /// Each grid row as `(without bosses, total)`: [`SourceRoad::base_rows`] and
    /// [`SourceRoad::grid_rows`] in one pass.
    pub fn row_pairs(&self) -> impl Iterator<Item = (GridRow, GridRow)> + '_ {
        self.base_rows()
            .map(move |b| (b, with_bosses(b, &self.bosses)))
    }

    /// The total profile (base + the road's bosses) on the grid rows: for a random source
    /// equal to [`Road::grid_rows`] bit for bit.
    pub fn grid_rows(&self) -> impl Iterator<Item = GridRow> + '_ {
        self.row_pairs().map(|(_, total)| total)
    }

    /// The profile without bosses at road coordinate x [m]: `[(q_L, dq_L/dx), (q_R, ...)]`.
    pub fn eval_base_pair(&self, x: f64) -> [(f64, f64); 2] {
        match (&self.profile, &self.random) {
            (Some(p), None) => p.eval_pair(x),
            (Some(p), Some(rn)) => {
                let a = p.eval_pair(x);
                let b = rn.eval_random_pair(x);
                [
                    (a[0].0 + b[0].0, a[0].1 + b[0].1),
                    (a[1].0 + b[1].0, a[1].1 + b[1].1),
                ]
            }
            (None, Some(rn)) => rn.eval_random_pair(x),
            (None, None) => [(0.0, 0.0); 2],
        }
    }

    /// Road length [m].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// The random part, if any (evaluate it with [`Road::eval_random`]: for a random source
    /// the [`Road`] also holds the bosses, which this road adds separately).
    pub fn random(&self) -> Option<&Road> {
        self.random.as_ref()
    }

    /// The profile, if any.
    pub fn profile(&self) -> Option<&MeasuredProfile> {
        self.profile.as_deref()
    }

    /// The bosses.
    pub fn boss_layout(&self) -> &BossLayout {
        &self.bosses
    }

    /// Total profile of both tracks at road coordinate x [m]:
    /// `[(q_L [m], dq_L/dx [-]), (q_R, dq_R/dx)]` = profile + random + bosses.
    pub fn eval_pair(&self, x: f64) -> [(f64, f64); 2] {
        let mut r = self.eval_base_pair(x);
        for (k, track) in [Track::Left, Track::Right].into_iter().enumerate() {
            let (qb, db) = self.bosses.eval(track, x);
            r[k].0 += qb;
            r[k].1 += db;
        }
        r
    }

    /// Total profile of one track at road coordinate x [m]: `(q [m], dq/dx [-])`.
    pub fn eval(&self, track: Track, x: f64) -> (f64, f64) {
        self.eval_pair(x)[match track {
            Track::Left => 0,
            Track::Right => 1,
        }]
    }
}

/// The grid rows of a road source streamed with bounded memory: the random part generated
/// tile by tile (two tiles alive, as [`crate::WheelInputStream`] does), a profile evaluated
/// from its shared samples. Each step gives the row without bosses and the total row, equal
/// bit for bit to [`SourceRoad::base_rows`] and [`SourceRoad::grid_rows`] of the same source.
///
/// ```
/// use road::{RoadParams, RoadSource, SourceGridStream, SourceRoad};
/// let source = RoadSource::Random(RoadParams { length: 100.0, ..RoadParams::default() });
/// let held = SourceRoad::new(&source)?;
/// let mut stream = SourceGridStream::new(&source)?;
/// for row in held.grid_rows() {
///     let (_, total) = stream.next_rows()?.expect("as many rows as the held road");
///     assert_eq!(total, row);
/// }
/// assert!(stream.next_rows()?.is_none());
/// # Ok::<(), road::RoadError>(())
/// ```
pub struct SourceGridStream {
    cache: Option<crate::tiles::TileCache>,
    profile: Option<Arc<MeasuredProfile>>,
    bosses: BossLayout,
    length: f64,
    spacing: f64,
    rows: usize,
    next: usize,
}

impl std::fmt::Debug for SourceGridStream {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SourceGridStream")
            .field("rows", &self.rows)
            .field("next", &self.next)
            .finish_non_exhaustive()
    }
}

impl SourceGridStream {
    /// A stream over the grid of `source` with the default tiling of its random part (the
    /// tiling of [`SourceRoad::new`]).
    pub fn new(source: &RoadSource) -> Result<SourceGridStream, RoadError> {
        source.validate()?;
        let random = source.random_params();
        let tiling = random.map(|p| p.tiling()).unwrap_or(Tiling {
            tile_points: Tiling::MIN_TILE_POINTS,
            overlap: 0.0,
        });
        let length = source.length();
        let spacing = match source {
            RoadSource::Random(p) => p.spacing,
            RoadSource::Profile(r) => r.params.spacing,
        };
        crate::error::positive("road.spacing", spacing)?;
        let (cache, max) = match random {
            Some(p) => {
                let n = p.n_intervals();
                let layout = crate::tiles::GridLayout::new(n, p.spacing, &tiling, 0)?;
                (
                    Some(crate::tiles::TileCache::new(
                        &p.psd,
                        &p.coherence,
                        p.seed,
                        layout,
                    )?),
                    n,
                )
            }
            None => (None, usize::MAX - 1),
        };
        Ok(SourceGridStream {
            cache,
            profile: source.profile().cloned(),
            bosses: BossLayout::new(&source.bosses(), length)?,
            length,
            spacing,
            rows: rows_over(length, spacing, max),
            next: 0,
        })
    }

    /// Number of grid rows `x_j = j dx` inside `[0, length]` [-].
    pub fn rows(&self) -> usize {
        self.rows
    }

    /// Road length [m].
    pub fn length(&self) -> f64 {
        self.length
    }

    /// Spacing of the grid rows [m].
    pub fn spacing(&self) -> f64 {
        self.spacing
    }

    /// The bosses.
    pub fn boss_layout(&self) -> &BossLayout {
        &self.bosses
    }

    /// The next row as `(without bosses, total)`; `None` after the last.
    pub fn next_rows(&mut self) -> Result<Option<(GridRow, GridRow)>, RoadError> {
        if self.next >= self.rows {
            return Ok(None);
        }
        let j = self.next;
        let x = j as f64 * self.spacing;
        let node = match self.cache.as_mut() {
            Some(c) => Some(c.node(j)?),
            None => None,
        };
        self.next += 1;
        let base = base_row(x, self.profile.as_ref().map(|p| p.eval_pair(x)), node);
        let total = with_bosses(base, &self.bosses);
        Ok(Some((base, total)))
    }
}
