//! Stage 3 of a DEM step: the grain-grain pair forces. Each block of grains owns the pairs
//! listed from its grains (j > i), so blocks run in parallel without sharing a write: a pair in
//! contact writes its forces to a slot, grain i's side is summed here in pair order
//! ([`OwnSum`]), and the gather stage adds the partner's side from the slots. Only pairs in
//! contact (a sixth of the listed ones in a settled bed) get a slot, in their block's own slot
//! list, in pair order: nothing depends on the thread count. The contacts a block finds are
//! held in columns ([`ContactColumns`]) and go through the law four at a time, in vector
//! registers, with the same bits as one at a time (see `super::lanes`); their forces are then
//! booked in the order found. Forces in N, torques in N m.

use super::contact::{COLUMN, ContactColumns, ContactForce, ContactHistory, ContactLaw};
use super::narrow::{self, Contact};
use super::neighbours::{BLOCK, NeighbourList};
use super::{Dem, Grains, NO_SLOT, OwnSum, Slot, StepTotals, min_image, refill, sum_totals};
use crate::V3;
use rayon::prelude::*;

/// One block's share of the pair arrays: the slot indices of its listed pairs, the histories
/// of its contacts at the last step and the lists this step fills (histories, slots).
pub(super) type BlockPairs<'a> = (
    &'a mut [u32],
    (&'a [ContactHistory], (&'a mut Vec<ContactHistory>, &'a mut Vec<Slot>)),
);

/// Splits a list beside the listed pairs (slot indices, marks) into the k-ranges owned by
/// each block of `n` grains.
pub(super) fn split_by_block<'a, T>(list: &NeighbourList, n: usize, mut slot_of: &'a mut [T]) -> Vec<&'a mut [T]> {
    let nb = n.div_ceil(BLOCK);
    let mut out = Vec::with_capacity(nb);
    for b in 0..nb {
        let len = (list.block_start[b + 1] - list.block_start[b]) as usize;
        let (s, s2) = slot_of.split_at_mut(len);
        out.push(s);
        slot_of = s2;
    }
    out
}

/// Grain i as its pairs read it.
#[derive(Clone, Copy)]
struct Body {
    pos: V3,
    vel: V3,
    omega: V3,
    radius: f64,
    mass: f64,
}

/// What the pair loop needs besides the pair itself.
pub(super) struct PairCtx<'a, L> {
    pub grains: &'a Grains,
    pub list: &'a NeighbourList,
    pub law: &'a L,
    /// Period along z (m); infinite when not periodic, so the minimum image is a no-op and
    /// the hot loop has no option to test.
    pub period: f64,
    pub dt: f64,
}

impl<L: ContactLaw> PairCtx<'_, L> {
    /// Geometry of the pair (i, j): the narrow phase on the nearest periodic image.
    #[inline(always)]
    fn contact(&self, bi: &Body, j: usize) -> Option<Contact> {
        let g = self.grains;
        let mut d = bi.pos - g.pos[j];
        d.z = min_image(d.z, self.period);
        let d2 = d.norm_squared();
        // Apart for five listed pairs in six: test before the partner's mass is loaded.
        let rj = g.radius[j];
        let rs = bi.radius + rj;
        if d2 >= rs * rs {
            return None;
        }
        narrow::sphere_sphere(d, d2, bi.radius, rj, bi.mass, g.mass[j])
    }

    /// A touching pair's forces from the law into a new slot, grain i's side into `own`, the
    /// spring and the cap losses into the books.
    #[inline(always)]
    fn book_force(
        &self,
        f: &ContactForce,
        nrm: V3,
        arms: (f64, f64),
        slots: &mut Vec<Slot>,
        own: &mut OwnSum,
        t: &mut StepTotals,
    ) {
        let (arm_i, arm_j) = arms;
        let force = nrm * f.f_n + f.f_t;
        let (cross_t, cross_d) = (nrm.cross(&f.f_t), nrm.cross(&f.f_t_damp));
        let d_n = nrm * f.f_n_damp;
        slots.push(Slot {
            f: force,
            tq: f.m_r + cross_t * arm_j,
            d_n,
            d_t: f.f_t_damp,
            d_tq: cross_d * arm_j,
            d_r: f.m_r_damp,
        });
        t.grain_grain.spring.add(&f.spring);
        t.grain_grain.loss.add(&f.loss);
        t.gg_contacts += 1;
        own.f += force;
        own.tq += f.m_r - cross_t * arm_i;
        own.d_n += d_n;
        own.d_t += f.f_t_damp;
        own.d_tq -= cross_d * arm_i;
        own.d_r += f.m_r_damp;
    }
}

/// Contacts a block found and the law has not yet seen, packed in columns so that it takes
/// them four at a time, and whose they are (grain i in the block, the lever arms of i
/// and j).
struct Pending {
    cols: ContactColumns,
    who: [(u32, f64, f64); COLUMN],
}

impl Pending {
    fn new(dt: f64) -> Self {
        Pending {
            cols: ContactColumns::new(dt),
            who: [(0, 0.0, 0.0); COLUMN],
        }
    }

