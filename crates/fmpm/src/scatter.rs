//! Deterministic parallel scatter from particles to nodes.
//!
//! Particles are grouped by tile: blocks of [`TILE_X`] cells along x (in 2D, on grids tall
//! enough, the whole grid: `spans_x`) and [`TILE`] along the other axes. The tiles are
//! long in x because particles are generated, and so stored, with x
//! running fastest: a long tile's particles are a few long runs of consecutive particles, so
//! a scatter in tile order reads the particle arrays almost in memory order (32-cell tiles
//! made the 2D scatters and strain passes 15% faster than 4×4 tiles). A particle touches nodes
//! from one node before its cell to two after it, so two particles whose tiles are two tiles
//! apart on some axis never share a node. Tiles are coloured by the parity of their index on
//! each axis (2^D colours); the colours run one after another and the tiles of one colour run
//! in parallel, each tile's particles in particle order. Every node therefore receives its
//! contributions in an order fixed by the particle positions alone: results are bit-identical
//! for any thread count.

use crate::dim::Dim;
use crate::grid::RegularGrid;
use rayon::prelude::*;
use std::marker::PhantomData;

/// Tile width in cells along y and z. Any width of at least 3 keeps same-coloured tiles
/// node-disjoint for supports of up to four nodes per axis (Classic, uGIMP, B2SPLINE, B2GIMP).
pub const TILE: usize = 4;

/// Tile width in cells along x (16 to 128 measured alike; 32 leaves many tiles per colour
/// for the threads), where the tiles do not span the grid (`spans_x`).
pub const TILE_X: usize = 32;

/// Tiles per colour along y from which 2D tiles span the whole grid along x.
pub const MIN_STRIPS_PER_COLOUR: usize = 16;

/// True when the tiles of `grid` span it along x.
///
/// In 2D the tiles span the grid along x (strips of [`TILE`] cell rows) once that leaves at
/// least [`MIN_STRIPS_PER_COLOUR`] tiles per colour: a strip's particles are then a few runs
/// in memory order, where a 32 × 4 tile's are eight interleaved runs of a few dozen particles
/// each, too short for the hardware prefetchers (2D mass and force scatters −13% and −19%,
/// FLIP step −3 to −6%, FMPM(4) −10%, measured side by side). 3D tiles keep [`TILE_X`]:
/// strips there measured the same on one thread and 3% slower on two (fewer tiles per
/// colour).
fn spans_x<D: Dim>(grid: &RegularGrid<D>) -> bool {
    D::N == 2 && grid.cells[1].div_ceil(TILE).div_ceil(2) >= MIN_STRIPS_PER_COLOUR
}

/// Index along axis `a` of the tile holding cell index `i` (divisions by constants: the key
/// of every particle is formed every step).
#[inline(always)]
fn tile_index(a: usize, i: usize, spans_x: bool) -> usize {
    match (a, spans_x) {
        (0, true) => 0,
        (0, false) => i / TILE_X,
        _ => i / TILE,
    }
}

/// How many visits ahead [`ScatterPlan::for_each_prefetching`] asks for a particle's data,
/// on grids whose tiles do not span x (8, 16, 32 and 64 tried on the 3D FMPM particle pass;
/// 16 best). Side by side over two sittings: 3D mass scatter −7 to −17%, force scatter −19 to
/// −33%, FMPM particle pass −5 to −20%. Strips, whose particles are long runs in memory
/// order, gain nothing from it (2D FMPM(4) +4%) and visit without it.
pub const PREFETCH_AHEAD: usize = 16;

/// Particle counts below which [`ScatterPlan::for_each`] runs on one thread.
pub const SERIAL_BELOW: usize = 16_384;

/// Particles grouped by colour and tile, rebuilt every step after the cells change.
#[derive(Debug, Clone, Default)]
pub struct ScatterPlan {
    /// Particle indices, sorted by (colour, tile, particle).
    order: Vec<u32>,
    /// For each colour, the ranges of `order` that make up its tiles.
    tiles: Vec<Vec<(u32, u32)>>,
    /// Scratch: tile key of each particle.
    key: Vec<u32>,
    /// Start of each key's range in `order` (one more entry than keys).
    count: Vec<u32>,
    /// Scratch: per chunk of particles, the particles per key, then the next free slot.
    chunk_count: Vec<u32>,
    /// Tiles per axis.
    tiles_per_axis: [usize; 3],
    /// True when `order` and `tiles` hold the tiled grouping of `key`.
    tiled: bool,
    /// Visits ahead at which [`ScatterPlan::for_each_prefetching`] prefetches (0: never).
    prefetch_ahead: usize,
}

