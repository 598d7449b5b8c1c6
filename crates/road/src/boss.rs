//! Deterministic long-waved bosses (paper Sec. 2.2, Eq. 8), grouped per road section.

use crate::Track;
use crate::error::{RoadError, non_negative, positive};
use crate::special::floor_nonneg;

/// Geometry and layout of the bosses. A boss is a circular-arc lift of length `l`, a flat
/// top of height `H` and length `t`, and a circular-arc return of length `l`; each arc passes
/// through the foot and is tangent to the top, so its radius is `R = (l^2 + H^2) / (2H)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BossParams {
    /// Boss height H [m]; 0 means no bosses.
    pub height: f64,
    /// Target boss-length ratio: total boss length (both tracks counted) / section length [-].
    pub ratio: f64,
    /// Horizontal length of the lift (and of the return) arc l [m] (paper: 0.6).
    pub lift_length: f64,
    /// Length of the flat top t [m] (paper: 0.6).
    pub top_length: f64,
    /// Longitudinal gap from the end of one boss to the start of the next one, which is on
    /// the other track [m] (paper: 0.85).
    pub gap: f64,
    /// Length of the road section that carries one alternating group of bosses [m]
    /// (paper's test road: 30).
    pub section_length: f64,
}

impl Default for BossParams {
    /// The paper's geometry with its sample-1 study values: H = 0.04 m, ratio 24 %.
    fn default() -> Self {
        BossParams {
            height: 0.04,
            ratio: 0.24,
            lift_length: 0.6,
            top_length: 0.6,
            gap: 0.85,
            section_length: 30.0,
        }
    }
}

impl BossParams {
    /// No bosses (H = 0), other fields at their defaults.
    pub fn none() -> Self {
        BossParams {
            height: 0.0,
            ..BossParams::default()
        }
    }

    /// Whether there are bosses at all (H > 0).
    pub fn enabled(&self) -> bool {
        self.height > 0.0
    }

    /// Arc radius `R = (l^2 + H^2) / (2H)` [m] (H = 0.15, l = 0.6 gives 1.275).
    pub fn radius(&self) -> f64 {
        (self.lift_length * self.lift_length + self.height * self.height) / (2.0 * self.height)
    }

    /// Length of one boss, `2 l + t` [m].
    pub fn boss_length(&self) -> f64 {
        2.0 * self.lift_length + self.top_length
    }

    /// Bosses per section, `round(ratio * section_length / boss_length)` [-].
    pub fn bosses_per_section(&self) -> usize {
        let n = (self.ratio * self.section_length / self.boss_length()).round();
        if n.is_finite() && n > 0.0 {
            n as usize
        } else {
            0
        }
    }

    /// Length of one section's group, first foot to last foot [m].
    pub fn group_length(&self) -> f64 {
        let n = self.bosses_per_section() as f64;
        if n == 0.0 {
            0.0
        } else {
            n * self.boss_length() + (n - 1.0) * self.gap
        }
    }

    /// Ratio achieved in each full section, `n_b * boss_length / section_length` [-].
    pub fn section_ratio(&self) -> f64 {
        self.bosses_per_section() as f64 * self.boss_length() / self.section_length
    }

    /// Profile of one boss at local coordinate u [m] from its foot: `(q [m], dq/du [-])`,
    /// `(0, 0)` outside `[0, boss_length)`.
    pub fn profile(&self, u: f64) -> (f64, f64) {
        self.profile_with_radius(u, self.radius())
    }

    /// [`BossParams::profile`] with the arc radius `r` = [`BossParams::radius`] given.
    #[inline(always)]
    fn profile_with_radius(&self, u: f64, r: f64) -> (f64, f64) {
        let l = self.lift_length;
        let h = self.height;
        let top_end = l + self.top_length;
        // distance from the nearer end of the top, signed so that dq/du = -d / sqrt(R^2 - d^2)
        let d = if (0.0..l).contains(&u) {
            u - l
        } else if (l..top_end).contains(&u) {
            return (h, 0.0);
        } else if u >= top_end && u < top_end + l {
            u - top_end
        } else {
            return (0.0, 0.0);
        };
        let root = (r * r - d * d).max(0.0).sqrt();
        // H - R + sqrt(R^2 - d^2), written without cancellation
        let q = h - d * d / (r + root);
        (q.max(0.0), -d / root)
    }