    /// The law on every held contact, then each contact's forces into its slot and its
    /// grain's own sum, and its history into `hist`, in the order found.
    #[inline(always)]
    fn flush<L: ContactLaw>(
        &mut self,
        ctx: &PairCtx<L>,
        hist: &mut Vec<ContactHistory>,
        slots: &mut Vec<Slot>,
        own: &mut [OwnSum],
        t: &mut StepTotals,
    ) {
        let c = &mut self.cols;
        ctx.law.force_columns(c);
        for k in 0..c.len() {
            let (i, arm_i, arm_j) = self.who[k];
            ctx.book_force(&c.force(k), c.normal(k), (arm_i, arm_j), slots, &mut own[i as usize], t);
            hist.push(c.history(k));
        }
        c.clear();
    }
}

impl<L: ContactLaw> Dem<L> {
    /// Pair forces of every listed pair over a step of `dt` (s); grain i's own side into
    /// `self.own`, both sides of each contact into its slot (`self.slot_of[k]` names it).
    /// The blocks in parallel: on one thread the step runs [`Dem::pairs_and_gather`].
    pub(super) fn pair_stage(&mut self, dt: f64) -> StepTotals {
        let n = self.grains.len();
        let nb = n.div_ceil(BLOCK);
        let list = &self.list;
        self.slots.resize_with(nb, Vec::new);
        self.hist_next.resize_with(nb, Vec::new);
        let blocks: Vec<BlockPairs> = split_by_block(list, n, &mut self.slot_of)
            .into_iter()
            .zip(self.hist.iter().map(|h| h.as_slice()).zip(self.hist_next.iter_mut().zip(self.slots.iter_mut())))
            .collect();
        let ctx = PairCtx {
            grains: &self.grains,
            list,
            law: &self.law_gg,
            period: self.period_z.unwrap_or(f64::INFINITY),
            dt,
        };
        self.own.resize(n, OwnSum::default());
        let owns: Vec<&mut [OwnSum]> = self.own.chunks_mut(BLOCK).collect();
        let body = |(b, (part, own)): (usize, (BlockPairs, &mut [OwnSum]))| pair_block_here(&ctx, b, part, own);
        let parts: Vec<StepTotals> = blocks.into_par_iter().zip(owns.into_par_iter()).enumerate().map(body).collect();
        // This step's histories are the next step's last ones.
        std::mem::swap(&mut self.hist, &mut self.hist_next);
        sum_totals(&parts)
    }
}

/// The pair stage's body for block `b`: its pairs' forces into its slots, each grain's own
/// side into `own`, the slot indices and histories for the next step. Contacts are found
/// first and held ([`Pending`]), then go through the law together.
#[inline(always)]
fn pair_block<L: ContactLaw>(ctx: &PairCtx<L>, b: usize, part: BlockPairs, own: &mut [OwnSum]) -> StepTotals {
    let (slot_of, (last, (hist, slots))) = part;
    let n = ctx.grains.len();
    let g = ctx.grains;
    let mut t = StepTotals::default();
    let k0 = ctx.list.block_start[b] as usize;
    refill(hist, last.len());
    refill(slots, last.len());
    own.fill(OwnSum::default());
    let mut held = Pending::new(ctx.dt);
    for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
        let bi = Body {
            pos: g.pos[i],
            vel: g.vel[i],
            omega: g.omega[i],
            radius: g.radius[i],
            mass: g.mass[i],
        };
        // The pairs of i as slices walked together: no index arithmetic or bounds
        // check per pair but the partner's own.
        let r = ctx.list.pairs_of(i);
        let (a, z) = (r.start - k0, r.end - k0);
        for (&j, s) in ctx.list.nbr[r].iter().zip(&mut slot_of[a..z]) {
            let j = j as usize;
            match ctx.contact(&bi, j) {
                Some(c) => {
                    if held.cols.is_full() {
                        held.flush(ctx, hist, slots, own, &mut t);
                    }
                    let q = held.cols.len();
                    // A contact goes on from its history of the last step, or starts
                    // from none.
                    let h = match *s {
                        NO_SLOT => ContactHistory::default(),
                        k => last[k as usize],
                    };
                    held.cols.push(&c.between_bodies(bi.vel, g.vel[j], bi.omega, g.omega[j], ctx.dt), &h);
                    held.who[q] = ((i - b * BLOCK) as u32, c.arm_i, c.arm_j);
                    *s = (hist.len() + q) as u32;
                }
                // Apart: the spring history ends with the contact.
                None => *s = NO_SLOT,
            }
        }
    }
    held.flush(ctx, hist, slots, own, &mut t);
    t
}

// pair_block_here: pair_block in the build for this CPU (super::cpu).
super::cpu::compile_for_v3!(pub(super) fn pair_block_here = pair_block<L: ContactLaw>(ctx: &PairCtx<L>, b: usize, part: BlockPairs, own: &mut [OwnSum]) -> StepTotals);
