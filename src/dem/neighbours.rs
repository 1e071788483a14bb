//! Verlet neighbour list with a skin, built from a uniform cell grid.
//!
//! Cost is linear in the grain count: grains are binned in cells no smaller than the largest
//! cut-off, and each grain scans its 27 surrounding cells. The list is a half list (j > i),
//! sorted by j for each i, plus its transpose (for each j, the pairs naming it), so forces can be
//! written once per pair and gathered per grain in a fixed order: the result is bit-identical
//! for any thread count. Lengths in m.

use crate::V3;
use rayon::prelude::*;

/// Pairs per entry of [`NeighbourList::chunk_block`]: far fewer than a block's (about a
/// thousand), so the lookup lands on the owning block or just before it.
const CHUNK: u32 = 64;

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
    /// First pair of each block of `BLOCK` grains, and the pair count last: the pairs of block b
    /// are `block_start[b]..block_start[b + 1]`. Not saved: a restored solver rebuilds its
    /// list before its first pair stage.
    #[serde(skip)]
    pub block_start: Vec<u32>,
    /// The block owning pair `c * CHUNK` for each chunk of `CHUNK` pairs: the gather finds a
    /// pair's block from it in a step or two, where a search over `block_start` took a dozen
    /// unpredictable branches. Not saved, as `block_start`.
    #[serde(skip)]
    pub chunk_block: Vec<u32>,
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

    /// The block of grains that owns pair `k`: the one whose pairs, `block_start[b]..
    /// block_start[b + 1]`, hold it.
    #[inline]
    pub fn block_of_pair(&self, k: u32) -> usize {
        let mut b = self.chunk_block[(k / CHUNK) as usize] as usize;
        while self.block_start[b + 1] <= k {
            b += 1;
        }
        b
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
        let grid = Grid::new(pos, 2.0 * r_max + skin, period_z);
        let bins = Bins::sort(&grid, pos);
        let blocks: Vec<(Vec<u32>, Vec<u32>)> = (0..n.div_ceil(BLOCK))
            .into_par_iter()
            .map(|b| {
                let mut counts = Vec::with_capacity(BLOCK);
                let mut out = Vec::with_capacity(BLOCK * 8);
                let mut cand: Vec<u32> = Vec::with_capacity(64);
                for i in b * BLOCK..((b + 1) * BLOCK).min(n) {
                    cand.clear();
                    grid.for_each_near(bins.cells[i], |cc| {
                        for &j in bins.of(cc) {
                            if (j as usize) > i && grid.within(pos, radius, skin, i, j as usize) {
                                cand.push(j);
                            }
                        }
                    });
                    // With fewer than 3 periodic cells a cell is met twice.
                    cand.sort_unstable();
                    cand.dedup();
                    counts.push(cand.len() as u32);
                    out.extend_from_slice(&cand);
                }
                (counts, out)
            })
            .collect();
        let (start, nbr) = concat(blocks, n);
        let (rev_start, rev_pair) = transpose(&nbr, n);
        let block_start: Vec<u32> = (0..n.div_ceil(BLOCK)).map(|b| start[b * BLOCK]).chain([start[n]]).collect();
        let chunk_block = chunk_blocks(&block_start);
        NeighbourList {
            chunk_block,
            block_start,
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

/// The cell grid over the grains' bounding box (the period along z when periodic), cells at
/// least the cut-off wide.
struct Grid {
    lo: V3,
    h: f64,
    dim: [usize; 3],
    period_z: Option<f64>,
}

impl Grid {
    fn new(pos: &[V3], cut: f64, period_z: Option<f64>) -> Self {
        let n = pos.len();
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
        Grid { lo, h, dim, period_z }
    }

    fn cells(&self) -> usize {
        self.dim[0] * self.dim[1] * self.dim[2]
    }

    fn cell_of(&self, p: &V3) -> usize {
        let dim = self.dim;
        let mut c = [0usize; 3];
        for a in 0..3 {
            let h_a = match self.period_z {
                Some(l) if a == 2 => l / dim[2] as f64,
                _ => self.h,
            };
            let k = ((p[a] - self.lo[a]) / h_a).floor();
            c[a] = (k.max(0.0) as usize).min(dim[a] - 1);
        }
        (c[2] * dim[1] + c[1]) * dim[0] + c[0]
    }

    /// Calls `f` with cell `c` and each of its neighbours inside the grid (wrapped along a
    /// period), in a fixed order.
    fn for_each_near(&self, c: usize, mut f: impl FnMut(usize)) {
        let dim = self.dim;
        let cx = (c % dim[0]) as isize;
        let cy = ((c / dim[0]) % dim[1]) as isize;
        let cz = (c / (dim[0] * dim[1])) as isize;
        for dz in -1isize..=1 {
            let mut z = cz + dz;
            if self.period_z.is_some() {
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
                    f(((z as usize * dim[1]) + y as usize) * dim[0] + x as usize);
                }
            }
        }
    }

    /// Whether grains i and j are closer than their radii plus the skin (minimum image along
    /// a period).
    fn within(&self, pos: &[V3], radius: &[f64], skin: f64, i: usize, j: usize) -> bool {
        let mut d = pos[i] - pos[j];
        if let Some(l) = self.period_z {
            d.z = super::min_image(d.z, l);
        }
        let r = radius[i] + radius[j] + skin;
        d.norm_squared() < r * r
    }
}

/// Grains sorted by cell (a counting sort: within a cell grains stay in index order).
struct Bins {
    cells: Vec<usize>,
    start: Vec<u32>,
    sorted: Vec<u32>,
}

impl Bins {
    fn sort(grid: &Grid, pos: &[V3]) -> Self {
        let ncell = grid.cells();
        let cells: Vec<usize> = pos.iter().map(|p| grid.cell_of(p)).collect();
        let (start, sorted) = counting_sort(&cells, ncell);
        Bins { cells, start, sorted }
    }

    fn of(&self, c: usize) -> &[u32] {
        &self.sorted[self.start[c] as usize..self.start[c + 1] as usize]
    }
}

/// Indices 0..keys.len() grouped by key in [0, buckets), each group in index order, with the
/// groups' offsets.
fn counting_sort(keys: &[usize], buckets: usize) -> (Vec<u32>, Vec<u32>) {
    let mut start = vec![0u32; buckets + 1];
    for &c in keys {
        start[c + 1] += 1;
    }
    for c in 0..buckets {
        start[c + 1] += start[c];
    }
    let mut fill = start.clone();
    let mut sorted = vec![0u32; keys.len()];
    for (i, &c) in keys.iter().enumerate() {
        sorted[fill[c] as usize] = i as u32;
        fill[c] += 1;
    }
    (start, sorted)
}

/// The per-block neighbour counts and lists joined into CSR offsets and partners.
fn concat(blocks: Vec<(Vec<u32>, Vec<u32>)>, n: usize) -> (Vec<u32>, Vec<u32>) {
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
    (start, nbr)
}

/// For each chunk of [`CHUNK`] pairs, the block owning its first pair (the last block that
/// starts at or before it; empty blocks start where the next does).
fn chunk_blocks(block_start: &[u32]) -> Vec<u32> {
    let pairs = *block_start.last().unwrap_or(&0);
    let mut b = 0usize;
    (0..pairs.div_ceil(CHUNK))
        .map(|c| {
            while block_start[b + 1] <= c * CHUNK {
                b += 1;
            }
            b as u32
        })
        .collect()
}

/// Transpose: pairs grouped by partner, in ascending pair order.
fn transpose(nbr: &[u32], n: usize) -> (Vec<u32>, Vec<u32>) {
    let keys: Vec<usize> = nbr.iter().map(|&j| j as usize).collect();
    counting_sort(&keys, n)
}