impl ScatterPlan {
    /// Groups the particles by tile from their cells (0-based cell numbers), or keeps the
    /// grouping when no particle changed tiles since the last call. With `serial`
    /// (shape families whose support is not bounded to one node before and two after the
    /// particle's cell, such as CPDI's deformed domains) all particles form one tile, visited
    /// in particle order.
    pub fn build<D: Dim>(&mut self, grid: &RegularGrid<D>, cells: &[u32], serial: bool) {
        if serial {
            self.tiled = false;
            self.prefetch_ahead = 0;
            self.order.clear();
            self.order.extend(0..cells.len() as u32);
            self.tiles.clear();
            self.tiles.push(vec![(0, cells.len() as u32)]);
            return;
        }
        let colours = 1usize << D::N;
        let spans_x = spans_x(grid);
        self.prefetch_ahead = if spans_x { 0 } else { PREFETCH_AHEAD };
        let mut per_axis = [1usize; 3];
        for (a, n) in per_axis.iter_mut().enumerate().take(D::N) {
            *n = tile_index(a, grid.cells[a] - 1, spans_x) + 1;
        }
        let same_tiling = self.tiles_per_axis == per_axis;
        self.tiles_per_axis = per_axis;
        // Key = colour · (tiles per colour) + tile index within the colour, so that sorting by
        // key groups by colour, then by tile.
        let half = per_axis.map(|n| n.div_ceil(2));
        let per_colour: usize = half.iter().product();
        let keys = colours * per_colour;
        let same_count = self.key.len() == cells.len();
        self.key.resize(cells.len(), 0);
        let changed = self
            .key
            .par_iter_mut()
            .zip(cells.par_iter())
            .with_min_len(4096)
            .map(|(k, &c)| {
                let idx = grid.cell_indices(c as usize);
                let (mut colour, mut within, mut stride) = (0usize, 0usize, 1usize);
                for a in 0..D::N {
                    let t = tile_index(a, idx[a], spans_x);
                    colour |= (t & 1) << a;
                    within += (t / 2) * stride;
                    stride *= half[a];
                }
                let new = (colour * per_colour + within) as u32;
                let moved = *k != new;
                *k = new;
                moved
            })
            .reduce(|| false, |a, b| a || b);
        // Particles change tiles far less often than cells: most steps keep the plan.
        if self.tiled && same_tiling && same_count && !changed {
            return;
        }
        self.tiled = true;
        self.counting_sort(keys);
        self.tiles.resize(colours, Vec::new());
        for (colour, tiles) in self.tiles.iter_mut().enumerate() {
            tiles.clear();
            for t in 0..per_colour {
                let k = colour * per_colour + t;
                let (start, end) = (self.count[k], self.count[k + 1]);
                if end > start {
                    tiles.push((start, end));
                }
            }
        }
    }

    /// Sorts the particles by key into `order`, stably (particle order within a key), and
    /// fills `count` with each key's start. The particles are cut into one chunk per thread;
    /// each chunk counts its keys and later places its particles in parallel, the chunks'
    /// slots within a key following chunk order, so `order` is the same for every chunk count
    /// and the only serial work is the prefix sum over keys × chunks.
    fn counting_sort(&mut self, keys: usize) {
        let n = self.key.len();
        let chunks = rayon::current_num_threads().clamp(1, n.max(1));
        let chunk_len = n.div_ceil(chunks).max(1);
        self.chunk_count.clear();
        self.chunk_count.resize(chunks * keys, 0);
        self.key
            .par_chunks(chunk_len)
            .zip(self.chunk_count.par_chunks_mut(keys))
            .for_each(|(ks, count)| {
                for &k in ks {
                    count[k as usize] += 1;
                }
            });
        // Turn the counts into each chunk's first slot per key.
        self.count.clear();
        self.count.resize(keys + 1, 0);
        let mut slot = 0u32;
        for k in 0..keys {
            self.count[k] = slot;
            for c in 0..chunks {
                let here = &mut self.chunk_count[c * keys + k];
                let m = *here;
                *here = slot;
                slot += m;
            }
        }
        self.count[keys] = slot;
        self.order.resize(n, 0);
        let order = Disjoint::new(&mut self.order);
        self.key
            .par_chunks(chunk_len)
            .zip(self.chunk_count.par_chunks_mut(keys))
            .enumerate()
            .for_each(|(c, (ks, next))| {
                for (j, &k) in ks.iter().enumerate() {
                    let s = &mut next[k as usize];
                    // SAFETY: the slots of each (key, chunk) pair are disjoint ranges of
                    // `order`, each written by its chunk only, and lie below n.
                    unsafe { *order.get(*s as usize) = (c * chunk_len + j) as u32 };
                    *s += 1;
                }
            });
    }

