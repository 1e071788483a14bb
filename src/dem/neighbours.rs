//! Verlet neighbour list with a skin, built from a uniform cell grid.
//!
//! Cost is linear in the grain count: grains are binned in cells no smaller than the largest
//! cut-off, and each grain scans its 27 surrounding cells. The list is a half list (j > i),
//! sorted by j for each i, plus its transpose (for each j, the pairs naming it), so forces can be
//! written once per pair and gathered per grain in a fixed order: the result is bit-identical
//! for any thread count. Lengths in m.

use crate::V3;
use rayon::prelude::*;

/// Grains per parallel block. Fixed, so that partial sums never depend on the thread count.
pub const BLOCK: usize = 256;

/// Half neighbour list in CSR form, with its transpose.
#[derive(Clone, Debug, Default, serde::Serialize, serde::Deserialize)]
pub struct NeighbourList {
    /// Pairs of grain i are `nbr[start[i]..start[i+1]]`, ascending.
    pub start: Vec<u32>,
    /// Partner j (> i) of each pair.
    pub nbr: Vec<u32>,
    /// Pairs naming grain j as partner are `rev_pair[rev_start[j]..rev_start[j+1]]`, ascending.
    pub rev_start: Vec<u32>,
    /// Pair indices into `nbr`.
    pub rev_pair: Vec<u32>,
    /// Grain positions at build time (m), for the displacement check.
    pub ref_pos: Vec<V3>,
    /// Reference frame origin at build time (m): displacements are measured relative to it,
    /// because a uniform translation of all grains changes no pair distance.
    pub ref_origin: V3,
    /// Number of builds so far.
    pub builds: u64,
}

impl NeighbourList {
    /// Range of pair indices owned by grain `i`.
    #[inline]
    pub fn pairs_of(&self, i: usize) -> std::ops::Range<usize> {
        self.start[i] as usize..self.start[i + 1] as usize
    }

    /// Pair indices in which grain `j` is the partner.
    #[inline]
    pub fn rev_of(&self, j: usize) -> &[u32] {
        &self.rev_pair[self.rev_start[j] as usize..self.rev_start[j + 1] as usize]
    }

