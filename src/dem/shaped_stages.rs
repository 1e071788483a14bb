//! The step's stages for a charge of superquadric grains: the same script as the spheres'
//! (half drift, rebuild, pairs, gather with kick and half drift), with each grain's rotation
//! carried as an orientation and a body-frame angular momentum ([`super::rotation`]). The
//! free rotation is split around the torque kick as the drift is around the velocity kick:
//! half a step of torque-free motion with the half drift, the kick at the midpoint, half a
//! step after. A contact is found by the midway iteration, started from the last step's
//! midway point while the contact lasts. The blocks, their order and the sums are those of the
//! sphere stages, so the results are bit-identical for any thread count. Forces in N, torques
//! in N m, work in J.
//!
//! # Clearance
//!
//! A pair found apart keeps a lower bound on its distance (from the shapes' extents along
//! the normal of its last midway point, the boxes' separating axis, or the common scale of a
//! converged midway point; see [`super::midway`]), the line between the two centres then and
//! how far each grain had turned by then (`Rotation::turned`). A point of grain k at radius
//! r_k from its centre has moved since by its centre's motion plus at most r_k times the
//! angle k has turned (the chord is at most the arc), so the distance of any point of i from
//! any point of j has shrunk by at most |d - d_test| + r_i theta_i + r_j theta_j, with d the
//! line of centres and theta each grain's turn since, read off the two bounds: no path is
//! assumed. While that stays below the bound the pair is apart, untested. A translation the
//! two share, such as the bed carried round a drum at up to a metre per second, does not
//! count; a turn they share does (some 1e-7 m a step for the bed's 20 rad/s), but costs no
//! rotation of the line into j's body axes or product of the two orientations per pair.
//!
//! # Travel
//!
//! Reading the two grains for that test (centres, turns, the pair's record) was most of the
//! pair stage's work on pairs that need none: on the bench's spun slice 2.7 of a grain's 8.9
//! listed pairs a step pass the clearance and 4.8 lie beyond their bounding spheres. Each
//! grain therefore keeps its travel since the list was built, the sum over steps of its
//! centre's measured path plus its bounding radius times its turn: the growth of two grains'
//! travels bounds the growth of both tests' left-hand sides (|d - d_test| + r_i theta_i +
//! r_j theta_j for the clearance, and the shrinking of |d| for the bounding spheres), by the
//! triangle inequality. A pair found apart by either test, with some slack to spare, is given
//! a mark, its travels' sum plus that slack (less room for rounding, and less what would
//! take it out of its bounding spheres, where its record would be given up); while the sum
//! stays below, the test would find the same, and the pair is passed on the mark alone,
//! neither grain read. Every decision, record and count is the one the tests make, so the
//! results are bit-identical to testing every pair; with the clearance check on
//! ([`Dem::check_clearances`]) no mark is set and the tests run each step.

use super::contact::{COLUMN, ContactColumns, ContactHistory, ContactLaw};
use super::midway::{
    PairContact, Placed, Precision, SolverPair, boxes_gap, direction_gaps, level_gap, pair_contact_or_restart,
    solver_contacts,
};
use super::neighbours::BLOCK;
use super::shaped::{
    ContactForces, ShapedBody, contact_forces, shaped_contact_input, shaped_wall_forces, shaped_wall_reach,
};
use super::walls::{WallForces, WallHistory};
use super::{Dem, ForceParts, NO_SLOT, StepEnv, StepTotals, min_image, parallel, sum_totals};
use crate::V3;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Where a near pair's midway iteration starts: the midway point as where it divides the
/// line of centres and its offset from that line, the multiplier, and how the three changed
/// over the step that found them; and the normal there. The rest of the pair's record, what
/// every step reads of it first, is its [`Clearance`], kept apart.
///
/// The point is kept relative to the line of centres, not to grain i alone: carried so, it
/// follows the two centres as the midway point of two spheres does exactly (it divides their
/// line in a fixed ratio), and a blocky pair's nearly: 1.19 Newton iterations a contact in a
/// small spun drum of blocky grains, against 1.35 from the point kept relative to i alone.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct MidwayStart {
    /// Midway point minus the point `frac` of the way from grain i's centre to j's (m).
    pub rel: V3,
    /// Where the midway point's foot divides the line of centres, from i (0) to j (1) (-).
    pub frac: f64,
    /// Multiplier mu (-); 0 when the pair has no midway point yet (start cold).
    pub mu: f64,
    /// How `rel`, `frac` and `mu` changed over the step that found them (m, -, -): the start
    /// is their value one step on, to first order. Zero until a pair has had two midway
    /// points, and zero while the start is stale (`Clearance::fresh`). Single precision: a
    /// change is some 1e-4 of its value, and only places a start.
    pub rel_step: Vector3<f32>,
    /// See `rel_step`.
    pub frac_step: f32,
    /// See `rel_step`.
    pub mu_step: f32,
    /// The unit normal from grain i towards j at the last midway point, fixed axes (-); zero
    /// with none. A pair apart is tested along it ([`direction_gap`]), which any direction
    /// bounds truly: kept, it spares that test the evaluation of the gradient at the point
    /// (five powers of its fifteen). Single precision: it is normalised where it is read.
    pub normal: Vector3<f32>,
}

/// What the pair stage reads of every near pair before anything else: whether it was in
/// contact and, apart, its clearance (the module's Clearance). Kept apart from the pair's
/// [`MidwayStart`], in one cache line, so that a pair the clearance passes, two in three of
/// the near pairs in a spun drum, reads that line alone where it read the whole 136-byte
/// record.
#[derive(Clone, Copy, Debug, PartialEq)]
#[repr(align(64))]
pub struct Clearance {
    /// A lower bound on the pair's distance when it was last tested (m): while the two have
    /// moved less than this against each other since, the pair is apart without a test (the
    /// module's Clearance). -inf when unknown.
    pub budget: f64,
    /// Grain i's centre less j's (its image next to i) at that test (m).
    pub d_test: V3,
    /// Grains i's and j's `Rotation::turned` at that test (rad).
    pub turned_test: [f64; 2],
    /// A contact's reach when it began (m; `PairContact::reach`), which its normal spring's
    /// potential keeps while it lasts; 0 when apart.
    pub reach: f64,
    /// Whether the midway point was found at the last step (else its start's steps are zero:
    /// a pair passed by its clearance keeps an older point).
    pub fresh: bool,
}

impl Default for Clearance {
    fn default() -> Self {
        Clearance { budget: f64::NEG_INFINITY, d_test: V3::zeros(), turned_test: [0.0; 2], reach: 0.0, fresh: false }
    }
}

impl MidwayStart {
    /// Where the iteration starts for grain i at `pos_i` (m), with d = p_i - p_j (m, the
    /// periodic image taken): the kept point carried with both centres and moved on as it
    /// moved over the step before (so that only the change in the pair's relative motion is
    /// left for Newton: at a tolerance of 1e-7, 1.02 iterations a contact in a spun 6 mm drum
    /// slice of sand against 1.20 from the kept point), and its multiplier; None for a pair
    /// with no midway point yet.
    /// A multiplier that would move by more than a factor of two is kept as it was.
    pub(super) fn start(&self, pos_i: V3, d: V3) -> Option<(V3, f64)> {
        // d runs from j to i: the point frac of the way from i to j is i - frac d.
        (self.mu > 0.0).then(|| {
            let mu = self.mu + self.mu_step as f64;
            let mu = if mu > 0.5 * self.mu && mu < 2.0 * self.mu { mu } else { self.mu };
            let frac = self.frac + self.frac_step as f64;
            (pos_i - d * frac + (self.rel + self.rel_step.cast::<f64>()), mu)
        })
    }

