//! Stage 4 of a DEM step, per grain: gather the pair forces (its own side summed by the pair
//! stage, the partner side from the slots), add the wall contacts, kick velocity and spin over
//! the step (with the turning frame's terms), drift the second half, and book the work of the
//! dashpots and of the frame. Forces in N, torques in N m, work in J.

use super::contact::ContactLaw;
use super::neighbours::{BLOCK, NeighbourList};
use super::walls::{self, CylinderWalls, WallForces, WallHistory};
use super::{Dem, Grains, NO_SLOT, OwnSum, Slot, StepEnv, StepTotals, refill, sum_totals};
use crate::V3;
use rayon::prelude::*;

/// One block of grains' moving state, the indices of their wall histories, the block's wall
/// histories of the last step and the list this step fills.
type Block<'a> = (
    usize,
    (
        (((&'a mut [V3], &'a mut [V3]), &'a mut [V3]), &'a mut [OwnSum]),
        (&'a mut [u32], (&'a [WallHistory], &'a mut Vec<WallHistory>)),
    ),
);

/// What the gather loop reads besides the block it moves.
struct GatherCtx<'a, L> {
    env: &'a StepEnv,
    g_eff: V3,
    list: &'a NeighbourList,
    slots: &'a [Vec<Slot>],
    slot_of: &'a [u32],
    walls: Option<CylinderWalls>,
    law_w: &'a L,
    period: Option<f64>,
    /// The grains' fixed properties (m, kg, kg m^2, 1/kg, 1/(kg m^2)).
    radius: &'a [f64],
    mass: &'a [f64],
    inertia: &'a [f64],
    inv_mass: &'a [f64],
    inv_inertia: &'a [f64],
}

/// Grain i's fixed properties.
#[derive(Clone, Copy)]
struct Props {
    radius: f64,
    mass: f64,
    inertia: f64,
    inv_mass: f64,
    inv_inertia: f64,
}

impl<L: ContactLaw> GatherCtx<'_, L> {
    /// New velocity and spin after the step under `force` and `torque`; in a turning frame with
    /// the Euler, centrifugal and Coriolis terms, whose work goes to `t.frame_work`.
    #[inline(always)]
    fn kick(&self, p: &Props, pos: V3, v0: V3, w0: V3, force: V3, torque: V3, t: &mut StepTotals) -> (V3, V3) {
        let (rot, dt) = (&self.env.rotation, self.env.dt);
        if rot.is_turning() {
            let b = rot.at(pos);
            let k = rot.kick(v0, w0, force * p.inv_mass + b, torque * p.inv_inertia, dt);
            let (vm, wm) = ((v0 + k.0) * 0.5, (w0 + k.1) * 0.5);
            t.frame_work += (b.dot(&vm) * p.mass - rot.accel * wm.z * p.inertia) * dt;
            k
        } else {
            (
                v0 + force * (dt * p.inv_mass),
                w0 + torque * (dt * p.inv_inertia),
            )
        }
    }

    /// Books grain i's step: the dashpots' work at the mean velocity and spin (vm, wm), the
    /// frame's uniform work, its mass moment and kinetic energy.
    #[inline(always)]
    fn book(&self, p: &Props, pos: V3, d: &OwnSum, vm: V3, wm: V3, t: &mut StepTotals) {
        let dt = self.env.dt;
        t.mass_moment += pos * p.mass;
        t.grain_grain.damp_normal += d.d_n.dot(&vm) * dt;
        t.grain_grain.damp_tangential += (d.d_t.dot(&vm) + d.d_tq.dot(&wm)) * dt;
        t.grain_grain.damp_rolling += d.d_r.dot(&wm) * dt;
        t.frame_work -= self.env.frame_accel.dot(&vm) * p.mass * dt;
    }

}

/// Grain i's pair forces with their dashpot parts: its own sum `o`, less the slot of every
/// contact that names it as partner, in the list's fixed order. The sphere and the shaped
/// stages share it, each with its own parts.
#[inline(always)]
pub(super) fn pair_sum<P>(list: &NeighbourList, slot_of: &[u32], slots: &[Vec<P>], mut o: P, i: usize) -> P
where
    P: Copy + for<'a> std::ops::SubAssign<&'a P>,
{
    for &k in list.rev_of(i) {
        let s = slot_of[k as usize];
        if s == NO_SLOT {
            continue;
        }
        o -= &slots[list.block_of_pair(k)][s as usize];
    }
    o
}