    /// Checks the parameters (only when H > 0); errors name `road.bosses.height`,
    /// `road.bosses.lift_length`, `road.bosses.top_length`, `road.bosses.gap`,
    /// `road.bosses.section_length`, `road.bosses.ratio`.
    pub fn validate(&self) -> Result<(), RoadError> {
        non_negative("road.bosses.height", self.height)?;
        if !self.enabled() {
            return Ok(());
        }
        positive("road.bosses.lift_length", self.lift_length)?;
        if self.lift_length <= self.height {
            return Err(RoadError::invalid(
                "road.bosses.lift_length",
                format!(
                    "must exceed road.bosses.height = {} m for the arc to rise monotonically \
                     from the foot to the top, got {} m",
                    self.height, self.lift_length
                ),
            ));
        }
        non_negative("road.bosses.top_length", self.top_length)?;
        non_negative("road.bosses.gap", self.gap)?;
        positive("road.bosses.section_length", self.section_length)?;
        positive("road.bosses.ratio", self.ratio)?;
        let n = self.bosses_per_section();
        if n == 0 {
            return Err(RoadError::invalid(
                "road.bosses.ratio",
                format!(
                    "ratio {} gives round({} * {} m / {} m) = 0 bosses per section; raise it \
                     or set road.bosses.height = 0 for no bosses",
                    self.ratio,
                    self.ratio,
                    self.section_length,
                    short(self.boss_length())
                ),
            ));
        }
        if self.group_length() > self.section_length {
            return Err(RoadError::invalid(
                "road.bosses.ratio",
                format!(
                    "{n} bosses of {} m with gaps of {} m need {} m, more than the section \
                     (road.bosses.section_length = {} m)",
                    short(self.boss_length()),
                    self.gap,
                    short(self.group_length()),
                    self.section_length
                ),
            ));
        }
        Ok(())
    }
}

/// A derived length for a message: at most 9 decimals, trailing zeros dropped (0.6 + 0.6 +
/// 0.6 shows as 1.8, not 1.7999999999999998).
fn short(x: f64) -> String {
    let s = format!("{x:.9}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    s.to_string()
}

/// One boss placed on the road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlacedBoss {
    /// Position of its first foot [m].
    pub start: f64,
    /// The track it is on.
    pub track: Track,
}

/// The bosses laid out over a road: in every section `[k S, (k+1) S)` a group of `n_b`
/// bosses, alternating left/right starting on the left, centred in the section; bosses that
/// would run past the road end are left out.
#[derive(Debug, Clone, PartialEq)]
pub struct BossLayout {
    params: BossParams,
    road_length: f64,
    per_section: usize,
    first_offset: f64,
    pitch: f64,
    count: usize,
}

impl BossLayout {
    /// Lays out validated boss parameters over a road of `road_length` [m].
    pub fn new(params: &BossParams, road_length: f64) -> Result<BossLayout, RoadError> {
        params.validate()?;
        positive("road.length", road_length)?;
        let enabled = params.enabled();
        let per_section = if enabled {
            params.bosses_per_section()
        } else {
            0
        };
        let mut layout = BossLayout {
            params: *params,
            road_length,
            per_section,
            first_offset: 0.5 * (params.section_length - params.group_length()),
            pitch: params.boss_length() + params.gap,
            count: 0,
        };
        if per_section > 0 {
            let sections = (road_length / params.section_length).floor();
            let full = sections as usize; // sections 0..full are complete
            let last_partial = (0..per_section)
                .filter(|&i| layout.fits(layout.start_of(full, i)))
                .count();
            layout.count = full * per_section + last_partial;
        }
        Ok(layout)
    }

    fn start_of(&self, section: usize, i: usize) -> f64 {
        section as f64 * self.params.section_length + self.first_offset + i as f64 * self.pitch
    }