    /// The kept form of the midway point `x` (m) of grain i at `pos_i` and its partner at
    /// pos_i - d: its offset from the line of centres and the fraction its foot divides it at.
    fn on_line(x: V3, pos_i: V3, d: V3) -> (V3, f64) {
        let from_i = x - pos_i;
        let frac = -from_i.dot(&d) / d.norm_squared();
        (from_i + d * frac, frac)
    }
}

/// A pair's record kept over a step with no midway point: its start as it was, not moved on.
/// Only the fields it changes are written, and none where the start is stale already (its
/// steps are then zero: `fresh` is only ever cleared with them), so that a pair the
/// clearance passes step after step leaves both parts of its record unwritten.
#[inline(always)]
fn go_stale(gap: &mut Clearance, start: &mut MidwayStart) {
    if !gap.fresh {
        return;
    }
    start.rel_step = Vector3::zeros();
    start.frac_step = 0.0;
    start.mu_step = 0.0;
    gap.fresh = false;
}

/// A pair's record once a test without a midway point proved it apart by `gap` (m) with
/// grain i's centre less j's `d` (m) and the grains' turns `turned` (rad): its start stale,
/// its clearance that of this pose.
#[inline(always)]
fn found_apart(clear: &mut Clearance, start: &mut MidwayStart, gap: f64, d: V3, turned: [f64; 2]) {
    go_stale(clear, start);
    (clear.budget, clear.d_test, clear.turned_test) = (gap, d, turned);
}

/// A near pair's record as saved (a charge's state), both parts in one, in the order the
/// saved states have always had.
#[derive(Clone, Copy, Debug, Serialize, Deserialize)]
struct SavedRecord {
    rel: V3,
    frac: f64,
    mu: f64,
    budget: f64,
    d_test: V3,
    turned_test: [f64; 2],
    reach: f64,
    rel_step: Vector3<f32>,
    frac_step: f32,
    mu_step: f32,
    fresh: bool,
    normal: Vector3<f32>,
}

impl SavedRecord {
    fn of(g: &Clearance, m: &MidwayStart) -> Self {
        SavedRecord {
            rel: m.rel,
            frac: m.frac,
            mu: m.mu,
            budget: g.budget,
            d_test: g.d_test,
            turned_test: g.turned_test,
            reach: g.reach,
            rel_step: m.rel_step,
            frac_step: m.frac_step,
            mu_step: m.mu_step,
            fresh: g.fresh,
            normal: m.normal,
        }
    }

    fn parts(&self) -> (Clearance, MidwayStart) {
        let s = self;
        let g = Clearance { budget: s.budget, d_test: s.d_test, turned_test: s.turned_test, reach: s.reach, fresh: s.fresh };
        let m = MidwayStart {
            rel: s.rel,
            frac: s.frac,
            mu: s.mu,
            rel_step: s.rel_step,
            frac_step: s.frac_step,
            mu_step: s.mu_step,
            normal: s.normal,
        };
        (g, m)
    }
}

/// [`ShapedLists`] as saved: the near pairs' records, block by block (the rest is rebuilt).
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
struct SavedLists {
    mid: Vec<Vec<SavedRecord>>,
}

impl From<SavedLists> for ShapedLists {
    fn from(s: SavedLists) -> Self {
        let (gap, mid) = s.mid.iter().map(|b| b.iter().map(SavedRecord::parts).unzip()).unzip();
        ShapedLists { gap, mid, ..Default::default() }
    }
}

impl From<ShapedLists> for SavedLists {
    fn from(l: ShapedLists) -> Self {
        let both = l.gap.iter().zip(&l.mid);
        SavedLists { mid: both.map(|(g, m)| g.iter().zip(m).map(|(g, m)| SavedRecord::of(g, m)).collect()).collect() }
    }
}

/// A shaped contact's sums: the sphere's parts plus the torque of the normal dashpot, which
/// a sphere's normal line through the centre never has.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct ShapedParts {
    pub p: ForceParts,
    /// Normal dashpot part of the torque (N m); in a slot, minus the partner's.
    pub d_ntq: V3,
}

/// The shaped path's lists beside the sphere path's (empty for a sphere charge). Saved as
/// [`SavedLists`]: the near pairs' records, each in one piece; the rest is made anew.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
#[serde(from = "SavedLists", into = "SavedLists")]
pub(super) struct ShapedLists {
    /// Test the pairs that the clearance passes as well, and count those found touching
    /// (`MidwayCounts::clearance_misses`): a check for the tests, at the full cost.
    pub check_clearance: bool,
    /// Solve each contact's midway point to rounding ([`Precision::Exact`]) instead of the
    /// solver's 1e-5: for the tests that hold the shaped code to the sphere code's paths.
    pub exact: bool,
    /// The near pairs' clearances, per block beside their histories (`Dem::hist`, the same
    /// places): kept in place while a pair stays near, its place freed when it leaves, and
    /// the lists packed in pair order at each rebuild of the neighbour list.
    pub gap: Vec<Vec<Clearance>>,
    /// The near pairs' midway starts, in the same places as `gap`.
    pub mid: Vec<Vec<MidwayStart>>,
    /// Each block's freed places in `mid` and the histories, taken first (the last freed
    /// first) by pairs that come near. Not saved: a restored charge builds its neighbour
    /// list anew before its first pair stage, which packs the records and leaves none.
    pub free: Vec<Vec<u32>>,
    /// This step's contacts, per block in pair order.
    pub slots: Vec<Vec<ShapedParts>>,
    /// Each listed pair's entry in `slots`, NO_SLOT where it made no force: the gather reads
    /// only the contacts, not the near pairs kept apart (which keep a history slot for
    /// their clearance, `Dem::slot_of`).
    pub force_of: Vec<u32>,
    /// Each grain's sum over its own pairs.
    pub own: Vec<ShapedParts>,
    /// Each grain's `Rotation::turned` (rad), copied by the first half step of free
    /// rotation, which comes before every pair stage: the clearance reads a partner's from
    /// here, 8 bytes a grain that stay in cache, not from its rotation's 64-byte line
    /// (the pair stage's hottest load before).
    pub turned: Vec<f64>,
    /// Each grain's travel since the neighbour list was built (m): the length of its
    /// centre's path from one pair stage to the next, plus its bounding radius times its
    /// turn (`turned`), with room for rounding. Two grains' clearance test can use up no
    /// more than the growth of their travels' sum (the module's Travel).
    pub travel: Vec<f64>,
    /// Each grain's centre when its travel was last brought up to date (m).
    pub travel_from: Vec<V3>,
    /// Each listed pair's mark (m): while its two grains' travels sum to less, the test
    /// that last found it apart (its bounding spheres, or its clearance) would find it
    /// apart again, so it is passed without reading either grain. -inf where none is set;
    /// all are cleared when the list is built.
    pub apart_until: Vec<f64>,
}

impl ShapedLists {
    /// The narrow phase's precision in this charge's steps.
    pub(super) fn precision(&self) -> Precision {
        if self.exact { Precision::Exact } else { Precision::Solver }
    }