    /// Calls `visit(p)` for every particle: colours in turn, the tiles of a colour in
    /// parallel, particles of a tile in order. `visit` may write to the nodes of particle p
    /// through a [`Disjoint`] view.
    ///
    /// Below [`SERIAL_BELOW`] particles the tiles run on the calling thread, in the same
    /// order (a node's sums are the same either way): there, the four colour barriers per
    /// scatter cost more than the parallel work saves.
    pub fn for_each(&self, visit: impl Fn(usize) + Sync) {
        self.for_each_tile(|list| list.iter().for_each(|&p| visit(p as usize)));
    }

    /// [`for_each`](Self::for_each), calling `prefetch(q)` [`PREFETCH_AHEAD`] visits before
    /// `visit(q)` within a tile, on grids where that pays (tiles that do not span x).
    /// `prefetch` should only issue [`crate::prefetch::prefetch`] hints.
    pub fn for_each_prefetching(
        &self,
        prefetch: impl Fn(usize) + Sync,
        visit: impl Fn(usize) + Sync,
    ) {
        let ahead = self.prefetch_ahead;
        if ahead == 0 {
            return self.for_each(visit);
        }
        self.for_each_tile(|list| {
            for (k, &p) in list.iter().enumerate() {
                if let Some(&q) = list.get(k + ahead) {
                    prefetch(q as usize);
                }
                visit(p as usize);
            }
        });
    }

    /// Calls `visit_tile` with the particles of every tile, in the order
    /// [`for_each`](Self::for_each) visits them: colours in turn, the tiles of a colour in
    /// parallel. Each particle is in exactly one tile, so a pass may also write to the
    /// particles of the list it is given.
    #[inline(always)]
    pub fn for_each_tile(&self, visit_tile: impl Fn(&[u32]) + Sync) {
        let tile =
            |&(start, end): &(u32, u32)| visit_tile(&self.order[start as usize..end as usize]);
        for tiles in &self.tiles {
            if self.order.len() < SERIAL_BELOW {
                tiles.iter().for_each(tile);
            } else {
                // One tile per task: long tiles hold enough work each, and the few heavy ones
                // (where the bodies are) balance better (3D FMPM on two threads +2–10%).
                tiles.par_iter().with_min_len(1).for_each(tile);
            }
        }
    }
}

/// A mutable slice that the tiles of one colour write to concurrently. Each index is written by
/// at most one tile of a colour, which [`ScatterPlan`] guarantees for the nodes of the
/// particles it visits.
pub struct Disjoint<'a, T> {
    ptr: *mut T,
    len: usize,
    _borrow: PhantomData<&'a mut [T]>,
}

// SAFETY: access goes through `get`, whose callers uphold that no two threads touch the same
// index at once (the scatter plan's colouring).
unsafe impl<T: Send> Sync for Disjoint<'_, T> {}
unsafe impl<T: Send> Send for Disjoint<'_, T> {}

