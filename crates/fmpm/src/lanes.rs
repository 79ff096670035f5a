//! Lane arithmetic. [`F64x8`]: one source serves one particle (`f64`) and eight particles at
//! once, so that the batched fill of the separable shape buffers gives bit for bit what the
//! per-particle fill gives (the same IEEE operations in the same order, lane by lane).
//! [`F64x4`]: one 3D nodal vector per register in the 3D gathers.
//!
//! Why eight particles per vector: one particle's four candidate nodes along one axis fill
//! half an AVX-512 register and leave the window selection, broadcasts and stores to scalar
//! code; eight particles per lane make every step of the weights one full-width instruction.
//! On machines built with AVX-512 ([`F64x8`] below) the lanes are `__m512d` registers; on
//! others they are plain arrays that the compiler vectorizes as it can.

use std::ops::{Add, BitAnd, Div, Mul, Neg, Not, Sub};

/// The arithmetic the weight functions use, on one value (`f64`) or eight ([`F64x8`]).
pub(crate) trait Lanes:
    Copy
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// Per-lane truth values (`bool` for one lane, a bit per lane for eight).
    type Mask: Copy + BitAnd<Output = Self::Mask> + Not<Output = Self::Mask>;

    /// Every lane set.
    const ALL: Self::Mask;

    /// `x` in every lane.
    fn splat(x: f64) -> Self;
    /// |x| per lane.
    fn abs(self) -> Self;
    /// self < other per lane (false where either is NaN).
    fn lt(self, other: Self) -> Self::Mask;
    /// self ≤ other per lane (false where either is NaN).
    fn le(self, other: Self) -> Self::Mask;
    /// self > other per lane (false where either is NaN).
    fn gt(self, other: Self) -> Self::Mask;
    /// `a` where `mask`, else `b`, without branches (particles placed n per cell sit exactly
    /// on the weights' piece boundaries, where a branch would mispredict half the time).
    fn select(mask: Self::Mask, a: Self, b: Self) -> Self;
}

/// [`Lanes::select`] for two already evaluated pieces (s, ds) of a weight function.
#[inline(always)]
pub(crate) fn select<L: Lanes>(mask: L::Mask, a: (L, L), b: (L, L)) -> (L, L) {
    (L::select(mask, a.0, b.0), L::select(mask, a.1, b.1))
}

/// +1 where t > 0, else −1.
#[inline(always)]
pub(crate) fn sign<L: Lanes>(t: L) -> L {
    L::select(t.gt(L::splat(0.0)), L::splat(1.0), L::splat(-1.0))
}

impl Lanes for f64 {
    type Mask = bool;
    const ALL: bool = true;

    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }

    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }

    #[inline(always)]
    fn lt(self, other: Self) -> bool {
        self < other
    }

    #[inline(always)]
    fn le(self, other: Self) -> bool {
        self <= other
    }

    #[inline(always)]
    fn gt(self, other: Self) -> bool {
        self > other
    }

    /// By bit masks: the compiler turns a plain `if` on floats into a branch.
    #[inline(always)]
    fn select(mask: bool, a: f64, b: f64) -> f64 {
        let bits = 0u64.wrapping_sub(u64::from(mask));
        f64::from_bits((a.to_bits() & bits) | (b.to_bits() & !bits))
    }
}

/// One bit per lane of [`F64x8`], bit i for lane i.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct Mask8(pub u8);

impl BitAnd for Mask8 {
    type Output = Mask8;
    #[inline(always)]
    fn bitand(self, other: Mask8) -> Mask8 {
        Mask8(self.0 & other.0)
    }
}

impl Not for Mask8 {
    type Output = Mask8;
    #[inline(always)]
    fn not(self) -> Mask8 {
        Mask8(!self.0)
    }
}

impl Mask8 {
    /// True when every lane is set.
    #[inline(always)]
    pub fn all(self) -> bool {
        self.0 == u8::MAX
    }

    /// The lowest lane that is not set, if any.
    #[inline(always)]
    pub fn first_clear(self) -> Option<usize> {
        (!self.all()).then(|| (!self.0).trailing_zeros() as usize)
    }

    /// The lanes' bits spread to the low bit of eight nibbles (lane i to bit 4i), for packing
    /// the per-lane masks of several candidates into one nibble per lane.
    #[inline(always)]
    pub fn nibbles(self) -> u32 {
        let mut x = u32::from(self.0);
        x = (x | (x << 12)) & 0x000F_000F;
        x = (x | (x << 6)) & 0x0303_0303;
        (x | (x << 3)) & 0x1111_1111
    }
}