    /// Gives back the per-block lists' capacity far above their use (see `super::trim`).
    pub(super) fn trim(&mut self) {
        for v in &mut self.mid {
            super::trim(v);
        }
        for v in &mut self.gap {
            super::trim(v);
        }
        for v in &mut self.slots {
            super::trim(v);
        }
    }

    pub(super) fn heap_bytes(&self) -> usize {
        use std::mem::size_of;
        let m = |v: &Vec<Vec<MidwayStart>>| v.iter().map(|x| x.capacity()).sum::<usize>();
        m(&self.mid) * size_of::<MidwayStart>()
            + self.gap.iter().map(|x| x.capacity()).sum::<usize>() * size_of::<Clearance>()
            + self.free.iter().map(|x| x.capacity()).sum::<usize>() * size_of::<u32>()
            + (self.slots.iter().map(|x| x.capacity()).sum::<usize>() + self.own.capacity()) * size_of::<ShapedParts>()
            + self.force_of.capacity() * size_of::<u32>()
            + (self.turned.capacity() + self.travel.capacity() + self.apart_until.capacity()) * size_of::<f64>()
            + self.travel_from.capacity() * size_of::<V3>()
    }

    /// The travels and marks cleared for a new neighbour list of `pairs` pairs, the
    /// grains at `pos` (m).
    pub(super) fn new_list(&mut self, pos: &[V3], pairs: usize) {
        self.travel.clear();
        self.travel.resize(pos.len(), 0.0);
        self.travel_from.clear();
        self.travel_from.extend_from_slice(pos);
        self.apart_until.clear();
        self.apart_until.resize(pairs, f64::NEG_INFINITY);
    }
}

/// A pair's mark ([`ShapedLists::apart_until`]) from the test that found it apart with
/// `slack` (m) to spare on a test of scale `scale` (m), its grains' travels summing to `sum`
/// (m): the sum to which they may grow before the test is run again. The slack is cut by a
/// millionth of the scale (the rounding of the test's own sums and of positions is some
/// 1e-16 of it) and a billionth of itself; none is set where nothing is left.
#[inline(always)]
fn apart_mark(sum: f64, slack: f64, scale: f64) -> f64 {
    let s = slack - 1e-6 * scale.abs();
    if s > 0.0 { sum + s * (1.0 - 1e-9) } else { f64::NEG_INFINITY }
}

/// The mark ([`apart_mark`]) that keeps a pair with a place within its bounding spheres,
/// `d2` (m^2) the square of its distance of centres and `reach` (m) the spheres' radii
/// summed, as the pair test would find it: a pair that leaves them gives its place up.
#[inline(always)]
fn near_mark(sum: f64, d2: f64, reach: f64) -> f64 {
    apart_mark(sum, reach - d2.sqrt(), reach)
}

impl ShapedLists {
    /// Brings grain `q`'s travel up to date: its centre now at `pos` (m), its turn from
    /// `turned_then` to `turned_now` (rad), its bounding radius `radius` (m). The path is
    /// measured, not taken from the velocity, so that whatever moved the grain counts; the
    /// relative 1e-12 and the 8 ulps of the centre's largest coordinate cover the rounding of
    /// these sums and of the pair test's differences of centres.
    #[inline(always)]
    fn add_travel(travel: &mut f64, from: &mut V3, pos: V3, radius: f64, turned_then: f64, turned_now: f64) {
        let path = (pos - *from).norm() + radius * (turned_now - turned_then).abs();
        let ulps = 8.0 * f64::EPSILON * pos.amax();
        *travel += path * (1.0 + 1e-12) + ulps;
        *from = pos;
    }
}

/// Midway iterations over a step, counted.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct MidwayCounts {
    /// Pairs within their bounding spheres, whose midway point was sought.
    pub pairs: u64,
    /// Newton iterations taken.
    pub iterations: u64,
    /// Starts tried again after a first that did not converge.
    pub restarts: u64,
    /// Pairs that did not converge from any start: taken at the best point found.
    pub unconverged: u64,
    /// Near pairs apart at the last step whose extents along their last midway point's
    /// normal still leave a gap, without an iteration.
    #[serde(default)]
    pub separated: u64,
    /// Near pairs apart by their clearance: no test at all.
    #[serde(default)]
    pub cleared: u64,
    /// Near pairs apart by the separating-axis test of their boxes.
    #[serde(default)]
    pub boxed: u64,
    /// Pairs passed by the clearance that a full test found touching; counted only with
    /// the check on (for the tests), and always zero unless the bound is wrong.
    #[serde(default)]
    pub clearance_misses: u64,
    /// Listed pairs passed by their travel mark, neither grain read ([`ShapedLists::apart_until`]):
    /// those with a record are counted in `cleared` as well, the rest were beyond their
    /// bounding spheres. Not saved, so that a saved state keeps its layout (a diagnostic
    /// count: a restored charge counts from zero).
    #[serde(skip)]
    pub passed: u64,
}

impl MidwayCounts {
    pub(super) fn add(&mut self, o: &MidwayCounts) {
        self.pairs += o.pairs;
        self.iterations += o.iterations;
        self.restarts += o.restarts;
        self.unconverged += o.unconverged;
        self.separated += o.separated;
        self.cleared += o.cleared;
        self.boxed += o.boxed;
        self.clearance_misses += o.clearance_misses;
        self.passed += o.passed;
    }

    /// The counts since `earlier`, a reading of the same counters.
    pub fn since(&self, earlier: &MidwayCounts) -> MidwayCounts {
        MidwayCounts {
            pairs: self.pairs - earlier.pairs,
            iterations: self.iterations - earlier.iterations,
            restarts: self.restarts - earlier.restarts,
            unconverged: self.unconverged - earlier.unconverged,
            separated: self.separated - earlier.separated,
            cleared: self.cleared - earlier.cleared,
            boxed: self.boxed - earlier.boxed,
            clearance_misses: self.clearance_misses - earlier.clearance_misses,
            passed: self.passed - earlier.passed,
        }
    }
}

/// A pair of the block whose midway contact is sought: gathered over the block's grains, then
/// solved together (four at a time, [`solver_contacts`]) and given its force in the order
/// the pairs were met, so that each grain's sum adds its contacts as one pair at a time did.
/// Indices, not copies: a copy of the two bodies and the kept start cost more than the
/// narrow phase saved.
struct Job {
    i: u32,
    j: u32,
    /// The pair's place in the block's pair arrays; its place in the block's records
    /// before this step, or `NO_SLOT` for a pair that came near; and its place now (the
    /// same, or the one it took when it was met).
    at: u32,
    old: u32,
    slot: u32,
    /// i's centre less j's image (m).
    d: V3,
    /// The two grains' `Rotation::turned` (rad): the clearance's.
    turned: [f64; 2],
    /// Its history, read as it is met: the read's cache miss then overlaps the loop's other
    /// work (read at the law, it was a wait of some 1.5 % of the step's samples).
    h: ContactHistory,
}

/// One block's share of the pair arrays: its near pairs' records (histories and starts,
/// kept in place) and their freed places.
struct Block<'a> {
    slot_of: &'a mut [u32],
    force_of: &'a mut [u32],
    /// The block's pairs' marks ([`ShapedLists::apart_until`]).
    until: &'a mut [f64],
    hist: &'a mut Vec<ContactHistory>,
    gap: &'a mut Vec<Clearance>,
    mid: &'a mut Vec<MidwayStart>,
    free: &'a mut Vec<u32>,
    slots: &'a mut Vec<ShapedParts>,
    own: &'a mut [ShapedParts],
}