    fn fits(&self, start: f64) -> bool {
        start + self.params.boss_length() <= self.road_length * (1.0 + 1e-12)
    }

    /// Number of bosses on the road, both tracks [-].
    pub fn count(&self) -> usize {
        self.count
    }

    /// Achieved ratio: total boss length (both tracks) / road length [-].
    pub fn achieved_ratio(&self) -> f64 {
        self.count as f64 * self.params.boss_length() / self.road_length
    }

    /// The parameters.
    pub fn params(&self) -> &BossParams {
        &self.params
    }

    /// Every boss in order of position.
    pub fn bosses(&self) -> impl Iterator<Item = PlacedBoss> + '_ {
        let per = self.per_section.max(1);
        (0..self.count).map(move |m| {
            let (section, i) = (m / per, m % per);
            PlacedBoss {
                start: self.start_of(section, i),
                track: if i.is_multiple_of(2) {
                    Track::Left
                } else {
                    Track::Right
                },
            }
        })
    }

    /// Boss profile on `track` at x [m]: `(q_boss [m], dq_boss/dx [-])`.
    pub fn eval(&self, track: Track, x: f64) -> (f64, f64) {
        if self.per_section == 0 || x.is_nan() || x < 0.0 || x > self.road_length {
            return (0.0, 0.0);
        }
        let s = self.params.section_length;
        let section = floor_nonneg(x / s);
        let u = x - section * s - self.first_offset;
        if u < 0.0 {
            return (0.0, 0.0);
        }
        let i = floor_nonneg(u / self.pitch);
        if i >= self.per_section as f64 {
            return (0.0, 0.0);
        }
        let i = i as usize;
        let on_track = if i.is_multiple_of(2) {
            Track::Left
        } else {
            Track::Right
        };
        if on_track != track {
            return (0.0, 0.0);
        }
        let start = self.start_of(section as usize, i);
        if !self.fits(start) {
            return (0.0, 0.0);
        }
        self.params.profile(u - i as f64 * self.pitch)
    }
}

/// Walks the bosses of one track forward for a point that moves forward along the road; the
/// result equals [`BossLayout::eval`] bit for bit.
///
/// `BossLayout::eval` is non-zero only at `x = start + u` with the local coordinate `u` in
/// `[0, boss_length)` of a boss that fits on the road, and it computes `u` from x with an
/// error of a few ulp of x; a margin `e = 1e-9 m + 1e-12 |x|` exceeds that by orders of
/// magnitude. So away from the current boss (by more than e) the profile is exactly `(0, 0)`
/// and nothing is computed; well inside it (by more than e) `BossLayout::eval` would find
/// this boss's section and index, so its expressions are evaluated with them directly (no
/// division, no floor, the arc radius computed once); within e of a foot or an end, and for a
/// point that moves backwards, `BossLayout::eval` itself is called.
#[derive(Debug, Clone, Copy)]
pub(crate) struct BossCursor {
    track: Track,
    /// Index (in [`BossLayout::bosses`] order) of the boss whose zone is `[lo, hi]`.
    boss: usize,
    lo: f64,
    hi: f64,
    /// End of the zone of the previous boss of this track (-inf before the first).
    prev_hi: f64,
    /// The part of the zone at least a margin inside the boss.
    in_lo: f64,
    in_hi: f64,
    /// The boss's section and index in it, as floats [-].
    section: f64,
    index: f64,
    /// Arc radius [m].
    radius: f64,
}

impl BossCursor {
    /// A cursor at the start of the road.
    pub fn new(layout: &BossLayout, track: Track) -> BossCursor {
        let mut c = BossCursor {
            track,
            boss: 0,
            lo: f64::INFINITY,
            hi: f64::INFINITY,
            prev_hi: f64::NEG_INFINITY,
            in_lo: f64::INFINITY,
            in_hi: f64::NEG_INFINITY,
            section: 0.0,
            index: 0.0,
            radius: if layout.per_section > 0 {
                layout.params.radius()
            } else {
                0.0
            },
        };
        c.load(layout, 0);
        c
    }