pub(crate) use imp::F64x8;

/// Particles per group where a pass updates particles in [`F64x8`] lanes, particle k of the
/// group in lane k (the strain passes' Type 1 update, the 2D particle move).
pub(crate) const OCTET: usize = 8;

// Rows and lanes: an octet's particles keep their values as rows (a stress, a velocity), the
// eight-lane passes compute on lanes (one entry of all eight rows).

/// Entries `at .. at + 4` of eight rows as four vectors, entry by entry (particle k in lane k).
#[inline(always)]
pub(crate) fn quad_lanes<R: AsRef<[f64]>>(rows: &[R; OCTET], at: usize) -> [F64x8; 4] {
    F64x8::from_quads(|k| {
        *rows[k].as_ref()[at..]
            .first_chunk()
            .expect("four entries from `at`")
    })
}

/// Entry `at` of eight rows in lanes.
#[inline(always)]
pub(crate) fn entry_lanes<R: AsRef<[f64]>>(rows: &[R; OCTET], at: usize) -> F64x8 {
    F64x8::from_fn(|k| rows[k].as_ref()[at])
}

/// The inverse of [`quad_lanes`]: lane k of `entries` into entries `at .. at + 4` of row k.
#[inline(always)]
pub(crate) fn store_quad<R: AsMut<[f64]>>(rows: &mut [R; OCTET], at: usize, entries: &[F64x8; 4]) {
    F64x8::to_quads(entries, |k, quad| {
        rows[k].as_mut()[at..at + 4].copy_from_slice(&quad)
    });
}

/// The inverse of [`entry_lanes`].
#[inline(always)]
pub(crate) fn store_entry<R: AsMut<[f64]>>(rows: &mut [R; OCTET], at: usize, entry: F64x8) {
    for (row, value) in rows.iter_mut().zip(entry.to_array()) {
        row.as_mut()[at] = value;
    }
}

/// Lane k set when lane k of every entry is finite.
#[inline(always)]
pub(crate) fn finite_lanes(entries: &[F64x8]) -> Mask8 {
    let infinity = F64x8::splat(f64::INFINITY);
    entries
        .iter()
        .fold(Mask8(u8::MAX), |m, s| m & s.abs().lt(infinity))
}

pub(crate) use quad::{F64x4, LineVectors};

/// Four lanes for 3D nodal vectors: a node's three components and one lane past them.
///
/// A 3D vector fills three lanes of a 256-bit register; loaded as four (the fourth is the next
/// node's x component, carried through and dropped), each multiply-add of a gather is one
/// instruction instead of a two-lane and a one-lane operation with the shuffles between them.
/// The three lanes that matter see the operations of the three-component code, in its order.
mod quad {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    use std::arch::x86_64::*;
    use std::ops::{Add, Mul};

    /// Four f64 lanes.
    #[derive(Clone, Copy)]
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    pub(crate) struct F64x4(__m256d);