/// The parts of one contact of normal `n` (from j to i): grain i's side (`own`) and the
/// partner's as a slot.
fn parts(f: &ContactForces, n: V3, ra: V3, rb: V3) -> (ShapedParts, ShapedParts) {
    let law = &f.law;
    let d_n = n * law.f_n_damp;
    let own = ShapedParts {
        p: ForceParts {
            f: f.force,
            tq: f.torque_a,
            d_n,
            d_t: law.f_t_damp,
            d_tq: ra.cross(&law.f_t_damp),
            d_r: law.m_r_damp,
        },
        d_ntq: ra.cross(&d_n),
    };
    // The slot holds minus what j gets: j feels -force at its lever rb.
    let slot = ShapedParts {
        p: ForceParts {
            f: f.force,
            tq: -f.torque_b,
            d_n,
            d_t: law.f_t_damp,
            d_tq: rb.cross(&law.f_t_damp),
            d_r: law.m_r_damp,
        },
        d_ntq: rb.cross(&d_n),
    };
    (own, slot)
}

impl std::ops::AddAssign<&ShapedParts> for ShapedParts {
    fn add_assign(&mut self, b: &ShapedParts) {
        self.p.f += b.p.f;
        self.p.tq += b.p.tq;
        self.p.d_n += b.p.d_n;
        self.p.d_t += b.p.d_t;
        self.p.d_tq += b.p.d_tq;
        self.p.d_r += b.p.d_r;
        self.d_ntq += b.d_ntq;
    }
}

impl std::ops::SubAssign<&ShapedParts> for ShapedParts {
    fn sub_assign(&mut self, b: &ShapedParts) {
        self.p -= &b.p;
        self.d_ntq -= b.d_ntq;
    }
}

impl<L: ContactLaw> Dem<L> {
    /// Half a step `h` (s) of torque-free rotation for every shaped grain, and its angular
    /// velocity in fixed axes after it.
    pub(super) fn turn_free(&mut self, h: f64) {
        let g = &mut self.grains;
        let Some(s) = g.shapes.as_mut() else { return };
        let principal = &s.principal;
        let sl = &mut self.shaped;
        let n = s.rot.len();
        sl.turned.resize(n, 0.0);
        if sl.travel.len() != n || sl.travel_from.len() != n {
            // No list built yet: the first step's build clears them again.
            sl.new_list(&g.pos, 0);
        }
        let (pos, radius) = (&g.pos, &g.radius);
        type Row<'a> = (&'a mut [super::rotation::Rotation], ((&'a mut [V3], &'a mut [f64]), (&'a mut [f64], &'a mut [V3])));
        let step = |(b, (rot, ((omg, turned), (travel, from)))): (usize, Row)| {
            let i0 = b * BLOCK;
            super::rotation::Rotation::free_each(rot, &principal[i0..i0 + rot.len()], h);
            for q in 0..rot.len() {
                omg[q] = rot[q].omega(principal[i0 + q]);
                let now = rot[q].turned;
                ShapedLists::add_travel(&mut travel[q], &mut from[q], pos[i0 + q], radius[i0 + q], turned[q], now);
                turned[q] = now;
            }
        };
        if parallel(g.pos.len()) {
            s.rot
                .par_chunks_mut(BLOCK)
                .zip(
                    g.omega
                        .par_chunks_mut(BLOCK)
                        .zip(sl.turned.par_chunks_mut(BLOCK))
                        .zip(sl.travel.par_chunks_mut(BLOCK).zip(sl.travel_from.par_chunks_mut(BLOCK))),
                )
                .enumerate()
                .for_each(step);
        } else {
            s.rot
                .chunks_mut(BLOCK)
                .zip(
                    g.omega
                        .chunks_mut(BLOCK)
                        .zip(sl.turned.chunks_mut(BLOCK))
                        .zip(sl.travel.chunks_mut(BLOCK).zip(sl.travel_from.chunks_mut(BLOCK))),
                )
                .enumerate()
                .for_each(step);
        }
    }

    /// The pair stage of a shaped charge over a step of `dt` (s): as the spheres'
    /// ([`Dem::pair_stage`]), each listed pair within its bounding spheres through its
    /// clearance, the normal of its last midway point (or, with none, its boxes), and last
    /// the midway narrow phase and the law. The blocks in parallel: on one thread the step
    /// runs [`Dem::pairs_and_gather_shaped`].
    pub(super) fn pair_stage_shaped(&mut self, dt: f64) -> StepTotals {
        let n = self.grains.len();
        let nb = n.div_ceil(BLOCK);
        let list = &self.list;
        let sl = &mut self.shaped;
        sl.slots.resize_with(nb, Vec::new);
        sl.mid.resize_with(nb, Vec::new);
        sl.gap.resize_with(nb, Vec::new);
        sl.free.resize_with(nb, Vec::new);
        self.hist.resize_with(nb, Vec::new);
        sl.own.resize(n, ShapedParts::default());
        sl.force_of.resize(list.nbr.len(), NO_SLOT);
        sl.apart_until.resize(list.nbr.len(), f64::NEG_INFINITY);
        let (check, precision) = (sl.check_clearance, sl.precision());
        let blocks: Vec<Block> = super::pairs::split_by_block(list, n, &mut self.slot_of)
            .into_iter()
            .zip(super::pairs::split_by_block(list, n, &mut sl.force_of))
            .zip(sl.own.chunks_mut(BLOCK))
            .zip(self.hist.iter_mut().zip(sl.gap.iter_mut().zip(sl.mid.iter_mut())).zip(sl.free.iter_mut()))
            .zip(sl.slots.iter_mut().zip(super::pairs::split_by_block(list, n, &mut sl.apart_until)))
            .map(|((((slot_of, force_of), own), ((hist, (gap, mid)), free)), (slots, until))| Block {
                slot_of,
                force_of,
                until,
                hist,
                gap,
                mid,
                free,
                slots,
                own,
            })
            .collect();
        let ctx = ShapedPairCtx::new(list, (&sl.turned, &sl.travel), &self.grains, &self.law_gg, self.period_z, (check, precision), dt);
        let run = |(b, blk): (usize, Block)| shaped_pair_block_here(&ctx, b, blk);
        let parts: Vec<StepTotals> = blocks.into_par_iter().enumerate().map(run).collect();
        sum_totals(&parts)
    }

    /// The gather stage of a shaped charge over `env.dt` (s): pair sums, wall contacts, the
    /// kick of velocity and body angular momentum at the midpoint orientation, the second
    /// half drift and half step of free rotation; the books as the spheres', with the normal
    /// dashpot's torque and the rotational energy of the full inertia tensor. The blocks in
    /// parallel: on one thread the step runs [`Dem::pairs_and_gather_shaped`].
    pub(super) fn gather_stage_shaped(&mut self, env: &StepEnv) -> StepTotals {
        let n = self.grains.len();
        self.wall_hist_next.resize_with(n.div_ceil(BLOCK), Vec::new);
        let (ctx, r) = self.shaped_gather_split(env);
        let run = |(b, row): (usize, ShapedRow)| shaped_gather_block_here(&ctx, b, row);
        let wall_rows = r.wall_slot.chunks_mut(BLOCK).zip(r.wall_last.iter().map(|h| h.as_slice()).zip(r.wall_next.iter_mut()));
        let rows = r
            .pos
            .chunks_mut(BLOCK)
            .zip(r.vel.chunks_mut(BLOCK))
            .zip(r.omega.chunks_mut(BLOCK))
            .zip(r.rot.chunks_mut(BLOCK))
            .zip(r.own.chunks(BLOCK))
            .zip(wall_rows);
        let parts: Vec<StepTotals> = rows.collect::<Vec<ShapedRow>>().into_par_iter().enumerate().map(run).collect();
        std::mem::swap(&mut self.wall_hist, &mut self.wall_hist_next);
        sum_totals(&parts)
    }

    /// The shaped gather's context over `env` and the rows it moves, split from the charge,
    /// for the two-stage path and the fused one alike.
    fn shaped_gather_split<'a>(&'a mut self, env: &'a StepEnv) -> (ShapedGatherCtx<'a, L>, ShapedGatherRows<'a>) {
        let super::Grains {
            pos,
            vel,
            omega,
            mass,
            inv_mass,
            shapes,
            ..
        } = &mut self.grains;
        let shapes = shapes.as_mut().expect("a shaped charge");
        let sl = &self.shaped;
        let ctx = ShapedGatherCtx {
            env,
            g_eff: env.gravity - env.frame_accel,
            list: &self.list,
            slots: &sl.slots,
            force_of: &sl.force_of,
            walls: self.walls,
            law_w: &self.law_gw,
            ends: self.period_z.is_none(),
            mass,
            inv_mass,
            shape: &shapes.shape,
            principal: &shapes.principal,
            vrad: &shapes.volume_radius,
        };
        let rows = ShapedGatherRows {
            pos,
            vel,
            omega,
            rot: &mut shapes.rot,
            own: &sl.own,
            wall_slot: &mut self.wall_slot,
            wall_last: &self.wall_hist,
            wall_next: &mut self.wall_hist_next,
        };
        (ctx, rows)
    }
}