impl<'a, T> Disjoint<'a, T> {
    /// A copy of the view for one visit, to call [`get`](Self::get) on.
    ///
    /// A scatter's closure reads the view through a shared reference; writes through the
    /// slice might, for all the compiler knows, change the view itself, so it reloads the
    /// slice's address from memory after every nodal write. A local copy stays in registers.
    #[inline(always)]
    pub fn local(&self) -> Disjoint<'a, T> {
        Disjoint {
            ptr: self.ptr,
            len: self.len,
            _borrow: PhantomData,
        }
    }

    /// Asks for the cache line that holds element `i` (which may lie beyond the slice: the
    /// hint is then wasted, never a fault).
    #[inline(always)]
    pub fn prefetch(&self, i: usize) {
        crate::prefetch::prefetch_address(self.ptr.wrapping_add(i));
    }

    /// Wraps a slice for the duration of one scatter.
    pub fn new(slice: &'a mut [T]) -> Self {
        Disjoint {
            ptr: slice.as_mut_ptr(),
            len: slice.len(),
            _borrow: PhantomData,
        }
    }

    /// The element at `i`.
    ///
    /// # Safety
    /// `i` must be in bounds, and no other thread may access index `i` while the returned
    /// reference lives. Inside [`ScatterPlan::for_each`] both hold for the nodes
    /// [`ShapeBuffers::visit`](crate::shape::ShapeBuffers::visit) gives for the visited
    /// particle: the buffers check every node number against the grid when they are filled,
    /// which saves a bounds check on every nodal write.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn get(&self, i: usize) -> &mut T {
        debug_assert!(
            i < self.len,
            "node {i} outside the grid ({} nodes)",
            self.len
        );
        // SAFETY: in bounds and exclusive per the caller's contract.
        unsafe { &mut *self.ptr.add(i) }
    }

    /// The `W` elements from `first` on (a line of a shape window), as one array.
    ///
    /// # Safety
    /// As for [`get`](Self::get), for each of the `W` indices.
    #[inline(always)]
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn get_line<const W: usize>(&self, first: usize) -> &mut [T; W] {
        debug_assert!(first + W <= self.len, "line {first}+{W} outside the grid");
        // SAFETY: in bounds and exclusive per the caller's contract.
        unsafe { &mut *(self.ptr.add(first) as *mut [T; W]) }
    }
}

