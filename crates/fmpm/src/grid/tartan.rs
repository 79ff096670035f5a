//! Tartan grids: orthogonal grids of unequal cells built around areas of interest (AOIs).
//!
//! Spec: `nairnmpm-behaviour-cpdi-axisym-tartan.md` §2.1–§2.3, §2.7; `mpm-grid-generation.md`
//! (Tartan Grid). Each axis is built on its own from the object limits [L0, L1], the ratio R,
//! the growth style and the AOIs' ranges [a1, a2] with n cells of size c = (a2 − a1)/n, taken
//! in order of their start on that axis (a stable sort: ties keep input order).
//!
//! **Pass 1, cell counts** ([`cell_counts`]). With prev = L0, for each AOI:
//! * before (only if n > 0): δ = a1 − prev. If δ < c the AOI absorbs the gap (a1 := prev,
//!   c := (a2 − a1)/n); otherwise n_before = count(δ, c).
//! * after: towards the next AOI δ = ½(next.a1 − a2). If δ < c the two **merge**: a2 := next.a2
//!   (a nested AOI shrinks the range), n := trunc((a2 − a1)/min(c, next.c) + ½),
//!   c := (a2 − a1)/n, and the next AOI is absorbed (range [a1, a2], n = n_before = 0, own c
//!   kept for its after-region). After the last AOI δ = L1 − a2; if δ < c, a2 := L1 and
//!   c := (a2 − a1)/n. Otherwise n_after = count(δ, c) and prev = a2 + δ.
//!
//! count(δ, c) is trunc(ln((R − 1)δ/c + R)/ln R − 1) + 1 for geometric growth and
//! trunc(√(k(k + 1 + 2δ/c) + ¼) − k − ½) + 1 with k = 1/(R − 1) for linear growth: the fewest
//! cells growing at most by R (or by (R − 1)c per cell) that cover δ.
//!
//! **Pass 2, node coordinates** ([`interior_nodes`]). A region of m cells over δ next to an AOI
//! of cell c has sizes c·r^k (geometric; r solves r^(m+1) − r − (r − 1)δ/c = 0 by exactly ten
//! bisection steps on [1, R], or r = δ/c when m = 1) or c + kΔa with Δa = 2(δ − mc)/(m(m + 1))
//! (linear), for k = m…1 before an AOI and k = 1…m after it. Points are emitted by repeated
//! addition (AOI cells: a1, a1 + c, …), and after the last AOI L1 is emitted exactly, so the
//! cell that closes each region absorbs the round-off and the bisection error.
//!
//! **Border and padding** ([`axis_nodes`]): b_min + 1 cells as wide as the first interior cell
//! below L0, b_max + 1 as wide as the last one above L1 (the "+1" is NairnMPM's GIMP padding
//! ring, whose cells are the grid's edge cells).
//!
//! Beyond the spec: NairnMPM overwrites an absorbed AOI's range on every later axis with the
//! merged range (spec §2.2, "merging defect"), so a merge on any axis but the last is rejected
//! here, as the spec advises. Chains of merges (three or more AOIs overlapping on one axis)
//! extend the first AOI of the run, and a run that reaches within one cell of L1 is stretched to
//! L1; the spec's literal rule would emit the run's cells twice (and divide by n = 0).
//!
//! **Element lookup** ([`AxisLookup`], spec §2.7): per axis, the cell with x_i ≤ x < x_{i+1}
//! (the last cell also takes its upper node). A uniform bucket index with buckets as wide as the
//! smallest cell gives a start cell at most one cell away, so a lookup is one multiplication and
//! one or two comparisons; NairnMPM tests the current cell and neighbours, then bisects, which
//! finds the same cell.

use crate::error::ModelError;
use crate::model::CellGrowth;

/// The golden ratio (1 + √5)/2, the default cell ratio.
pub const GOLDEN_RATIO: f64 = 1.618_033_988_749_895;

/// One area of interest on one axis, as pass 1 leaves it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AxisAoi {
    /// 0-based index of the AOI in input order.
    pub input: usize,
    /// Start of the AOI's cells.
    pub a1: f64,
    /// End of the AOI's cells.
    pub a2: f64,
    /// Cells inside (0 once absorbed by a merge).
    pub n: usize,
    /// Cell size inside; an absorbed AOI keeps its own for its after-region.
    pub c: f64,
    /// Cells in the region before the AOI.
    pub n_before: usize,
    /// Where the region before starts (prev).
    pub before_start: f64,
    /// Cells in the region after the AOI.
    pub n_after: usize,
    /// Width δ of the region after the AOI.
    pub after_width: f64,
}