/// What the shaped gather moves (as [`super::gather`]'s rows) and the rotations, with the
/// own sums of the two-stage path.
struct ShapedGatherRows<'a> {
    pos: &'a mut [V3],
    vel: &'a mut [V3],
    omega: &'a mut [V3],
    rot: &'a mut [super::rotation::Rotation],
    own: &'a [ShapedParts],
    wall_slot: &'a mut [u32],
    wall_last: &'a [Vec<WallHistory>],
    wall_next: &'a mut [Vec<WallHistory>],
}

impl<L: ContactLaw> Dem<L> {
    /// The pair and gather stages of a shaped charge on one thread, fused block by block:
    /// block b's pairs, then block b's gather while its grains' rows, its own sums and its
    /// slots are still in cache. Sound because the list is a half list (j > i): block b's
    /// gather needs the slots of pairs owned by blocks up to b, all made, and moves only
    /// block b's grains, which no later block's pairs read. The results are those of the
    /// two stages one after the other, bit for bit (each block computes as there, and the
    /// totals are summed in the same order); the step's working set, some 15 MB on the
    /// bench's slice, is larger than the last-level cache, so the gather's reads came from
    /// memory. Returns the two stages' totals and the seconds spent in each.
    pub(super) fn pairs_and_gather_shaped(&mut self, env: &StepEnv) -> (StepTotals, StepTotals, f64, f64) {
        let dt = env.dt;
        let n = self.grains.len();
        let nb = n.div_ceil(BLOCK);
        {
            let sl = &mut self.shaped;
            sl.slots.resize_with(nb, Vec::new);
            sl.mid.resize_with(nb, Vec::new);
            sl.gap.resize_with(nb, Vec::new);
            sl.free.resize_with(nb, Vec::new);
            sl.force_of.resize(self.list.nbr.len(), NO_SLOT);
            sl.apart_until.resize(self.list.nbr.len(), f64::NEG_INFINITY);
        }
        // The own sums of one block at a time, made by its pairs and read by its gather
        // straight after: 43 kB that stay in cache, not a line and a half a grain
        // written out and read back (the two-stage path's `own`).
        let mut own = std::mem::take(&mut self.shaped.own);
        if own.capacity() > 2 * BLOCK {
            own = Vec::new();
        }
        own.clear();
        own.resize(BLOCK, ShapedParts::default());
        self.hist.resize_with(nb, Vec::new);
        self.wall_hist_next.resize_with(nb, Vec::new);
        let (check, precision) = (self.shaped.check_clearance, self.shaped.precision());
        let (mut pair_parts, mut gather_parts) = (Vec::with_capacity(nb), Vec::with_capacity(nb));
        let (mut pair_s, mut gather_s) = (0.0, 0.0);
        for b in 0..nb {
            let t0 = std::time::Instant::now();
            let rows = b * BLOCK..((b + 1) * BLOCK).min(n);
            {
                let list = &self.list;
                let ks = list.block_start[b] as usize..list.block_start[b + 1] as usize;
                let sl = &mut self.shaped;
                let blk = Block {
                    slot_of: &mut self.slot_of[ks.clone()],
                    force_of: &mut sl.force_of[ks.clone()],
                    until: &mut sl.apart_until[ks],
                    hist: &mut self.hist[b],
                    gap: &mut sl.gap[b],
                    mid: &mut sl.mid[b],
                    free: &mut sl.free[b],
                    slots: &mut sl.slots[b],
                    own: &mut own[..rows.len()],
                };
                let ctx = ShapedPairCtx::new(list, (&sl.turned, &sl.travel), &self.grains, &self.law_gg, self.period_z, (check, precision), dt);
                pair_parts.push(shaped_pair_block_here(&ctx, b, blk));
            }
            let t1 = std::time::Instant::now();
            {
                let (ctx, r) = self.shaped_gather_split(env);
                let row: ShapedRow = (
                    (
                        (
                            ((&mut r.pos[rows.clone()], &mut r.vel[rows.clone()]), &mut r.omega[rows.clone()]),
                            &mut r.rot[rows.clone()],
                        ),
                        &own[..rows.len()],
                    ),
                    (&mut r.wall_slot[rows], (r.wall_last[b].as_slice(), &mut r.wall_next[b])),
                );
                gather_parts.push(shaped_gather_block_here(&ctx, b, row));
            }
            let t2 = std::time::Instant::now();
            pair_s += (t1 - t0).as_secs_f64();
            gather_s += (t2 - t1).as_secs_f64();
        }
        std::mem::swap(&mut self.wall_hist, &mut self.wall_hist_next);
        self.shaped.own = own;
        (sum_totals(&pair_parts), sum_totals(&gather_parts), pair_s, gather_s)
    }
}

/// What the shaped pair stage reads, the same for every block.
struct ShapedPairCtx<'a, L> {
    list: &'a super::neighbours::NeighbourList,
    /// Each grain's `Rotation::turned` (rad; `ShapedLists::turned`).
    turned: &'a [f64],
    /// Each grain's travel (m; `ShapedLists::travel`).
    travel: &'a [f64],
    grains: &'a super::Grains,
    shapes: &'a super::shaped::GrainShapes,
    law: &'a L,
    /// Period along z (m), infinite without one.
    period: f64,
    check: bool,
    precision: Precision,
    /// Time step (s).
    dt: f64,
}