    /// Four f64 lanes.
    #[derive(Clone, Copy)]
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    pub(crate) struct F64x4([f64; 4]);

    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    impl F64x4 {
        /// `x` in every lane.
        #[inline(always)]
        pub fn splat(x: f64) -> Self {
            // SAFETY (every intrinsic in these impls): compiled only where AVX is enabled for
            // the whole build, so the instructions exist wherever the binary runs.
            F64x4(unsafe { _mm256_set1_pd(x) })
        }

        /// The lanes of `x`.
        #[inline(always)]
        pub fn from_array(x: [f64; 4]) -> Self {
            // SAFETY: `x` is four readable f64; the load needs no alignment.
            F64x4(unsafe { _mm256_loadu_pd(x.as_ptr()) })
        }

        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            let mut out = [0.0; 4];
            // SAFETY: `out` is four writable f64; the store needs no alignment.
            unsafe { _mm256_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }
    }

    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    impl Add for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn add(self, other: F64x4) -> F64x4 {
            // SAFETY: see `splat`.
            F64x4(unsafe { _mm256_add_pd(self.0, other.0) })
        }
    }

    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    impl Mul for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn mul(self, other: F64x4) -> F64x4 {
            // SAFETY: see `splat`.
            F64x4(unsafe { _mm256_mul_pd(self.0, other.0) })
        }
    }

    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    impl F64x4 {
        /// `x` in every lane.
        #[inline(always)]
        pub fn splat(x: f64) -> Self {
            F64x4([x; 4])
        }

        /// The lanes of `x`.
        #[inline(always)]
        pub fn from_array(x: [f64; 4]) -> Self {
            F64x4(x)
        }

        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 4] {
            self.0
        }
    }

    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    impl Add for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn add(self, other: F64x4) -> F64x4 {
            F64x4(std::array::from_fn(|i| self.0[i] + other.0[i]))
        }
    }

    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    impl Mul for F64x4 {
        type Output = F64x4;
        #[inline(always)]
        fn mul(self, other: F64x4) -> F64x4 {
            F64x4(std::array::from_fn(|i| self.0[i] * other.0[i]))
        }
    }

    impl F64x4 {
        /// `self + a·b` as a multiply then an add (never fused: the results must be those of
        /// the scalar code).
        #[inline(always)]
        pub fn add_product(self, a: F64x4, b: F64x4) -> F64x4 {
            self + a * b
        }

        /// The first three lanes.
        #[inline(always)]
        pub fn xyz(self) -> [f64; 3] {
            let [x, y, z, _] = self.to_array();
            [x, y, z]
        }
    }

    /// The vectors of one window line of a 3D nodal field, node by node as [`F64x4`].
    #[derive(Clone, Copy)]
    pub(crate) enum LineVectors<'a> {
        /// The line's 3·width components and the one after them, read four at a time.
        Padded(&'a [f64]),
        /// A line that ends at the field's last node, which has no component after it.
        Last(&'a [[f64; 3]]),
    }

    impl<'a> LineVectors<'a> {
        /// Nodes `first .. first + width` of `field`.
        #[inline(always)]
        pub fn new(field: &'a [[f64; 3]], first: usize, width: usize) -> Self {
            let start = 3 * first;
            match field.as_flattened().get(start..start + 3 * width + 1) {
                Some(padded) => LineVectors::Padded(padded),
                None => LineVectors::Last(&field[first..first + width]),
            }
        }

        /// Node `k` of the line: its three components, then a lane to drop. Unchecked: with
        /// the line's width known only at run time, a check per node cost the 3D step 6% of
        /// its instructions.
        ///
        /// # Safety
        /// `k` is less than the width the line was made with.
        #[inline(always)]
        pub unsafe fn node(self, k: usize) -> F64x4 {
            match self {
                LineVectors::Padded(padded) => {
                    debug_assert!(3 * k + 4 <= padded.len(), "node {k} beyond the line");
                    // SAFETY: a padded line holds 3 components per node and one more, and k
                    // is one of its nodes (the caller's contract).
                    F64x4::from_array(unsafe { *(padded.as_ptr().add(3 * k) as *const [f64; 4]) })
                }
                LineVectors::Last(nodes) => {
                    let [x, y, z] = nodes[k];
                    F64x4::from_array([x, y, z, 0.0])
                }
            }
        }
    }
}

#[cfg(all(target_arch = "x86_64", target_feature = "avx512f"))]
mod imp {
    //! Eight lanes in one AVX-512 register.
    //!
    //! SAFETY (every `unsafe` block below that calls an intrinsic): the `cfg` on this module
    //! compiles it only where AVX-512F is enabled for the whole build, so the instructions
    //! exist on every machine the binary is built for.

    use super::{Lanes, Mask8};
    use std::arch::x86_64::*;
    use std::ops::{Add, Div, Mul, Neg, Sub};

    /// Eight f64 lanes.
    #[derive(Clone, Copy)]
    pub(crate) struct F64x8(__m512d);