impl AxisAoi {
    /// An AOI from input `input` over [a1, a2] with n cells, before pass 1.
    pub fn new(input: usize, a1: f64, a2: f64, n: usize) -> Self {
        AxisAoi {
            input,
            a1,
            a2,
            n,
            c: (a2 - a1) / n as f64,
            n_before: 0,
            before_start: a1,
            n_after: 0,
            after_width: 0.0,
        }
    }

    /// Interior cells this AOI contributes (before + inside + after).
    pub fn total_cells(&self) -> usize {
        self.n_before + self.n + self.n_after
    }
}

/// The ratio and style of one axis, resolved from the inputs (spec §2.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Growth {
    /// Ratio R > 1.
    pub ratio: f64,
    /// Geometric or linear.
    pub style: CellGrowth,
}

/// Cells that cover a region of width δ next to an AOI with cell c (spec §2.2, count(δ, c)).
pub fn count(delta: f64, c: f64, g: Growth) -> usize {
    let r = g.ratio;
    let u = match g.style {
        CellGrowth::Geometric => ((r - 1.0) * delta / c + r).ln() / r.ln() - 1.0,
        CellGrowth::Linear => {
            let k = 1.0 / (r - 1.0);
            (k * (k + 1.0 + 2.0 * delta / c) + 0.25).sqrt() - k - 0.5
        }
    };
    u.trunc() as usize + 1
}

/// Pass 1 on one axis (spec §2.2): AOIs sorted by start, counts filled in.
///
/// `merge_allowed` is false on every axis but the last; a merge there is an error naming the
/// two AOIs (1-based, input order).
pub fn cell_counts(
    l0: f64,
    l1: f64,
    g: Growth,
    aois: &[AxisAoi],
    merge_allowed: bool,
) -> Result<Vec<AxisAoi>, (usize, usize)> {
    let mut list: Vec<AxisAoi> = Vec::with_capacity(aois.len());
    for a in aois {
        // Before the first one whose start is strictly greater: ties keep input order.
        let at = list.iter().position(|b| b.a1 > a.a1).unwrap_or(list.len());
        list.insert(at, *a);
    }
    let mut prev = l0;
    // The AOI that holds the cells of the current run of merged AOIs.
    let mut owner = 0;
    for k in 0..list.len() {
        if list[k].n > 0 {
            owner = k;
            let aoi = &mut list[k];
            let delta = aoi.a1 - prev;
            aoi.before_start = prev;
            if delta < aoi.c {
                aoi.a1 = prev;
                aoi.c = (aoi.a2 - aoi.a1) / aoi.n as f64;
                aoi.n_before = 0;
            } else {
                aoi.n_before = count(delta, aoi.c, g);
            }
        }
        if k + 1 < list.len() {
            let next = list[k + 1];
            let delta = 0.5 * (next.a1 - list[k].a2);
            if delta < list[k].c {
                if !merge_allowed {
                    return Err((list[owner].input + 1, next.input + 1));
                }
                let run = &mut list[owner];
                run.a2 = next.a2;
                let c_min = run.c.min(next.c);
                run.n = ((run.a2 - run.a1) / c_min + 0.5).trunc() as usize;
                run.n = run.n.max(1);
                run.c = (run.a2 - run.a1) / run.n as f64;
                let (a1, a2) = (run.a1, run.a2);
                list[k].a2 = a2;
                list[k].n_after = 0;
                let absorbed = &mut list[k + 1];
                absorbed.a1 = a1;
                absorbed.a2 = a2;
                absorbed.n = 0;
                absorbed.n_before = 0;
                prev = a2;
                continue;
            }
            list[k].n_after = count(delta, list[k].c, g);
            list[k].after_width = delta;
            prev = list[k].a2 + delta;
        } else {
            let delta = l1 - list[k].a2;
            if delta < list[k].c {
                let run = &mut list[owner];
                run.a2 = l1;
                run.c = (run.a2 - run.a1) / run.n as f64;
                list[k].a2 = l1;
                list[k].n_after = 0;
                prev = l1;
                continue;
            }
            list[k].n_after = count(delta, list[k].c, g);
            list[k].after_width = delta;
            prev = list[k].a2 + delta;
        }
    }
    Ok(list)
}