impl<'a, L> ShapedPairCtx<'a, L> {
    /// The context over `list` with each grain's turn and travel (rad, m), the `grains`, the
    /// `law`, the period along z if any (m), the clearance check and the narrow phase's
    /// precision, and the step `dt` (s).
    fn new(
        list: &'a super::neighbours::NeighbourList,
        (turned, travel): (&'a [f64], &'a [f64]),
        grains: &'a super::Grains,
        law: &'a L,
        period: Option<f64>,
        (check, precision): (bool, Precision),
        dt: f64,
    ) -> Self {
        let shapes = grains.shapes.as_ref().expect("a shaped charge");
        let period = period.unwrap_or(f64::INFINITY);
        ShapedPairCtx { list, turned, travel, grains, shapes, law, period, check, precision, dt }
    }
}

/// The shaped pair stage's body for block `b` ([`Dem::pair_stage_shaped`]): its pairs'
/// forces into its slots, each grain's own side into `own`, the starts and histories for the
/// next step.
#[inline(always)]
fn shaped_pair_block<L: ContactLaw>(ctx: &ShapedPairCtx<L>, b: usize, blk: Block) -> StepTotals {
    let ShapedPairCtx { list, turned: turned_of, travel, grains: g, shapes, law, period, check, precision, dt } = *ctx;
    let n = g.len();
    // The grains' arrays cut to their common length, so that one bounds check on a
    // partner's index serves them all.
    let (pos, radius, rot, shape) = (&g.pos[..n], &g.radius[..n], &shapes.rot[..n], &shapes.shape[..n]);
    let (turned_of, travel) = (&turned_of[..n], &travel[..n]);
    let (vel, omega, mass, vrad) = (&g.vel[..n], &g.omega[..n], &g.mass[..n], &shapes.volume_radius[..n]);
    // Grain k as the pair force reads it ([`ShapedBody::of`]), its centre at `centre`.
    // (A macro: a closure would stay a call, compiled without the block's AVX.)
    macro_rules! body {
        ($k:expr, $centre:expr) => {{
            let k: usize = $k;
            ShapedBody {
                placed: Placed { shape: &shape[k], centre: $centre, q: rot[k].q },
                vel: vel[k],
                omega: omega[k],
                mass: mass[k],
                radius: vrad[k],
            }
        }};
    }
    let mut t = StepTotals::default();
    let none = Clearance::default();
    let k0 = list.block_start[b] as usize;
    blk.slots.clear();
    // A near pair keeps its records in place from step to step (read and changed where
    // they lie, not copied to new lists: the copies were the step's largest stream); one
    // that comes near takes a freed place, or a new one, with a history and a start of
    // its own kind's defaults. An apart pair's history is always the default. (A macro: a
    // closure here would stay a call, compiled without the block's AVX.)
    // The place of a pair whose place was `old`: that one, or for a pair come near a freed
    // or a new one.
    macro_rules! place {
        ($old:expr) => {{
            let old = $old;
            if old != NO_SLOT {
                old
            } else if let Some(k) = blk.free.pop() {
                blk.hist[k as usize] = ContactHistory::default();
                blk.gap[k as usize] = Clearance::default();
                blk.mid[k as usize] = MidwayStart::default();
                k
            } else {
                blk.hist.push(ContactHistory::default());
                blk.gap.push(Clearance::default());
                blk.mid.push(MidwayStart::default());
                (blk.mid.len() - 1) as u32
            }
        }};
    }
    // Sized once from the block's records, which bound its near pairs to within the few
    // that came near: grown by doubling, these lists were 4 % of a step's instructions in
    // their copies.
    let near = blk.mid.len() + blk.mid.len() / 8 + 16;
    let mut jobs: Vec<Job> = Vec::with_capacity(near);
    // The pairs to test along their last normal, and their places in `jobs`.
    let (mut tests, mut tested): (Vec<(Placed, Placed, V3)>, Vec<usize>) =
        (Vec::with_capacity(near), Vec::with_capacity(near));
    for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
        let bi = body!(i, pos[i]);
        let turned_i = turned_of[i];
        let travel_i = travel[i];
        blk.own[i - b * BLOCK] = ShapedParts::default();
        let r = list.pairs_of(i);
        let (a, z) = (r.start - k0, r.end - k0);
        let pairs = list.nbr[r].iter().zip(&mut blk.slot_of[a..z]).zip(&mut blk.force_of[a..z]);
        for ((((&j, s), fs), until), at) in pairs.zip(&mut blk.until[a..z]).zip(a..z) {
            let j = j as usize;
            *fs = NO_SLOT;
            // Apart still by the test that last found it so, the two grains' travel since
            // being less than that test had to spare (the module's Travel): neither grain
            // is read. A pair with a place was passed by its clearance; one without, by
            // its bounding spheres.
            let travelled = travel_i + travel[j];
            if travelled < *until {
                t.midway.passed += 1;
                t.midway.cleared += (*s != NO_SLOT) as u64;
                continue;
            }
            let mut d = pos[i] - pos[j];
            d.z = min_image(d.z, period);
            let reach = radius[i] + radius[j];
            let d2 = d.norm_squared();
            if d2 >= reach * reach {
                if *s != NO_SLOT {
                    blk.free.push(*s);
                    *s = NO_SLOT;
                }
                if !check {
                    *until = apart_mark(travelled, d2.sqrt() - reach, reach);
                }
                continue;
            }
            // Of the partner only how far it has turned is read until the clearance has
            // had its say.
            let turned = [turned_i, turned_of[j]];
            // Partner at its image next to i (a macro: built only past the clearance, which
            // passes most pairs without it).
            macro_rules! pj {
                () => {
                    Placed { shape: &shape[j], centre: pos[i] - d, q: rot[j].q }
                };
            }
            let old = *s;
            let last = match old {
                NO_SLOT => &none,
                k => &blk.gap[k as usize],
            };
            // In contact at the last step: it kept its reach (a frictionless contact's
            // history stays empty, so the history cannot say).
            let apart = !(last.reach > 0.0);
            // A pair apart at the last step may be proved apart still, cheapest test
            // first; a contact goes straight to the midway iteration.
            if apart {
                // Apart at the last test by more than the two have moved against each
                // other since (the module's Clearance); the relative 1e-12 for the
                // rounding of the sum and of the differences of the turns.
                let [t0, t1] = last.turned_test;
                let moved = (d - last.d_test).norm() + radius[i] * (turned[0] - t0) + radius[j] * (turned[1] - t1);
                if last.budget > 0.0 && moved * (1.0 + 1e-12) < last.budget {
                    t.midway.cleared += 1;
                    if check {
                        let c = pair_contact_or_restart(&bi.placed, &pj!(), None, Precision::Exact);
                        t.midway.clearance_misses += (c.level <= 1.0 || c.overlap > 0.0) as u64;
                    } else {
                        let kept = apart_mark(travelled, last.budget - moved * (1.0 + 1e-12), last.budget);
                        *until = kept.min(near_mark(travelled, d2, reach));
                    }
                    // Kept near with no force, its start as it was (a budget is only
                    // ever set on a pair with a place).
                    go_stale(&mut blk.gap[old as usize], &mut blk.mid[old as usize]);
                    continue;
                }
                let pj = pj!();
                // Still apart along the normal of its last midway point, tested with
                // the block's other such pairs four at a time (below); or, with none
                // yet, by the separating axes of the boxes of half-axes (which proved
                // apart 0.01 pairs a grain-step on the bench's spun slice, against
                // the normal's 0.46, when tried before it). A normal is only ever set
                // on a pair with a place.
                let u = match old {
                    NO_SLOT => V3::zeros(),
                    k => blk.mid[k as usize].normal.cast::<f64>(),
                };
                if u.norm_squared() > 0.0 {
                    tests.push((bi.placed, pj, u.normalize()));
                    tested.push(jobs.len());
                    let h = ContactHistory::default();
                    jobs.push(Job { i: i as u32, j: j as u32, at: at as u32, old, slot: old, d, turned, h });
                    continue;
                }
                let gap = boxes_gap(&bi.placed, &pj);
                if gap > 0.0 {
                    t.midway.boxed += 1;
                    // Found apart by `gap` (m) now: the clearance with this pose.
                    *s = place!(old);
                    let k = *s as usize;
                    found_apart(&mut blk.gap[k], &mut blk.mid[k], gap, d, turned);
                    if !check {
                        *until = apart_mark(travelled, gap, gap).min(near_mark(travelled, d2, reach));
                    }
                    continue;
                }
            }
            let slot = place!(old);
            *s = slot;
            // An apart pair's history is the default, unread.
            let h = if apart { ContactHistory::default() } else { blk.hist[slot as usize] };
            jobs.push(Job { i: i as u32, j: j as u32, at: at as u32, old, slot, d, turned, h });
        }
    }
    // The pairs tested along their last normal: apart, or to the narrow phase with
    // the others, in the order the pairs were met.
    let mut gaps = Vec::with_capacity(tests.len());
    direction_gaps(&tests, &mut gaps);
    let mut separated = vec![false; if tested.is_empty() { 0 } else { jobs.len() }];
    for (&k, gap) in tested.iter().zip(gaps) {
        if gap > 0.0 {
            let job = &jobs[k];
            t.midway.separated += 1;
            let q = job.slot as usize;
            found_apart(&mut blk.gap[q], &mut blk.mid[q], gap, job.d, job.turned);
            if !check {
                let (i, j) = (job.i as usize, job.j as usize);
                let travelled = travel[i] + travel[j];
                let near = near_mark(travelled, job.d.norm_squared(), radius[i] + radius[j]);
                blk.until[job.at as usize] = apart_mark(travelled, gap, gap).min(near);
            }
            separated[k] = true;
        }
    }
    if !tested.is_empty() {
        let mut separated = separated.into_iter();
        jobs.retain(|_| !separated.next().unwrap_or(false));
    }
    // A loop, not a map: the iterator's fold stays a call of its own, compiled without
    // the block's AVX (1.8 % of the step).
    let mut pairs: Vec<SolverPair> = Vec::with_capacity(jobs.len());
    for job in &jobs {
        let (i, j) = (job.i as usize, job.j as usize);
        let start = match job.old {
            NO_SLOT => None,
            k => blk.mid[k as usize].start(pos[i], job.d),
        };
        pairs.push(SolverPair {
            a: Placed { shape: &shape[i], centre: pos[i], q: rot[i].q },
            b: Placed { shape: &shape[j], centre: pos[i] - job.d, q: rot[j].q },
            start,
        });
    }
    let mut contacts: Vec<PairContact> = Vec::with_capacity(pairs.len());
    if precision == Precision::Solver {
        solver_contacts(&pairs, &mut contacts);
    } else {
        contacts.extend(pairs.iter().map(|p| pair_contact_or_restart(&p.a, &p.b, p.start, precision)));
    }
    // The contacts wait in columns for the law, which takes them four at a time; each is
    // booked when its column is run, in the order the pairs were met (the pairs apart at
    // once: they touch neither the sums nor the slots).
    let mut cols = ContactColumns::new(dt);
    let mut waiting: Vec<Waiting> = Vec::with_capacity(COLUMN);
    // The law on the waiting contacts, then each one's forces into its slot and grain i's
    // own sum, its history and start into its place. (A macro: a closure here would stay a
    // call, compiled without the block's AVX.)
    macro_rules! flush {
        () => {{
            law.force_columns(&mut cols);
            for (k, w) in waiting.iter().enumerate() {
                let f = contact_forces(cols.force(k), w.levers, w.normal, w.c_reach, w.reach);
                let (mine, part) = parts(&f, w.normal, w.levers[0], w.levers[1]);
                blk.own[w.i as usize - b * BLOCK] += &mine;
                blk.force_of[w.at as usize] = blk.slots.len() as u32;
                blk.slots.push(part);
                t.grain_grain.spring.add(&f.law.spring);
                t.grain_grain.loss.add(&f.law.loss);
                t.gg_contacts += 1;
                blk.hist[w.slot as usize] = cols.history(k);
            }
            cols.clear();
            waiting.clear();
        }};
    }
    for (job, c) in jobs.iter().zip(contacts) {
        let Job { d, turned, .. } = *job;
        let (i, j, at, slot) = (job.i as usize, job.j as usize, job.at as usize, job.slot as usize);
        let (bi, bj) = (body!(i, pos[i]), body!(j, pos[i] - d));
        // The last step's start, as it was before this step's is written in its place (a
        // new place holds the defaults).
        let (last, last_gap) = (blk.mid[slot], blk.gap[slot]);
        let mut reach = last_gap.reach;
        let found = shaped_contact_input(&bi, &bj, c, &mut reach, dt);
        let c = match &found {
            Ok(_) => c,
            Err(c) => *c,
        };
        t.midway.pairs += 1;
        t.midway.iterations += c.iterations as u64;
        t.midway.restarts += c.restarts as u64;
        if !c.converged {
            t.midway.unconverged += 1;
        }
        let (rel, frac) = MidwayStart::on_line(c.midway, pos[i], d);
        // Its change since the last midway point (none for a first one).
        let had = last.mu > 0.0 && last_gap.fresh;
        let mid = MidwayStart {
            rel,
            frac,
            mu: c.mu,
            rel_step: if had { (rel - last.rel).cast::<f32>() } else { Vector3::zeros() },
            frac_step: if had { (frac - last.frac) as f32 } else { 0.0 },
            mu_step: if had { (c.mu - last.mu) as f32 } else { 0.0 },
            normal: (-c.normal).cast::<f32>(),
        };
        let clear = Clearance { budget: f64::NEG_INFINITY, d_test: d, turned_test: turned, reach: 0.0, fresh: true };
        match found {
            Ok((input, levers)) => {
                cols.push(&input, &job.h);
                // Its start is written now (no other pair reads its place); its
                // history once the law has run.
                blk.mid[slot] = mid;
                blk.gap[slot] = Clearance { reach, ..clear };
                waiting.push(Waiting {
                    i: i as u32,
                    at: at as u32,
                    slot: slot as u32,
                    levers,
                    normal: c.normal,
                    c_reach: c.reach,
                    reach,
                });
                if cols.is_full() {
                    flush!();
                }
            }
            // Apart but near (within the bounding spheres, the boxes meeting): its
            // midway point is kept for the next step's start, with no force, and
            // the clearance its common scale proves.
            Err(_) if c.converged => {
                let gap = level_gap(&bi.placed, &bj.placed, c.level);
                let budget = if gap > 0.0 { gap } else { f64::NEG_INFINITY };
                blk.hist[slot] = ContactHistory::default();
                blk.mid[slot] = mid;
                blk.gap[slot] = Clearance { budget, ..clear };
            }
            // Apart and unconverged: no start to keep; its place is freed.
            Err(_) => {
                blk.slot_of[at] = NO_SLOT;
                blk.free.push(slot as u32);
            }
        }
    }
    if !waiting.is_empty() {
        flush!();
    }
    t
}