    impl F64x8 {
        /// The lanes of `x`.
        #[inline(always)]
        pub fn from_array(x: [f64; 8]) -> Self {
            // SAFETY: `x` is eight readable f64; the load needs no alignment.
            F64x8(unsafe { _mm512_loadu_pd(x.as_ptr()) })
        }

        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 8] {
            let mut out = [0.0; 8];
            // SAFETY: `out` is eight writable f64; the store needs no alignment.
            unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) };
            out
        }

        /// Writes the lanes to `out`.
        #[inline(always)]
        pub fn store(self, out: &mut [f64; 8]) {
            // SAFETY: `out` is eight writable f64; the store needs no alignment.
            unsafe { _mm512_storeu_pd(out.as_mut_ptr(), self.0) };
        }

        /// Lane k from `lane(k)`: one value per particle of an octet, read where it lies.
        #[inline(always)]
        pub fn from_fn(lane: impl Fn(usize) -> f64) -> Self {
            let mut values = [0.0; 8];
            for (k, value) in values.iter_mut().enumerate() {
                *value = lane(k);
            }
            Self::from_array(values)
        }

        /// `x` in lanes `k..k + 4` (those below 8), zero in the others; `k` ≤ 4.
        #[inline(always)]
        pub fn placed(x: &[f64; 4], k: usize) -> Self {
            // SAFETY: `x` is four readable f64; see the module comment for the rest.
            unsafe {
                let v = _mm512_castpd_si512(_mm512_zextpd256_pd512(_mm256_loadu_pd(x.as_ptr())));
                let zero = _mm512_setzero_si512();
                // The 16 lanes (v, zero) shifted down by 8 − k: lane j holds v[j − k].
                let placed = match k {
                    0 => v,
                    1 => _mm512_alignr_epi64::<7>(v, zero),
                    2 => _mm512_alignr_epi64::<6>(v, zero),
                    3 => _mm512_alignr_epi64::<5>(v, zero),
                    _ => _mm512_alignr_epi64::<4>(v, zero),
                };
                F64x8(_mm512_castsi512_pd(placed))
            }
        }

        /// Per lane, the value truncated toward zero.
        #[inline(always)]
        pub fn trunc(self) -> Self {
            // SAFETY: see the module comment.
            F64x8(unsafe {
                _mm512_roundscale_pd::<{ _MM_FROUND_TO_ZERO | _MM_FROUND_NO_EXC }>(self.0)
            })
        }

        /// Per lane, the smaller of two values that are not NaN.
        #[inline(always)]
        pub fn min(self, other: Self) -> Self {
            // SAFETY: see the module comment.
            F64x8(unsafe { _mm512_min_pd(self.0, other.0) })
        }

        /// The four values of lane i in `s` and in `ds` as one vector per lane:
        /// `out[i] = [s[0][i] … s[3][i], ds[0][i] … ds[3][i]]`, by register shuffles (two 4×8
        /// transposes) instead of 64 scalar stores.
        #[inline(always)]
        pub fn transpose_rows(s: &[F64x8; 4], ds: &[F64x8; 4]) -> [F64x8; 8] {
            // SAFETY: see the module comment.
            unsafe { Self::transpose_rows_avx512(s, ds) }
        }

        /// [`transpose_rows`](Self::transpose_rows), on AVX-512.
        #[inline(always)]
        unsafe fn transpose_rows_avx512(s: &[F64x8; 4], ds: &[F64x8; 4]) -> [F64x8; 8] {
            // unpacklo/hi pair neighbouring values within each 128-bit lane: lo(a, b) =
            // [a0 b0 a2 b2 a4 b4 a6 b6], hi(a, b) = [a1 b1 a3 b3 …].
            let pairs = |v: &[F64x8; 4]| unsafe {
                [
                    _mm512_unpacklo_pd(v[0].0, v[1].0),
                    _mm512_unpackhi_pd(v[0].0, v[1].0),
                    _mm512_unpacklo_pd(v[2].0, v[3].0),
                    _mm512_unpackhi_pd(v[2].0, v[3].0),
                ]
            };
            let (sp, dp) = (pairs(s), pairs(ds));
            // From the pairs of lanes 2j (or 2j + 1): the four values of two lanes side by
            // side, [lane 2j | lane 2j + 2] for j in {0, 2}.
            let low = _mm512_set_epi64(11, 10, 3, 2, 9, 8, 1, 0);
            let high = _mm512_set_epi64(15, 14, 7, 6, 13, 12, 5, 4);
            let mut out = [F64x8(_mm512_setzero_pd()); 8];
            for parity in 0..2 {
                let (s01, s23, d01, d23) = (sp[parity], sp[2 + parity], dp[parity], dp[2 + parity]);
                for (half, index) in [low, high].into_iter().enumerate() {
                    let s_rows = _mm512_permutex2var_pd(s01, index, s23);
                    let d_rows = _mm512_permutex2var_pd(d01, index, d23);
                    // [s of lane a | ds of lane a] and the same for lane a + 2.
                    let first = _mm512_shuffle_f64x2::<0b01_00_01_00>(s_rows, d_rows);
                    let second = _mm512_shuffle_f64x2::<0b11_10_11_10>(s_rows, d_rows);
                    let lane = 4 * half + parity;
                    out[lane] = F64x8(first);
                    out[lane + 2] = F64x8(second);
                }
            }
            out
        }

        /// Eight four-value rows as four vectors of one entry each: `out[c]` holds entry c of
        /// rows(0) … rows(7), by register shuffles (four 256-bit inserts, four unpacks, four
        /// two-source permutes) instead of 32 single-lane loads.
        #[inline(always)]
        pub fn from_quads(rows: impl Fn(usize) -> [f64; 4]) -> [F64x8; 4] {
            // SAFETY: see the module comment; every load reads one row's four f64.
            unsafe {
                let row = |k: usize| _mm256_loadu_pd(rows(k).as_ptr());
                // pair[k] = [row k | row k + 4].
                let pair: [__m512d; 4] = std::array::from_fn(|k| {
                    _mm512_insertf64x4::<1>(_mm512_castpd256_pd512(row(k)), row(k + 4))
                });
                // [r0.0 r1.0 r0.2 r1.2 | r4.0 r5.0 r4.2 r5.2] and the like.
                let even01 = _mm512_unpacklo_pd(pair[0], pair[1]);
                let odd01 = _mm512_unpackhi_pd(pair[0], pair[1]);
                let even23 = _mm512_unpacklo_pd(pair[2], pair[3]);
                let odd23 = _mm512_unpackhi_pd(pair[2], pair[3]);
                let (low, high) = quad_indices();
                [
                    F64x8(_mm512_permutex2var_pd(even01, low, even23)),
                    F64x8(_mm512_permutex2var_pd(odd01, low, odd23)),
                    F64x8(_mm512_permutex2var_pd(even01, high, even23)),
                    F64x8(_mm512_permutex2var_pd(odd01, high, odd23)),
                ]
            }
        }

        /// The inverse of [`from_quads`](Self::from_quads): hands `rows` each row k, lane k
        /// of `entries[0]` … `entries[3]`.
        #[inline(always)]
        pub fn to_quads(entries: &[F64x8; 4], mut rows: impl FnMut(usize, [f64; 4])) {
            // SAFETY: see the module comment; every store writes one local row's four f64.
            unsafe {
                let (low, high) = quad_indices();
                let [e0, e1, e2, e3] = entries.map(|e| e.0);
                // The permutes of `from_quads` are their own inverse here.
                let even01 = _mm512_permutex2var_pd(e0, low, e2);
                let even23 = _mm512_permutex2var_pd(e0, high, e2);
                let odd01 = _mm512_permutex2var_pd(e1, low, e3);
                let odd23 = _mm512_permutex2var_pd(e1, high, e3);
                let pair = [
                    _mm512_unpacklo_pd(even01, odd01),
                    _mm512_unpackhi_pd(even01, odd01),
                    _mm512_unpacklo_pd(even23, odd23),
                    _mm512_unpackhi_pd(even23, odd23),
                ];
                for (k, pair) in pair.into_iter().enumerate() {
                    let (mut low, mut high) = ([0.0; 4], [0.0; 4]);
                    _mm256_storeu_pd(low.as_mut_ptr(), _mm512_castpd512_pd256(pair));
                    _mm256_storeu_pd(high.as_mut_ptr(), _mm512_extractf64x4_pd::<1>(pair));
                    rows(k, low);
                    rows(k + 4, high);
                }
            }
        }
    }

    /// The two-source permutes of [`F64x8::from_quads`]: lanes 0, 1 and 4, 5 (`low`) or 2, 3
    /// and 6, 7 (`high`) of each 256-bit half of the first source, then of the second.
    #[inline(always)]
    fn quad_indices() -> (__m512i, __m512i) {
        // SAFETY: see the module comment.
        unsafe {
            (
                _mm512_set_epi64(13, 12, 5, 4, 9, 8, 1, 0),
                _mm512_set_epi64(15, 14, 7, 6, 11, 10, 3, 2),
            )
        }
    }

    macro_rules! binary {
        ($trait:ident, $method:ident, $intrinsic:ident) => {
            impl $trait for F64x8 {
                type Output = F64x8;
                #[inline(always)]
                fn $method(self, other: F64x8) -> F64x8 {
                    // SAFETY: see the module comment.
                    F64x8(unsafe { $intrinsic(self.0, other.0) })
                }
            }
        };
    }
    binary!(Add, add, _mm512_add_pd);
    binary!(Sub, sub, _mm512_sub_pd);
    binary!(Mul, mul, _mm512_mul_pd);
    binary!(Div, div, _mm512_div_pd);

    impl Neg for F64x8 {
        type Output = F64x8;
        /// Flips the sign bit, as scalar negation does.
        #[inline(always)]
        fn neg(self) -> F64x8 {
            // SAFETY: see the module comment.
            F64x8(unsafe {
                _mm512_castsi512_pd(_mm512_xor_si512(
                    _mm512_castpd_si512(self.0),
                    _mm512_set1_epi64(i64::MIN),
                ))
            })
        }
    }

    impl Lanes for F64x8 {
        type Mask = Mask8;
        const ALL: Mask8 = Mask8(u8::MAX);

        #[inline(always)]
        fn splat(x: f64) -> Self {
            // SAFETY: see the module comment.
            F64x8(unsafe { _mm512_set1_pd(x) })
        }

        #[inline(always)]
        fn abs(self) -> Self {
            // SAFETY: see the module comment.
            F64x8(unsafe { _mm512_abs_pd(self.0) })
        }

        #[inline(always)]
        fn lt(self, other: Self) -> Mask8 {
            // SAFETY: see the module comment.
            Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, other.0) })
        }

        #[inline(always)]
        fn le(self, other: Self) -> Mask8 {
            // SAFETY: see the module comment.
            Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_LE_OQ>(self.0, other.0) })
        }

        #[inline(always)]
        fn gt(self, other: Self) -> Mask8 {
            // SAFETY: see the module comment.
            Mask8(unsafe { _mm512_cmp_pd_mask::<_CMP_GT_OQ>(self.0, other.0) })
        }

        #[inline(always)]
        fn select(mask: Mask8, a: Self, b: Self) -> Self {
            // blend(k, b, a) takes a where bit k is set.
            // SAFETY: see the module comment.
            F64x8(unsafe { _mm512_mask_blend_pd(mask.0, b.0, a.0) })
        }
    }
}