/// Books the wall side of a grain's step of `dt` (s) at mean velocity `vm` and spin `wm`, for
/// a grain that touches a wall.
#[inline(always)]
pub(super) fn book_wall(w: &WallForces, vm: V3, wm: V3, dt: f64, t: &mut StepTotals) {
    t.grain_wall.damp_rolling += w.damp_r.dot(&wm) * dt;
    t.wall_damp_rolling_torque_z += w.damp_r_on_wall_z;
    t.grain_wall.damp_normal += (w.damp_n.dot(&vm) + w.damp_n_torque.dot(&wm)) * dt;
    t.grain_wall.damp_tangential += (w.damp_t.dot(&vm) + w.damp_torque.dot(&wm)) * dt;
    t.grain_wall.spring.add(&w.spring);
    t.grain_wall.loss.add(&w.loss);
    t.wall_damp_force.add(&w.damp_on_wall);
    t.wall_damp_torque_z.add(&w.damp_torque_on_wall);
    t.wall_force += w.on_wall;
    t.wall_torque_z += w.torque_on_wall;
    t.wall_contacts += w.touches_cylinder as usize;
}

impl<L: ContactLaw> Dem<L> {
    /// The pair and gather stages on one thread, fused block by block: block b's pairs, then
    /// block b's gather while what its pairs wrote is in cache, as for a shaped charge
    /// ([`Dem::pairs_and_gather_shaped`], which says why it is sound). The results are those
    /// of [`Dem::pair_stage`] then [`Dem::gather_stage`], bit for bit. Returns the two
    /// stages' totals and the seconds spent in each.
    pub(super) fn pairs_and_gather(&mut self, env: &StepEnv) -> (StepTotals, StepTotals, f64, f64) {
        let n = self.grains.len();
        let nb = n.div_ceil(BLOCK);
        self.slots.resize_with(nb, Vec::new);
        self.hist.resize_with(nb, Vec::new);
        self.hist_next.resize_with(nb, Vec::new);
        self.wall_hist_next.resize_with(nb, Vec::new);
        self.own.resize(n, OwnSum::default());
        let period = self.period_z.unwrap_or(f64::INFINITY);
        let (mut pair_parts, mut gather_parts) = (Vec::with_capacity(nb), Vec::with_capacity(nb));
        let (mut pair_s, mut gather_s) = (0.0, 0.0);
        for b in 0..nb {
            let rows_b = b * BLOCK..((b + 1) * BLOCK).min(n);
            let t0 = std::time::Instant::now();
            {
                let list = &self.list;
                let ks = list.block_start[b] as usize..list.block_start[b + 1] as usize;
                let part: super::pairs::BlockPairs =
                    (&mut self.slot_of[ks], (self.hist[b].as_slice(), (&mut self.hist_next[b], &mut self.slots[b])));
                let ctx = super::pairs::PairCtx { grains: &self.grains, list, law: &self.law_gg, period, dt: env.dt };
                pair_parts.push(super::pairs::pair_block_here(&ctx, b, part, &mut self.own[rows_b.clone()]));
            }
            let t1 = std::time::Instant::now();
            {
                let (ctx, rows) = self.gather_split(env);
                let part: Block = (
                    b,
                    (
                        (
                            ((&mut rows.pos[rows_b.clone()], &mut rows.vel[rows_b.clone()]), &mut rows.omega[rows_b.clone()]),
                            &mut rows.own[rows_b.clone()],
                        ),
                        (&mut rows.wall_slot[rows_b], (rows.wall_last[b].as_slice(), &mut rows.wall_next[b])),
                    ),
                );
                gather_parts.push(gather_block_here(&ctx, part));
            }
            let t2 = std::time::Instant::now();
            pair_s += (t1 - t0).as_secs_f64();
            gather_s += (t2 - t1).as_secs_f64();
        }
        // This step's histories, of pairs and of walls, are the next step's last ones.
        std::mem::swap(&mut self.hist, &mut self.hist_next);
        std::mem::swap(&mut self.wall_hist, &mut self.wall_hist_next);
        (sum_totals(&pair_parts), sum_totals(&gather_parts), pair_s, gather_s)
    }

    /// Gathers, kicks and drifts every grain over `env.dt` (s) after the pair stage, the
    /// blocks in parallel: on one thread the step runs [`Dem::pairs_and_gather`].
    pub(super) fn gather_stage(&mut self, env: &StepEnv) -> StepTotals {
        let nb = self.grains.len().div_ceil(BLOCK);
        self.wall_hist_next.resize_with(nb, Vec::new);
        let (ctx, rows) = self.gather_split(env);
        let body = |part: Block| gather_block_here(&ctx, part);
        let walls = rows
            .wall_slot
            .chunks_mut(BLOCK)
            .zip(rows.wall_last.iter().map(|h| h.as_slice()).zip(rows.wall_next.iter_mut()));
        let (pos, vel, omega, own) = (rows.pos, rows.vel, rows.omega, rows.own);
        let walls: Vec<_> = walls.collect();
        let parts: Vec<StepTotals> = pos
            .par_chunks_mut(BLOCK)
            .zip(vel.par_chunks_mut(BLOCK))
            .zip(omega.par_chunks_mut(BLOCK))
            .zip(own.par_chunks_mut(BLOCK))
            .zip(walls.into_par_iter())
            .enumerate()
            .map(body)
            .collect();
        // This step's wall histories are the next step's last ones.
        std::mem::swap(&mut self.wall_hist, &mut self.wall_hist_next);
        sum_totals(&parts)
    }