impl Disjoint<'_, bool> {
    /// Sets the flag of node `first + k` for every bit k set in `mask` (k < 4): the active
    /// flags of a window line. Where the slice holds four flags from `first` this is one
    /// four-byte read-modify-write, where a flag at a time took a load, a test and a store per
    /// node (the 2D mass scatter −10% to −12%); a line narrower than four nodes then ORs zero
    /// into the one or two nodes after it.
    ///
    /// # Safety
    ///
    /// No visit running at the same time may touch nodes `first .. first + 4`. The scatter
    /// plan guarantees it for a window line inside [`ScatterPlan::for_each`]: the line's nodes
    /// are the visit's own. The one or two nodes after a narrower line are, on the same row
    /// of nodes, at most three past the particle's cell, and the nearest tile of the same
    /// colour along x starts [`TILE_X`] cells further on (strips have none). Past the row's
    /// end they can only be for a width-2 window (Classic) of a particle in the last interior
    /// cell; the node there is the first of the next row, which no window includes (Classic
    /// windows start at the particle's cell, and no particle sits in a border cell).
    #[inline(always)]
    pub unsafe fn include_line(&self, first: usize, mask: u8) {
        let bits = |k: u32| (mask >> k) & 1;
        if first + 4 <= self.len {
            let flags = u32::from_le_bytes([bits(0), bits(1), bits(2), bits(3)]);
            // SAFETY: in bounds, exclusive per the caller's contract; a bool is one byte,
            // 0 or 1, and an OR of such bytes is again 0 or 1.
            unsafe {
                let word = self.ptr.add(first).cast::<u32>();
                word.write_unaligned(word.read_unaligned() | flags);
            }
        } else {
            for k in (0..4).filter(|&k| bits(k) != 0) {
                // SAFETY: an included node of the line is in the slice; exclusive as above.
                unsafe { *self.get(first + k as usize) = true };
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dim::D2;
    use crate::model::{AxisSpec, GridSpec};

    /// A 2D grid of unit cells, `nx` by `ny` (before the border cells).
    fn unit_grid(nx: usize, ny: usize) -> RegularGrid<D2> {
        let axis = |n: usize| AxisSpec::with_cell_size(0.0, n as f64, 1.0);
        RegularGrid::new(&GridSpec::regular(vec![axis(nx), axis(ny)], 1.0)).unwrap()
    }

    /// Three particles in every interior cell of `grid`, in a scrambled order: each is visited
    /// once, and no node is reached from two tiles of one colour. Returns the tiles per axis.
    fn check_visits_and_colours(grid: &RegularGrid<D2>) -> [usize; 3] {
        let mut cells = Vec::new();
        for k in 0..3 {
            for c in 0..grid.cell_count() {
                if !grid.is_edge_cell(&grid.cell_indices(c)) {
                    cells.push(((c * 7919 + k * 31) % grid.cell_count()) as u32);
                }
            }
        }
        cells.retain(|&c| !grid.is_edge_cell(&grid.cell_indices(c as usize)));
        let mut plan = ScatterPlan::default();
        plan.build(grid, &cells, false);
        let mut seen = vec![0; cells.len()];
        for &p in &plan.order {
            seen[p as usize] += 1;
        }
        assert!(seen.iter().all(|&n| n == 1));
        for tiles in &plan.tiles {
            let mut owner = vec![usize::MAX; grid.node_count()];
            for (t, &(start, end)) in tiles.iter().enumerate() {
                for &p in &plan.order[start as usize..end as usize] {
                    let idx = grid.cell_indices(cells[p as usize] as usize);
                    // Support: one node before the cell to two after it, on each axis.
                    for dy in -1i64..=2 {
                        for dx in -1i64..=2 {
                            let node =
                                [(idx[0] as i64 + dx) as usize, (idx[1] as i64 + dy) as usize];
                            let n = grid.node_number(&node);
                            assert!(
                                owner[n] == usize::MAX || owner[n] == t,
                                "node {n} shared by two tiles of one colour"
                            );
                            owner[n] = t;
                        }
                    }
                }
            }
        }
        plan.tiles_per_axis
    }

    #[test]
    fn a_line_sets_exactly_its_included_flags() {
        for first in 0..10 {
            for mask in 0..16u8 {
                // Every other flag already set: none may be cleared, none but the line's set.
                let before: Vec<bool> = (0..10).map(|i| i % 3 == 0).collect();
                let mut flags = before.clone();
                let width = 4.min(10 - first);
                let mask = mask & ((1 << width) - 1);
                // SAFETY: one visit, no other access.
                unsafe { Disjoint::new(&mut flags).include_line(first, mask) };
                for (i, (&now, &was)) in flags.iter().zip(&before).enumerate() {
                    let in_line = i >= first && i < first + 4 && (mask >> (i - first)) & 1 != 0;
                    assert_eq!(
                        now,
                        was || in_line,
                        "first {first}, mask {mask:#06b}, node {i}"
                    );
                }
            }
        }
    }

    #[test]
    fn every_particle_is_visited_once_and_same_coloured_tiles_share_no_node() {
        // 100 cells along x, 17 along y: several 32-cell tiles of each colour on both axes.
        let tiles = check_visits_and_colours(&unit_grid(100, 17));
        assert!(tiles[0] > 3 && tiles[1] > 3, "{tiles:?}");
        // Tall enough for strips: one tile along x, the colours along y only.
        let tiles = check_visits_and_colours(&unit_grid(50, 8 * MIN_STRIPS_PER_COLOUR));
        assert_eq!(tiles[0], 1);
    }

    /// Each particle's visit and, where the plan prefetches, the particle's prefetch
    /// [`PREFETCH_AHEAD`] visits earlier in its tile.
    fn visits_and_prefetches(plan: &ScatterPlan, n: usize) -> (Vec<u32>, Vec<u32>) {
        use std::sync::atomic::{AtomicU32, Ordering::Relaxed};
        let visits: Vec<AtomicU32> = (0..n).map(|_| AtomicU32::new(0)).collect();
        let prefetches: Vec<AtomicU32> = (0..n).map(|_| AtomicU32::new(0)).collect();
        plan.for_each_prefetching(
            |q| {
                prefetches[q].fetch_add(1, Relaxed);
            },
            |p| {
                visits[p].fetch_add(1, Relaxed);
            },
        );
        let take = |v: Vec<AtomicU32>| v.into_iter().map(AtomicU32::into_inner).collect();
        (take(visits), take(prefetches))
    }

    #[test]
    fn prefetching_visits_every_particle_once_and_prefetches_all_but_each_tiles_first() {
        let grid = RegularGrid::<crate::dim::D3>::new(&GridSpec::regular(
            vec![AxisSpec::with_cell_size(0.0, 70.0, 1.0); 3],
            1.0,
        ))
        .unwrap();
        let cells: Vec<u32> = (0..20_000)
            .map(|k| grid.cell_number(&[1 + (k * 7919) % 68, 1 + (k * 31) % 68, 1 + k % 67]) as u32)
            .collect();
        let mut plan = ScatterPlan::default();
        plan.build(&grid, &cells, false);
        let (visits, prefetches) = visits_and_prefetches(&plan, cells.len());
        assert!(visits.iter().all(|&v| v == 1));
        // Every particle but the first PREFETCH_AHEAD of its tile is prefetched once.
        let mut expected = vec![0; cells.len()];
        for tiles in &plan.tiles {
            for &(start, end) in tiles {
                for &p in plan.order[start as usize..end as usize]
                    .iter()
                    .skip(PREFETCH_AHEAD)
                {
                    expected[p as usize] = 1;
                }
            }
        }
        assert!(expected.iter().sum::<u32>() > 10_000);
        assert_eq!(prefetches, expected);
        // Strips are read in memory order: no prefetch.
        let strips = unit_grid(50, 8 * MIN_STRIPS_PER_COLOUR);
        let cells: Vec<u32> = (0..5000)
            .map(|k| strips.cell_number(&[1 + k % 48, 1 + (k * 7) % 120]) as u32)
            .collect();
        plan.build(&strips, &cells, false);
        let (visits, prefetches) = visits_and_prefetches(&plan, cells.len());
        assert!(visits.iter().all(|&v| v == 1));
        assert!(prefetches.iter().all(|&q| q == 0));
    }

    #[test]
    fn the_order_is_a_stable_sort_by_tile_for_every_thread_count() {
        let grid = unit_grid(41, 23);
        let cells: Vec<u32> = (0..5000)
            .map(|k| {
                let (i, j) = (1 + (k * 7919) % 41, 1 + (k * 104_729) % 23);
                grid.cell_number(&[i, j]) as u32
            })
            .collect();
        let mut plans = Vec::new();
        for threads in [1, 2, 3, 5] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            let mut plan = ScatterPlan::default();
            pool.install(|| plan.build(&grid, &cells, false));
            plans.push(plan);
        }
        // Stable: the serial definition, particle order within a key.
        let mut expected: Vec<u32> = (0..cells.len() as u32).collect();
        expected.sort_by_key(|&p| plans[0].key[p as usize]);
        for plan in &plans {
            assert_eq!(plan.order, expected);
            assert_eq!(plan.tiles, plans[0].tiles);
        }
    }

    #[test]
    fn a_rebuilt_plan_equals_a_fresh_one_whether_or_not_particles_changed_tiles() {
        let grid = unit_grid(80, 20);
        let mut cells: Vec<u32> = (0..3000)
            .map(|k| grid.cell_number(&[1 + (k * 7919) % 78, 1 + (k * 104_729) % 18]) as u32)
            .collect();
        let fresh = |cells: &[u32]| {
            let mut plan = ScatterPlan::default();
            plan.build(&grid, cells, false);
            (plan.order, plan.tiles)
        };
        let mut plan = ScatterPlan::default();
        plan.build(&grid, &cells, false);
        // Particle 5 moves one cell within its tile along x, then to the next tile along y,
        // then the set grows by one particle.
        let [i, j] = grid.cell_indices(cells[5] as usize);
        let within = if i % TILE_X == TILE_X - 1 {
            i - 1
        } else {
            i + 1
        };
        let across = if j + TILE < 19 { j + TILE } else { j - TILE };
        for step in 0..3 {
            match step {
                0 => cells[5] = grid.cell_number(&[within, j]) as u32,
                1 => cells[5] = grid.cell_number(&[within, across]) as u32,
                _ => cells.push(grid.cell_number(&[3, 3]) as u32),
            }
            plan.build(&grid, &cells, false);
            assert_eq!(
                (plan.order.clone(), plan.tiles.clone()),
                fresh(&cells),
                "step {step}"
            );
        }
        // From the one-tile CPDI grouping back to tiles.
        plan.build(&grid, &cells, true);
        plan.build(&grid, &cells, false);
        assert_eq!((plan.order.clone(), plan.tiles.clone()), fresh(&cells));
    }
}