#[cfg(not(all(target_arch = "x86_64", target_feature = "avx512f")))]
mod imp {
    //! Eight lanes as an array, lane by lane through the `f64` operations.
    pub(crate) use super::portable::F64x8;
}

/// [`F64x8`] as a plain array: the form for machines without AVX-512, and the reference the
/// tests hold the AVX-512 form to.
#[cfg_attr(
    all(target_arch = "x86_64", target_feature = "avx512f"),
    allow(dead_code)
)]
pub(crate) mod portable {
    use super::{Lanes, Mask8};
    use std::ops::{Add, Div, Mul, Neg, Sub};

    /// Eight f64 lanes.
    #[derive(Debug, Clone, Copy, PartialEq)]
    pub(crate) struct F64x8([f64; 8]);

    impl F64x8 {
        /// The lanes of `x`.
        #[inline(always)]
        pub fn from_array(x: [f64; 8]) -> Self {
            F64x8(x)
        }

        /// The lanes as an array.
        #[inline(always)]
        pub fn to_array(self) -> [f64; 8] {
            self.0
        }

        /// Lane k from `lane(k)`.
        #[inline(always)]
        pub fn from_fn(lane: impl Fn(usize) -> f64) -> Self {
            F64x8(std::array::from_fn(lane))
        }