/// A contact waiting in the columns for the law ([`shaped_pair_block`]): grain i, its
/// pair's place in the block's pair arrays and in its records, the contact point's levers
/// from the two centres (m), and of the contact what its force needs: the normal (from j
/// to i), the narrow phase's reach now and the contact's since it began (m).
struct Waiting {
    i: u32,
    at: u32,
    slot: u32,
    levers: [V3; 2],
    normal: V3,
    c_reach: f64,
    reach: f64,
}

// shaped_pair_block_here: shaped_pair_block in the build for this CPU (super::cpu).
super::cpu::compile_for_v3!(fn shaped_pair_block_here = shaped_pair_block<L: ContactLaw>(ctx: &ShapedPairCtx<L>, b: usize, blk: Block) -> StepTotals);

/// A block's rows of the gather: positions, velocities, spins, rotations, the grains' own
/// sums, wall slots, and the wall histories, last and next.
type ShapedRow<'a> = (
    ((((&'a mut [V3], &'a mut [V3]), &'a mut [V3]), &'a mut [super::rotation::Rotation]), &'a [ShapedParts]),
    (&'a mut [u32], (&'a [WallHistory], &'a mut Vec<WallHistory>)),
);

/// What the shaped gather reads besides the block it moves.
struct ShapedGatherCtx<'a, L> {
    env: &'a StepEnv,
    /// Gravity less the frame's acceleration (m/s^2).
    g_eff: V3,
    list: &'a super::neighbours::NeighbourList,
    slots: &'a [Vec<ShapedParts>],
    force_of: &'a [u32],
    walls: Option<super::walls::CylinderWalls>,
    law_w: &'a L,
    ends: bool,
    /// Mass (kg) and its inverse (1/kg).
    mass: &'a [f64],
    inv_mass: &'a [f64],
    shape: &'a [super::superquadric::Superquadric],
    /// Principal moments (kg m^2).
    principal: &'a [V3],
    /// Radius of the sphere of the same volume (m).
    vrad: &'a [f64],
}

/// The shaped gather's body for block `b` ([`Dem::gather_stage_shaped`]).
#[inline(always)]
fn shaped_gather_block<L: ContactLaw>(ctx: &ShapedGatherCtx<L>, b: usize, row: ShapedRow) -> StepTotals {
    let (((((pos, vel), omg), rot), own), (wslot, (wlast, wnext))) = row;
    let ShapedGatherCtx { env, g_eff, list, slots, force_of, walls, law_w, ends, mass, inv_mass, shape, principal, vrad } = *ctx;
    let (dt, half) = (env.dt, 0.5 * env.dt);
    let rot_frame = env.rotation;
    let mut t = StepTotals::default();
    wnext.clear();
    // The block's rows cut to its length, so that one bounds check serves them all.
    let (len, i0) = (pos.len(), b * BLOCK);
    let own = &own[..len];
    let pair_sum = |q: usize| super::gather::pair_sum(list, force_of, slots, own[q], i0 + q);
    let (vel, omg, rot, wslot) = (&mut vel[..len], &mut omg[..len], &mut rot[..len], &mut wslot[..len]);
    let (mass, inv_mass) = (&mass[i0..i0 + len], &inv_mass[i0..i0 + len]);
    let (shape, principal, vrad) = (&shape[i0..i0 + len], &principal[i0..i0 + len], &vrad[i0..i0 + len]);
    for q in 0..len {
        let d = pair_sum(q);
        let gb = ShapedBody {
            placed: Placed {
                shape: &shape[q],
                centre: pos[q],
                q: rot[q].q,
            },
            vel: vel[q],
            omega: omg[q],
            mass: mass[q],
            radius: vrad[q],
        };
        // A grain with no wall history whose bounding sphere reaches no wall has no wall
        // contact and keeps none: its history is neither made nor read.
        let w = match walls {
            Some(cyl) if wslot[q] != NO_SLOT || shaped_wall_reach(&cyl, &env.wall, &gb.placed, ends) => {
                let mut wh = match wslot[q] {
                    NO_SLOT => WallHistory::default(),
                    s => wlast[s as usize],
                };
                let w = shaped_wall_forces(law_w, &cyl, &env.wall, &gb, ends, &mut wh, dt, None);
                wslot[q] = if wh.touching != 0 || wh.climb.is_carried() {
                    wnext.push(wh);
                    (wnext.len() - 1) as u32
                } else {
                    NO_SLOT
                };
                w
            }
            _ => {
                wslot[q] = NO_SLOT;
                None
            }
        };
        let wf: WallForces = w.unwrap_or_default();
        let m = mass[q];
        let force = d.p.f + wf.f + g_eff * m - vel[q] * (m * env.drag);
        let mut torque = d.p.tq + wf.torque;
        let v0 = vel[q];
        let w0 = omg[q];
        // The turning frame: its terms on the velocity as for a sphere; on the spin
        // the Euler torque -I alpha e_z (its gyroscopic companion, which does no
        // work, is left out: the frame turns at the structure's tilt rate, slowly).
        let v1 = if rot_frame.is_turning() {
            let bpos = rot_frame.at(pos[q]);
            let (v1, _) = rot_frame.kick(v0, V3::zeros(), force * inv_mass[q] + bpos, V3::zeros(), dt);
            t.frame_work += bpos.dot(&((v0 + v1) * 0.5)) * m * dt;
            v1
        } else {
            v0 + force * (dt * inv_mass[q])
        };
        let euler = if rot_frame.accel != 0.0 {
            -(rot[q].inertia_tensor(principal[q]) * V3::z()) * rot_frame.accel
        } else {
            V3::zeros()
        };
        torque += euler;
        rot[q].kick(torque, dt);
        let w1 = rot[q].omega(principal[q]);
        let vm = (v0 + v1) * 0.5;
        let wm = (w0 + w1) * 0.5;
        t.frame_work += euler.dot(&wm) * dt;
        t.mass_moment += pos[q] * m;
        t.grain_grain.damp_normal += (d.p.d_n.dot(&vm) + d.d_ntq.dot(&wm)) * dt;
        t.grain_grain.damp_tangential += (d.p.d_t.dot(&vm) + d.p.d_tq.dot(&wm)) * dt;
        t.grain_grain.damp_rolling += d.p.d_r.dot(&wm) * dt;
        t.frame_work -= env.frame_accel.dot(&vm) * m * dt;
        if w.is_some() {
            super::gather::book_wall(&wf, vm, wm, dt, &mut t);
        }
        vel[q] = v1;
        pos[q] += v1 * half;
    }
    // Second half of the torque-free rotation, the block's grains four at a time
    // once their kicks are in; the spin the next step reads; the kinetic energy.
    super::rotation::Rotation::free_each(rot, principal, half);
    for q in 0..len {
        omg[q] = rot[q].omega(principal[q]);
        t.kinetic += 0.5 * mass[q] * vel[q].norm_squared() + rot[q].energy(principal[q]);
    }
    t
}

// shaped_gather_block_here: shaped_gather_block in the build for this CPU (super::cpu).
super::cpu::compile_for_v3!(fn shaped_gather_block_here = shaped_gather_block<L: ContactLaw>(ctx: &ShapedGatherCtx<L>, b: usize, row: ShapedRow) -> StepTotals);