    /// Makes the first boss of this track at index >= `from` current (none: an empty zone
    /// at +inf).
    fn load(&mut self, layout: &BossLayout, from: usize) {
        let per = layout.per_section.max(1);
        let mut m = from;
        while m < layout.count {
            let i = m % per;
            let on = if i.is_multiple_of(2) {
                Track::Left
            } else {
                Track::Right
            };
            if on == self.track {
                let start = layout.start_of(m / per, i);
                let end = start + layout.params.boss_length();
                let margin = 1e-9 + 1e-12 * end.abs();
                self.boss = m;
                self.lo = start - margin;
                self.hi = end + margin;
                self.in_lo = start + margin;
                self.in_hi = end - margin;
                self.section = (m / per) as f64;
                self.index = i as f64;
                return;
            }
            m += 1;
        }
        self.boss = layout.count;
        self.lo = f64::INFINITY;
        self.hi = f64::INFINITY;
        self.in_lo = f64::INFINITY;
        self.in_hi = f64::NEG_INFINITY;
    }

    /// Boss profile of the cursor's track at x [m], `(q [m], dq/dx [-])`: equal to
    /// `layout.eval(track, x)` for every x.
    #[inline(always)]
    pub fn eval(&mut self, layout: &BossLayout, x: f64) -> (f64, f64) {
        if x < self.lo && x > self.prev_hi {
            return (0.0, 0.0);
        }
        self.eval_near(layout, x)
    }

    /// [`BossCursor::eval`] near or on a boss.
    #[inline(never)]
    fn eval_near(&mut self, layout: &BossLayout, x: f64) -> (f64, f64) {
        if x < self.lo {
            return layout.eval(self.track, x);
        }
        if x > self.hi {
            while x > self.hi {
                self.prev_hi = self.hi;
                self.load(layout, self.boss + 1);
            }
            if x < self.lo {
                return (0.0, 0.0);
            }
        }
        if x >= self.in_lo && x <= self.in_hi {
            // BossLayout::eval's expressions with its section and index
            let u = x - self.section * layout.params.section_length - layout.first_offset;
            return layout
                .params
                .profile_with_radius(u - self.index * layout.pitch, self.radius);
        }
        layout.eval(self.track, x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The cursor equals `BossLayout::eval` bit for bit: sweeping forward in steps of 1 mm
    /// and exactly at every foot and end (and the neighbouring doubles), and at random
    /// positions in random order (backward moves included).
    #[test]
    fn cursor_equals_layout_eval() {
        let params = BossParams {
            height: 0.1,
            ..BossParams::default()
        };
        let layout = BossLayout::new(&params, 200.0).expect("valid");
        let mut marks: Vec<f64> = Vec::new();
        for b in layout.bosses() {
            for x in [b.start, b.start + params.boss_length()] {
                marks.extend([x.next_down(), x, x.next_up()]);
            }
        }
        let mut xs: Vec<f64> = (0..=200_000).map(|i| i as f64 * 1e-3).collect();
        xs.extend(marks);
        xs.sort_by(f64::total_cmp);
        for track in [Track::Left, Track::Right] {
            let mut c = BossCursor::new(&layout, track);
            let mut on = 0;
            for &x in &xs {
                let got = c.eval(&layout, x);
                let want = layout.eval(track, x);
                assert_eq!(got.0.to_bits(), want.0.to_bits(), "x = {x}");
                assert_eq!(got.1.to_bits(), want.1.to_bits(), "x = {x}");
                if want.0 > 0.0 {
                    on += 1;
                }
            }
            assert!(on > 10_000);
            let mut c = BossCursor::new(&layout, track);
            let mut u = 0x9e37_79b9_7f4a_7c15u64;
            for _ in 0..20_000 {
                u ^= u << 13;
                u ^= u >> 7;
                u ^= u << 17;
                let x = (u >> 11) as f64 / (1u64 << 53) as f64 * 210.0 - 5.0;
                assert_eq!(c.eval(&layout, x), layout.eval(track, x), "x = {x}");
            }
        }
    }
}