        /// Eight four-value rows as four vectors of one entry each.
        #[inline(always)]
        pub fn from_quads(rows: impl Fn(usize) -> [f64; 4]) -> [F64x8; 4] {
            let rows: [[f64; 4]; 8] = std::array::from_fn(rows);
            std::array::from_fn(|c| F64x8(std::array::from_fn(|k| rows[k][c])))
        }

        /// The inverse of [`from_quads`](Self::from_quads).
        #[inline(always)]
        pub fn to_quads(entries: &[F64x8; 4], mut rows: impl FnMut(usize, [f64; 4])) {
            for k in 0..8 {
                rows(k, std::array::from_fn(|c| entries[c].0[k]));
            }
        }

        #[inline(always)]
        fn map2(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
            F64x8(std::array::from_fn(|i| f(self.0[i], other.0[i])))
        }

        #[inline(always)]
        fn mask(self, other: Self, f: impl Fn(f64, f64) -> bool) -> Mask8 {
            Mask8((0..8).fold(0, |m, i| m | (u8::from(f(self.0[i], other.0[i])) << i)))
        }

        /// Writes the lanes to `out`.
        #[inline(always)]
        pub fn store(self, out: &mut [f64; 8]) {
            *out = self.0;
        }

        /// `x` in lanes `k..k + 4` (those below 8), zero in the others; `k` ≤ 4.
        #[inline(always)]
        pub fn placed(x: &[f64; 4], k: usize) -> Self {
            F64x8(std::array::from_fn(|j| {
                j.checked_sub(k)
                    .and_then(|i| x.get(i))
                    .copied()
                    .unwrap_or(0.0)
            }))
        }