    /// The gather's context over `env` and the rows it moves, split from the charge, for the
    /// two-stage path and the fused one alike.
    fn gather_split<'a>(&'a mut self, env: &'a StepEnv) -> (GatherCtx<'a, L>, GatherRows<'a>) {
        let Grains {
            pos,
            vel,
            omega,
            radius,
            mass,
            inertia,
            inv_mass,
            inv_inertia,
            shapes: _,
        } = &mut self.grains;
        let ctx = GatherCtx {
            env,
            g_eff: env.gravity - env.frame_accel,
            list: &self.list,
            slots: &self.slots,
            slot_of: &self.slot_of,
            walls: self.walls,
            law_w: &self.law_gw,
            period: self.period_z,
            radius,
            mass,
            inertia,
            inv_mass,
            inv_inertia,
        };
        let rows = GatherRows {
            pos,
            vel,
            omega,
            own: &mut self.own,
            wall_slot: &mut self.wall_slot,
            wall_last: &self.wall_hist,
            wall_next: &mut self.wall_hist_next,
        };
        (ctx, rows)
    }
}

/// What the gather moves: positions (m), velocities (m/s), spins (rad/s), the own sums it
/// adds the partners' slots to, each grain's wall slot, and the wall histories, last and next.
struct GatherRows<'a> {
    pos: &'a mut [V3],
    vel: &'a mut [V3],
    omega: &'a mut [V3],
    own: &'a mut [OwnSum],
    wall_slot: &'a mut [u32],
    wall_last: &'a [Vec<WallHistory>],
    wall_next: &'a mut [Vec<WallHistory>],
}

/// The gather stage's body for one block of grains: gather, walls, kick, second half drift.
#[inline(always)]
fn gather_block<L: ContactLaw>(ctx: &GatherCtx<L>, part: Block) -> StepTotals {
    let (b, ((((pos, vel), omg), own), (wslot, (wlast, wnext)))) = part;
    let env = ctx.env;
    let (dt, half) = (env.dt, 0.5 * env.dt);
    let mut t = StepTotals::default();
    refill(wnext, wlast.len());
    // The block's pair sums first, in place of the own sums they start from: a loop of loads
    // alone, so the reads of many grains' partner slots (scattered over the other blocks) are
    // in flight together rather than one grain's at a time.
    for (q, o) in own.iter_mut().enumerate() {
        *o = pair_sum(ctx.list, ctx.slot_of, ctx.slots, *o, b * BLOCK + q);
    }
    for q in 0..pos.len() {
        let i = b * BLOCK + q;
        let p = Props {
            radius: ctx.radius[i],
            mass: ctx.mass[i],
            inertia: ctx.inertia[i],
            inv_mass: ctx.inv_mass[i],
            inv_inertia: ctx.inv_inertia[i],
        };
        let d = &own[q];
        // A grain goes on from its wall history of the last step, or from none.
        let mut wh = match wslot[q] {
            NO_SLOT => WallHistory::default(),
            s => wlast[s as usize],
        };
        let w = match &ctx.walls {
            Some(cyl) => walls::wall_contacts(
                cyl,
                &env.wall,
                ctx.law_w,
                pos[q],
                vel[q],
                omg[q],
                p.radius,
                p.mass,
                dt,
                ctx.period.is_none(),
                &mut wh,
            ),
            None => None,
        };
        // Kept only while it touches a wall: a released history is the default.
        wslot[q] = if wh.touching != 0 {
            wnext.push(wh);
            (wnext.len() - 1) as u32
        } else {
            NO_SLOT
        };
        let (wf, wt) = w.as_ref().map_or((V3::zeros(), V3::zeros()), |w| (w.f, w.torque));
        let force = d.f + wf + ctx.g_eff * p.mass - vel[q] * (p.mass * env.drag);
        let torque = d.tq + wt;
        let (v0, w0) = (vel[q], omg[q]);
        let (v1, w1) = ctx.kick(&p, pos[q], v0, w0, force, torque, &mut t);
        let vm = (v0 + v1) * 0.5;
        let wm = (w0 + w1) * 0.5;
        ctx.book(&p, pos[q], d, vm, wm, &mut t);
        if let Some(w) = &w {
            book_wall(w, vm, wm, dt, &mut t);
        }
        t.kinetic += 0.5 * (p.mass * v1.norm_squared() + p.inertia * w1.norm_squared());
        vel[q] = v1;
        omg[q] = w1;
        pos[q] += v1 * half;
    }
    t
}

// gather_block_here: gather_block in the build for this CPU (super::cpu).
super::cpu::compile_for_v3!(fn gather_block_here = gather_block<L: ContactLaw>(ctx: &GatherCtx<L>, part: Block) -> StepTotals);