    /// Builds the list for grains at `pos` with radii `radius` (m): pairs whose surface gap is
    /// below `skin` (m). `period_z` wraps the z axis with that period (m); positions must then
    /// lie in [0, period).
    pub fn build(pos: &[V3], radius: &[f64], skin: f64, period_z: Option<f64>, origin: V3) -> Self {
        let n = pos.len();
        let r_max = radius.iter().cloned().fold(0.0, f64::max);
        let cut = 2.0 * r_max + skin;
        let mut lo = V3::repeat(f64::INFINITY);
        let mut hi = V3::repeat(f64::NEG_INFINITY);
        for p in pos {
            lo = lo.inf(p);
            hi = hi.sup(p);
        }
        if n == 0 {
            lo = V3::zeros();
            hi = V3::zeros();
        }
        if let Some(l) = period_z {
            lo.z = 0.0;
            hi.z = l;
        }
        // Cell size: at least the cut-off; grown if a stray grain would make the grid huge.
        let mut h = cut.max(1e-12);
        let dims = |h: f64| -> [usize; 3] {
            let mut d = [0usize; 3];
            for a in 0..3 {
                d[a] = (((hi[a] - lo[a]) / h).floor() as usize + 1).max(1);
            }
            if let Some(l) = period_z {
                d[2] = ((l / h).floor() as usize).max(1);
            }
            d
        };
        let mut dim = dims(h);
        while (dim[0] * dim[1] * dim[2]) > 8 * n + 4096 {
            h *= 1.5;
            dim = dims(h);
        }
        let cell_of = |p: &V3| -> usize {
            let mut c = [0usize; 3];
            for a in 0..3 {
                let h_a = match period_z {
                    Some(l) if a == 2 => l / dim[2] as f64,
                    _ => h,
                };
                let k = ((p[a] - lo[a]) / h_a).floor();
                c[a] = (k.max(0.0) as usize).min(dim[a] - 1);
            }
            (c[2] * dim[1] + c[1]) * dim[0] + c[0]
        };
        // Counting sort of grains by cell: within a cell grains stay in index order.
        let ncell = dim[0] * dim[1] * dim[2];
        let cells: Vec<usize> = pos.iter().map(cell_of).collect();
        let mut cell_start = vec![0u32; ncell + 1];
        for &c in &cells {
            cell_start[c + 1] += 1;
        }
        for c in 0..ncell {
            cell_start[c + 1] += cell_start[c];
        }
        let mut fill = cell_start.clone();
        let mut sorted = vec![0u32; n];
        for (i, &c) in cells.iter().enumerate() {
            sorted[fill[c] as usize] = i as u32;
            fill[c] += 1;
        }
        let periodic = period_z.is_some();
        let pz = period_z.unwrap_or(0.0);
        let blocks: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let mut counts = Vec::with_capacity(BLOCK);
                let mut out = Vec::with_capacity(BLOCK * 8);
                let mut cand: Vec<u32> = Vec::with_capacity(64);
                for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    let c = cells[i];
                    let cx = (c % dim[0]) as isize;
                    let cy = ((c / dim[0]) % dim[1]) as isize;
                    let cz = (c / (dim[0] * dim[1])) as isize;
                    cand.clear();
                    for dz in -1isize..=1 {
                        let mut z = cz + dz;
                        if periodic {
                            // With fewer than 3 cells a cell is met twice; dedup below.
                            z = z.rem_euclid(dim[2] as isize);
                        } else if z < 0 || z >= dim[2] as isize {
                            continue;
                        }
                        for dy in -1isize..=1 {
                            let y = cy + dy;
                            if y < 0 || y >= dim[1] as isize {
                                continue;
                            }
                            for dx in -1isize..=1 {
                                let x = cx + dx;
                                if x < 0 || x >= dim[0] as isize {
                                    continue;
                                }
                                let cc = ((z as usize * dim[1]) + y as usize) * dim[0] + x as usize;
                                for &j in
                                    &sorted[cell_start[cc] as usize..cell_start[cc + 1] as usize]
                                {
                                    if (j as usize) <= i {
                                        continue;
                                    }
                                    let mut d = pos[i] - pos[j as usize];
                                    if periodic {
                                        d.z = super::min_image(d.z, pz);
                                    }
                                    let r = radius[i] + radius[j as usize] + skin;
                                    if d.norm_squared() < r * r {
                                        cand.push(j);
                                    }
                                }
                            }
                        }
                    }
                    cand.sort_unstable();
                    cand.dedup();
                    counts.push(cand.len() as u32);
                    out.extend_from_slice(&cand);
                }
                (counts, out)
            })
            .collect();
        let mut start = Vec::with_capacity(n + 1);
        start.push(0u32);
        let total: usize = blocks.iter().map(|b| b.1.len()).sum();
        let mut nbr = Vec::with_capacity(total);
        for (counts, out) in blocks {
            for c in counts {
                let last = *start.last().unwrap();
                start.push(last + c);
            }
            nbr.extend_from_slice(&out);
        }
        // Transpose: pairs grouped by partner, in ascending pair order.
        let mut rev_start = vec![0u32; n + 1];
        for &j in &nbr {
            rev_start[j as usize + 1] += 1;
        }
        for j in 0..n {
            rev_start[j + 1] += rev_start[j];
        }
        let mut fill = rev_start.clone();
        let mut rev_pair = vec![0u32; nbr.len()];
        for (k, &j) in nbr.iter().enumerate() {
            rev_pair[fill[j as usize] as usize] = k as u32;
            fill[j as usize] += 1;
        }
        NeighbourList {
            start,
            nbr,
            rev_start,
            rev_pair,
            ref_pos: pos.to_vec(),
            ref_origin: origin,
            builds: 0,
        }
    }

    /// Index of the pair (i, j) in this list, if present.
    #[inline]
    pub fn find(&self, i: usize, j: u32) -> Option<usize> {
        let r = self.pairs_of(i);
        self.nbr[r.clone()]
            .binary_search(&j)
            .ok()
            .map(|k| r.start + k)
    }
}