        /// Per lane, the value truncated toward zero.
        #[inline(always)]
        pub fn trunc(self) -> Self {
            F64x8(self.0.map(f64::trunc))
        }

        /// Per lane, the smaller of two values that are not NaN.
        #[inline(always)]
        pub fn min(self, other: Self) -> Self {
            self.map2(other, f64::min)
        }

        /// `out[i] = [s[0][i] … s[3][i], ds[0][i] … ds[3][i]]`.
        #[inline(always)]
        pub fn transpose_rows(s: &[F64x8; 4], ds: &[F64x8; 4]) -> [F64x8; 8] {
            std::array::from_fn(|i| {
                F64x8(std::array::from_fn(|k| {
                    if k < 4 {
                        s[k].0[i]
                    } else {
                        ds[k - 4].0[i]
                    }
                }))
            })
        }
    }

    impl Add for F64x8 {
        type Output = F64x8;
        #[inline(always)]
        fn add(self, other: F64x8) -> F64x8 {
            self.map2(other, |a, b| a + b)
        }
    }

    impl Sub for F64x8 {
        type Output = F64x8;
        #[inline(always)]
        fn sub(self, other: F64x8) -> F64x8 {
            self.map2(other, |a, b| a - b)
        }
    }

    impl Mul for F64x8 {
        type Output = F64x8;
        #[inline(always)]
        fn mul(self, other: F64x8) -> F64x8 {
            self.map2(other, |a, b| a * b)
        }
    }

    impl Div for F64x8 {
        type Output = F64x8;
        #[inline(always)]
        fn div(self, other: F64x8) -> F64x8 {
            self.map2(other, |a, b| a / b)
        }
    }

    impl Neg for F64x8 {
        type Output = F64x8;
        #[inline(always)]
        fn neg(self) -> F64x8 {
            F64x8(self.0.map(|x| -x))
        }
    }

    impl Lanes for F64x8 {
        type Mask = Mask8;
        const ALL: Mask8 = Mask8(u8::MAX);

        #[inline(always)]
        fn splat(x: f64) -> Self {
            F64x8([x; 8])
        }

        #[inline(always)]
        fn abs(self) -> Self {
            F64x8(self.0.map(f64::abs))
        }

        #[inline(always)]
        fn lt(self, other: Self) -> Mask8 {
            self.mask(other, |a, b| a < b)
        }

        #[inline(always)]
        fn le(self, other: Self) -> Mask8 {
            self.mask(other, |a, b| a <= b)
        }

        #[inline(always)]
        fn gt(self, other: Self) -> Mask8 {
            self.mask(other, |a, b| a > b)
        }