/// The ratio r of a geometric region of m cells over δ next to cell c: r = δ/c for m = 1,
/// otherwise exactly ten bisection steps on [1, R] for r^(m+1) − r − (r − 1)δ/c = 0, taking
/// the midpoint of the final bracket (spec §2.3; r = 1.000146 for δ = 3, c = 1.5, m = 2,
/// R = 1.3).
pub fn geometric_ratio(delta: f64, c: f64, m: usize, ratio: f64) -> f64 {
    if m == 1 {
        return delta / c;
    }
    let q = delta / c;
    let f = |r: f64| r.powi(m as i32 + 1) - r - (r - 1.0) * q;
    let (mut lo, mut hi) = (1.0, ratio);
    for _ in 0..10 {
        let mid = 0.5 * (lo + hi);
        if f(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Cell sizes of a region of m cells over δ next to an AOI of cell c, from the AOI outwards.
fn region_sizes(delta: f64, c: f64, m: usize, g: Growth) -> Vec<f64> {
    match g.style {
        CellGrowth::Geometric => {
            let r = geometric_ratio(delta, c, m, g.ratio);
            let mut size = c;
            (0..m)
                .map(|_| {
                    size *= r;
                    size
                })
                .collect()
        }
        CellGrowth::Linear => {
            let da = 2.0 * (delta - m as f64 * c) / (m * (m + 1)) as f64;
            (1..=m).map(|k| c + k as f64 * da).collect()
        }
    }
}

/// Pass 2 on one axis (spec §2.3): the interior node coordinates L0 … L1 from pass 1's list.
pub fn interior_nodes(l1: f64, g: Growth, list: &[AxisAoi]) -> Vec<f64> {
    let mut x = Vec::new();
    for aoi in list {
        if aoi.n_before > 0 {
            let sizes = region_sizes(aoi.a1 - aoi.before_start, aoi.c, aoi.n_before, g);
            let mut p = aoi.before_start;
            for s in sizes.iter().rev() {
                x.push(p);
                p += s;
            }
        }
        let mut p = aoi.a1;
        for _ in 0..aoi.n {
            x.push(p);
            p += aoi.c;
        }
        if aoi.n_after > 0 {
            let sizes = region_sizes(aoi.after_width, aoi.c, aoi.n_after, g);
            let mut p = aoi.a2;
            for s in &sizes {
                x.push(p);
                p += s;
            }
        }
    }
    x.push(l1);
    x
}

/// The inputs of one tartan axis.
#[derive(Debug, Clone)]
pub struct AxisInput<'a> {
    /// Axis name for messages ("x", "y", "z").
    pub name: &'static str,
    /// Object limits.
    pub l0: f64,
    /// Upper object limit.
    pub l1: f64,
    /// Ratio and style.
    pub growth: Growth,
    /// (start, end, cells) of every AOI on this axis, in input order.
    pub ranges: &'a [(f64, f64, usize)],
    /// Border cells below L0 and above L1.
    pub border: (usize, usize),
    /// False on every axis but the last (merges there are rejected).
    pub merge_allowed: bool,
}

/// All node coordinates of one axis: padding and border, then the interior (spec §2.3).
pub fn axis_nodes(input: &AxisInput<'_>) -> Result<Vec<f64>, ModelError> {
    let aois: Vec<AxisAoi> = input
        .ranges
        .iter()
        .enumerate()
        .map(|(k, &(a1, a2, n))| AxisAoi::new(k, a1, a2, n))
        .collect();
    let list = cell_counts(input.l0, input.l1, input.growth, &aois, input.merge_allowed).map_err(
        |(a, b)| {
            ModelError::Unsupported(format!(
            "AreaOfInterest {a} and {b} merge along {} (their {} ranges overlap or are less than \
             two cells apart); NairnMPM then corrupts the later axes of the grid \
             (nairnmpm-behaviour-cpdi-axisym-tartan.md §2.2), so such areas are only allowed to \
             merge along the last axis: separate them on {} or join them into one area",
            input.name, input.name, input.name
        ))
        },
    )?;
    let interior = interior_nodes(input.l1, input.growth, &list);
    let first = interior[1] - interior[0];
    let last = interior[interior.len() - 1] - interior[interior.len() - 2];
    let (bmin, bmax) = (input.border.0 + 1, input.border.1 + 1);
    let mut x = Vec::with_capacity(interior.len() + bmin + bmax);
    for k in (1..=bmin).rev() {
        x.push(input.l0 - k as f64 * first);
    }
    x.extend_from_slice(&interior);
    for k in 1..=bmax {
        x.push(input.l1 + k as f64 * last);
    }
    if let Some(w) = x.windows(2).position(|w| w[1].is_nan() || w[1] <= w[0]) {
        return Err(ModelError::invalid(
            format!("AreaOfInterest ({} axis)", input.name),
            format!(
                "the areas give node {} at {} after node {} at {}: expected increasing node \
                 coordinates (areas of interest that overlap in a way the tartan rules cannot \
                 mesh)",
                w + 2,
                x[w + 1],
                w + 1,
                x[w]
            ),
        ));
    }
    Ok(x)
}

/// Uniform-bucket element lookup along one axis (spec §2.7).
#[derive(Debug, Clone, Default, PartialEq)]
pub struct AxisLookup {
    origin: f64,
    inv_width: f64,
    /// The cell holding the start of each bucket.
    first: Vec<u32>,
}

impl AxisLookup {
    /// Buckets as wide as the smallest cell of `nodes` (increasing coordinates).
    pub fn new(nodes: &[f64]) -> Self {
        let width = nodes
            .windows(2)
            .map(|w| w[1] - w[0])
            .fold(f64::INFINITY, f64::min);
        let origin = nodes[0];
        let span = nodes[nodes.len() - 1] - origin;
        let buckets = (span / width).ceil() as usize + 1;
        let cells = nodes.len() - 1;
        let first = (0..buckets)
            .map(|b| {
                let x = origin + b as f64 * width;
                // The last node with coordinate ≤ x, as a cell index.
                let i = nodes.partition_point(|&n| n <= x);
                i.saturating_sub(1).min(cells - 1) as u32
            })
            .collect();
        AxisLookup {
            origin,
            inv_width: 1.0 / width,
            first,
        }
    }

    /// The cell i with `nodes[i] ≤ x < nodes[i + 1]` (the last cell also takes its upper
    /// node), or `None` outside the first and last nodes.
    #[inline]
    pub fn cell(&self, nodes: &[f64], x: f64) -> Option<usize> {
        let last = nodes.len() - 1;
        if x.is_nan() || x < nodes[0] || x > nodes[last] {
            return None;
        }
        let b = (((x - self.origin) * self.inv_width) as usize).min(self.first.len() - 1);
        let mut i = self.first[b] as usize;
        while i > 0 && x < nodes[i] {
            i -= 1;
        }
        while i + 1 < last && x >= nodes[i + 1] {
            i += 1;
        }
        Some(i)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linear(r: f64) -> Growth {
        Growth {
            ratio: r,
            style: CellGrowth::Linear,
        }
    }

    fn geometric(r: f64) -> Growth {
        Growth {
            ratio: r,
            style: CellGrowth::Geometric,
        }
    }

    fn close(a: &[f64], b: &[f64], tol: f64) -> bool {
        a.len() == b.len() && a.iter().zip(b).all(|(x, y)| (x - y).abs() < tol)
    }

    fn sizes(x: &[f64]) -> Vec<f64> {
        x.windows(2).map(|w| w[1] - w[0]).collect()
    }

    #[test]
    fn count_gives_the_fewest_growing_cells_that_cover_the_region() {
        // Linear, R = 1.5, c = 2: 2 cells for δ = 6, 4 for δ = 14, 3 for δ = 8 (spec §2.3).
        assert_eq!(count(6.0, 2.0, linear(1.5)), 2);
        assert_eq!(count(14.0, 2.0, linear(1.5)), 4);
        assert_eq!(count(8.0, 2.0, linear(1.5)), 3);
        // Geometric, R = 1.3, c = 1.5, δ = 3: 2 cells (spec §2.3).
        assert_eq!(count(3.0, 1.5, geometric(1.3)), 2);
        // The rule itself: m − 1 cells growing by R fall short of δ, m cells reach it.
        for (delta, c, r) in [
            (44.0, 1.0, GOLDEN_RATIO),
            (7.3, 0.9, 1.2),
            (100.0, 2.0, 1.1),
        ] {
            let m = count(delta, c, geometric(r));
            let reach = |m: usize| (1..=m).map(|k| c * r.powi(k as i32)).sum::<f64>();
            assert!(
                reach(m) >= delta && reach(m - 1) < delta,
                "δ {delta}: m {m}"
            );
            let m = count(delta, c, linear(r));
            let reach = |m: usize| (1..=m).map(|k| c + k as f64 * (r - 1.0) * c).sum::<f64>();
            assert!(
                reach(m) >= delta && reach(m - 1) < delta,
                "δ {delta}: m {m}"
            );
        }
    }

    #[test]
    fn ten_bisection_steps_give_the_documented_ratio() {
        let r = geometric_ratio(3.0, 1.5, 2, 1.3);
        assert!((r - 1.000146).abs() < 1e-6, "r = {r}");
        assert_eq!(geometric_ratio(2.5, 2.0, 1, 1.3), 1.25);
    }

    /// Spec §2.3, geometric example: z −9..9, AOI −6..6 with 8 cells, R = 1.3.
    #[test]
    fn geometric_regions_match_the_spec_example() {
        let x = axis_nodes(&AxisInput {
            name: "z",
            l0: -9.0,
            l1: 9.0,
            growth: geometric(1.3),
            ranges: &[(-6.0, 6.0, 8)],
            border: (1, 1),
            merge_allowed: true,
        })
        .unwrap();
        let h = sizes(&x);
        // 2 padding/border cells, 2 before, 8 inside, 2 after, 2 border/padding.
        assert_eq!(h.len(), 16);
        let before = [1.500439, 1.499561];
        let after = [1.500220, 1.499780];
        assert!(close(&h[2..4], &before, 1e-6), "before {:?}", &h[2..4]);
        assert!(close(&h[12..14], &after, 1e-6), "after {:?}", &h[12..14]);
        assert!(h[4..12].iter().all(|s| (s - 1.5).abs() < 1e-12));
        assert!(close(&h[..2], &[h[2]; 2], 1e-15) && close(&h[14..], &[h[13]; 2], 1e-15));
        assert_eq!(x[2], -9.0);
        assert_eq!(x[14], 9.0);
        let smallest = h.iter().cloned().fold(f64::INFINITY, f64::min);
        assert!((smallest - 1.499561).abs() < 1e-6);
    }

    /// Spec §2.3, linear example: x −52..52, AOIs [−46, −14] and [14, 46] of 16 cells, R = 1.5,
    /// Border xmin 2 / xmax 1.
    #[test]
    fn linear_regions_match_the_spec_example() {
        let x = axis_nodes(&AxisInput {
            name: "x",
            l0: -52.0,
            l1: 52.0,
            growth: linear(1.5),
            ranges: &[(-46.0, -14.0, 16), (14.0, 46.0, 16)],
            border: (2, 1),
            merge_allowed: false,
        })
        .unwrap();
        assert_eq!(x.len() - 1, 49);
        let expected_start = [-62.0, -58.667, -55.333, -52.0, -48.667, -46.0];
        assert!(close(&x[..6], &expected_start, 1e-3), "{:?}", &x[..6]);
        let gap = [-14.0, -11.4, -8.2, -4.4, 0.0, 4.4, 8.2, 11.4, 14.0];
        assert!(close(&x[21..30], &gap, 1e-9), "{:?}", &x[21..30]);
        let end = [46.0, 48.667, 52.0, 55.333, 58.667];
        assert!(close(&x[45..], &end, 1e-3), "{:?}", &x[45..]);
    }

    /// Spec §2.3: on y (−24..24) both AOIs span −16..16 and merge; Border ymin 0 / ymax 2.
    #[test]
    fn areas_merge_along_the_last_axis() {
        let x = axis_nodes(&AxisInput {
            name: "y",
            l0: -24.0,
            l1: 24.0,
            growth: linear(1.5),
            ranges: &[(-16.0, 16.0, 16), (-16.0, 16.0, 16)],
            border: (0, 2),
            merge_allowed: true,
        })
        .unwrap();
        let h = sizes(&x);
        assert_eq!(h.len(), 26);
        assert!(close(&h[1..4], &[3.0, 8.0 / 3.0, 7.0 / 3.0], 1e-9), "{h:?}");
        assert!(h[4..20].iter().all(|s| (s - 2.0).abs() < 1e-12));
        assert!(close(&h[20..23], &[7.0 / 3.0, 8.0 / 3.0, 3.0], 1e-9));
        assert!(close(&h[23..], &[3.0; 3], 1e-12) && (h[0] - 3.0).abs() < 1e-12);
    }

    #[test]
    fn a_nested_area_shrinks_the_merged_range() {
        // [−20, 20] with 20 cells, then [−5, 5] with 20 cells: the merged range is
        // [−20, 5] with trunc(25/0.5 + ½) = 50 cells of 0.5.
        let aois = [
            AxisAoi::new(0, -20.0, 20.0, 20),
            AxisAoi::new(1, -5.0, 5.0, 20),
        ];
        let list = cell_counts(-30.0, 30.0, geometric(1.5), &aois, true).unwrap();
        assert_eq!((list[0].a1, list[0].a2, list[0].n), (-20.0, 5.0, 50));
        assert_eq!(list[0].c, 0.5);
        assert_eq!((list[1].n, list[1].n_before), (0, 0));
        assert_eq!((list[1].a1, list[1].a2), (-20.0, 5.0));
        // The absorbed area's after-region uses its own cell: δ = 25 from 5 to 30, c = 0.5.
        assert_eq!(list[1].n_after, count(25.0, 0.5, geometric(1.5)));
    }

    #[test]
    fn three_overlapping_areas_merge_into_one_run() {
        let r = (-16.0, 16.0, 16);
        let x = axis_nodes(&AxisInput {
            name: "y",
            l0: -24.0,
            l1: 24.0,
            growth: linear(1.5),
            ranges: &[r, r, r],
            border: (0, 2),
            merge_allowed: true,
        })
        .unwrap();
        assert_eq!(x.len() - 1, 26);
    }

    #[test]
    fn merges_on_an_earlier_axis_are_rejected() {
        let aois = [AxisAoi::new(0, 0.0, 4.0, 4), AxisAoi::new(1, 5.0, 9.0, 4)];
        assert_eq!(
            cell_counts(-10.0, 20.0, geometric(1.5), &aois, false),
            Err((1, 2))
        );
    }

    #[test]
    fn gaps_smaller_than_a_cell_are_absorbed() {
        // AOI 0.5..9.8 with 10 cells: both gaps (0.5 and 0.2) are below c = 0.93, so the AOI
        // stretches to the object limits with cells of 1.0.
        let list = cell_counts(
            0.0,
            10.0,
            geometric(1.5),
            &[AxisAoi::new(0, 0.5, 9.8, 10)],
            true,
        )
        .unwrap();
        assert_eq!((list[0].a1, list[0].a2, list[0].c), (0.0, 10.0, 1.0));
        assert_eq!(list[0].total_cells(), 10);
    }

    #[test]
    fn lookup_agrees_with_a_brute_force_search() {
        let x = axis_nodes(&AxisInput {
            name: "x",
            l0: -52.0,
            l1: 52.0,
            growth: geometric(GOLDEN_RATIO),
            ranges: &[(-46.0, -14.0, 16), (14.0, 46.0, 37)],
            border: (2, 3),
            merge_allowed: true,
        })
        .unwrap();
        let lookup = AxisLookup::new(&x);
        let last = x.len() - 1;
        let brute = |p: f64| -> Option<usize> {
            if p.is_nan() || p < x[0] || p > x[last] {
                return None;
            }
            Some(
                (0..last)
                    .find(|&i| x[i] <= p && p < x[i + 1])
                    .unwrap_or(last - 1),
            )
        };
        let (lo, hi) = (x[0] - 3.0, x[last] + 3.0);
        for k in 0..=20000 {
            let p = lo + (hi - lo) * k as f64 / 20000.0;
            assert_eq!(lookup.cell(&x, p), brute(p), "x = {p}");
        }
        for (i, &node) in x.iter().enumerate() {
            assert_eq!(lookup.cell(&x, node), Some(i.min(last - 1)), "node {i}");
            let below = node.next_down();
            assert_eq!(lookup.cell(&x, below), brute(below), "below node {i}");
        }
        assert_eq!(lookup.cell(&x, f64::NAN), None);
    }
}