        #[inline(always)]
        fn select(mask: Mask8, a: Self, b: Self) -> Self {
            F64x8(std::array::from_fn(|i| {
                f64::select(mask.0 >> i & 1 != 0, a.0[i], b.0[i])
            }))
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lanes(seed: u64) -> [f64; 8] {
        std::array::from_fn(|i| {
            let k = (seed * 8 + i as u64).wrapping_mul(0x9E37_79B9_7F4A_7C15) >> 11;
            (k as f64 / (1u64 << 53) as f64 - 0.5) * 7.0
        })
    }

    /// Every operation of an eight-lane form gives, lane by lane, the bits of the `f64`
    /// operation (including ±0, exact ties and the transposed rows).
    macro_rules! check_against_scalar {
        ($F64x8:ty) => {{
            type V = $F64x8;
            let bits = |v: V| v.to_array().map(f64::to_bits);
            for seed in 0..50 {
                let (a, mut b) = (lanes(seed), lanes(seed + 1000));
                b[0] = a[0];
                b[1] = -0.0;
                b[2] = a[2].trunc();
                let (x, y) = (V::from_array(a), V::from_array(b));
                let each =
                    |f: fn(f64, f64) -> f64| std::array::from_fn(|i| f(a[i], b[i]).to_bits());
                assert_eq!(bits(x + y), each(|p, q| p + q));
                assert_eq!(bits(x - y), each(|p, q| p - q));
                assert_eq!(bits(x * y), each(|p, q| p * q));
                assert_eq!(bits(x / y), each(|p, q| p / q));
                assert_eq!(bits(-x), a.map(|p| (-p).to_bits()));
                assert_eq!(bits(y.abs()), b.map(|p| p.abs().to_bits()));
                assert_eq!(bits(x.trunc()), a.map(|p| p.trunc().to_bits()));
                assert_eq!(bits(x.min(y)), each(f64::min));
                let mask = |f: fn(f64, f64) -> bool| {
                    Mask8((0..8).fold(0, |m, i| m | (u8::from(f(a[i], b[i])) << i)))
                };
                assert_eq!(x.lt(y), mask(|p, q| p < q));
                assert_eq!(x.le(y), mask(|p, q| p <= q));
                assert_eq!(x.gt(y), mask(|p, q| p > q));
                let m = x.lt(y);
                assert_eq!(
                    bits(V::select(m, x, y)),
                    each(|p, q| if p < q { p } else { q })
                );
                let four = [a[0], a[1], a[2], a[3]];
                for k in 0..=4 {
                    let placed: [f64; 8] =
                        std::array::from_fn(|j| if j >= k && j < k + 4 { a[j - k] } else { 0.0 });
                    assert_eq!(bits(V::placed(&four, k)), placed.map(f64::to_bits));
                }
                let quads: [[f64; 4]; 8] =
                    std::array::from_fn(|k| std::array::from_fn(|c| lanes(seed + 3 * k as u64)[c]));
                let entries = V::from_quads(|k| quads[k]);
                for (c, entry) in entries.iter().enumerate() {
                    assert_eq!(entry.to_array(), quads.map(|row| row[c]));
                }
                let mut back = [[0.0; 4]; 8];
                V::to_quads(&entries, |k, row| back[k] = row);
                assert_eq!(back, quads);
                let s = [0, 1, 2, 3].map(|k| V::from_array(lanes(seed + 10 * k)));
                let ds = [0, 1, 2, 3].map(|k| V::from_array(lanes(seed + 10 * k + 5)));
                let rows = V::transpose_rows(&s, &ds);
                for (i, row) in rows.iter().enumerate() {
                    let row = row.to_array();
                    for k in 0..4 {
                        assert_eq!(row[k], s[k].to_array()[i]);
                        assert_eq!(row[4 + k], ds[k].to_array()[i]);
                    }
                }
            }
        }};
    }

    #[test]
    fn eight_lanes_match_the_scalar_operations_bit_for_bit() {
        check_against_scalar!(super::F64x8);
        check_against_scalar!(portable::F64x8);
    }

    #[test]
    fn four_lanes_match_the_scalar_operations_bit_for_bit() {
        for seed in 0..50 {
            let (a, b, c) = (lanes(seed), lanes(seed + 1000), lanes(seed + 2000));
            let [x, y, z] = [a, b, c].map(|v| F64x4::from_array([v[0], v[1], v[2], v[3]]));
            let sum = z.add_product(x, y).to_array();
            let product = (x * y).to_array();
            for i in 0..4 {
                assert_eq!(sum[i].to_bits(), (c[i] + a[i] * b[i]).to_bits());
                assert_eq!(product[i].to_bits(), (a[i] * b[i]).to_bits());
            }
            assert_eq!((x + y).xyz(), [0, 1, 2].map(|i| a[i] + b[i]));
            assert_eq!(F64x4::splat(a[5]).to_array(), [a[5]; 4]);
        }
    }

    #[test]
    fn line_vectors_give_each_nodes_components_and_read_nothing_past_the_field() {
        let field: Vec<[f64; 3]> = (0..7)
            .map(|i| [i as f64, -(i as f64), 0.5 * i as f64])
            .collect();
        for width in 2..=4 {
            for first in 0..=field.len() - width {
                let line = LineVectors::new(&field, first, width);
                // Only a line through the last node lacks the component after its last node.
                let at_end = first + width == field.len();
                assert_eq!(matches!(line, LineVectors::Last(_)), at_end);
                for k in 0..width {
                    // SAFETY: k < width.
                    assert_eq!(unsafe { line.node(k) }.xyz(), field[first + k]);
                }
            }
        }
    }

    #[test]
    fn nibbles_put_lane_i_at_bit_4i() {
        for m in 0..=255u8 {
            let expected = (0..8).fold(0u32, |x, i| x | (u32::from(m >> i & 1) << (4 * i)));
            assert_eq!(Mask8(m).nibbles(), expected);
        }
    }
}
