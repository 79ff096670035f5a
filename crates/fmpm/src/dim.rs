//! The spatial dimension as a type: one generic code path for 2D and 3D.
//!
//! Engine types take `D: Dim`. Plane strain, plane stress (and later axisymmetry) run on [`D2`];
//! 3D runs on [`D3`]. Anything that must be a fixed-size array is an associated type, because
//! stable Rust does no arithmetic on const parameters (see `shared/style.md`, B2).

use crate::tensor_storage::{
    PlanarDefGrad, PlanarStress, StoredDefGrad, StoredStress, TensorRunsMut, TensorsMut,
};
use std::fmt::Debug;
use std::ops::{Index, IndexMut};

mod sealed {
    pub trait Sealed {}
    impl Sealed for super::D2 {}
    impl Sealed for super::D3 {}
}

/// A spatial dimension: 2 or 3.
pub trait Dim: sealed::Sealed + Copy + Debug + Send + Sync + 'static {
    /// Number of spatial axes, used as a value (loop bound, stride) only.
    const N: usize;
    /// A point or vector: `[f64; N]`.
    type Vector: Copy
        + Default
        + Debug
        + PartialEq
        + Send
        + Sync
        + Index<usize, Output = f64>
        + IndexMut<usize>
        + AsRef<[f64]>
        + AsMut<[f64]>;
    /// Integer indices along each axis (cells or nodes): `[usize; N]`.
    type Index: Copy
        + Default
        + Debug
        + PartialEq
        + Eq
        + Send
        + Sync
        + Index<usize, Output = usize>
        + IndexMut<usize>
        + AsRef<[usize]>;
    /// A particle's stress as stored ([`crate::tensor_storage`]): the four in-plane entries in
    /// 2D, all six in 3D.
    type Stress: StoredStress;
    /// A particle's deformation gradient as stored: five entries in 2D, nine in 3D.
    type DefGrad: StoredDefGrad;

    /// The stored tensors of one particle in their layout, for the kernels that update them
    /// in place.
    fn tensors_mut<'a>(
        stress: &'a mut Self::Stress,
        def_grad: &'a mut Self::DefGrad,
    ) -> TensorsMut<'a>;
    /// The stored tensors of a run of particles in their layout, for the kernels that update
    /// several particles at once.
    fn tensor_runs_mut<'a>(
        stress: &'a mut [Self::Stress],
        def_grad: &'a mut [Self::DefGrad],
    ) -> TensorRunsMut<'a>;
    /// The vector with the first `N` entries of `v` (the rest is ignored).
    fn from3(v: [f64; 3]) -> Self::Vector;
    /// `v` as three-component vectors in 3D, `None` in 2D: lets generic code take a 3D-only
    /// path (the four-lane 3D gathers) without a cast.
    fn as_3d(v: &[Self::Vector]) -> Option<&[[f64; 3]]>;
    /// The vector padded with zeros to three components.
    fn to3(v: &Self::Vector) -> [f64; 3] {
        let mut out = [0.0; 3];
        out[..Self::N].copy_from_slice(v.as_ref());
        out
    }
}

/// Two dimensions (plane strain, plane stress; axisymmetric later).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct D2;

/// Three dimensions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct D3;

impl Dim for D2 {
    const N: usize = 2;
    type Vector = [f64; 2];
    type Index = [usize; 2];
    type Stress = PlanarStress;
    type DefGrad = PlanarDefGrad;
    #[inline(always)]
    fn tensors_mut<'a>(s: &'a mut PlanarStress, f: &'a mut PlanarDefGrad) -> TensorsMut<'a> {
        TensorsMut::Planar(s, f)
    }
    fn tensor_runs_mut<'a>(
        stress: &'a mut [PlanarStress],
        def_grad: &'a mut [PlanarDefGrad],
    ) -> TensorRunsMut<'a> {
        TensorRunsMut::Planar(stress, def_grad)
    }
    fn from3(v: [f64; 3]) -> [f64; 2] {
        [v[0], v[1]]
    }
    fn as_3d(_: &[[f64; 2]]) -> Option<&[[f64; 3]]> {
        None
    }
}

impl Dim for D3 {
    const N: usize = 3;
    type Vector = [f64; 3];
    type Index = [usize; 3];
    type Stress = [f64; 6];
    type DefGrad = [f64; 9];
    #[inline(always)]
    fn tensors_mut<'a>(s: &'a mut [f64; 6], f: &'a mut [f64; 9]) -> TensorsMut<'a> {
        TensorsMut::Full(s, f)
    }
    fn tensor_runs_mut<'a>(
        stress: &'a mut [[f64; 6]],
        def_grad: &'a mut [[f64; 9]],
    ) -> TensorRunsMut<'a> {
        TensorRunsMut::Full(stress, def_grad)
    }
    fn from3(v: [f64; 3]) -> [f64; 3] {
        v
    }
    fn as_3d(v: &[[f64; 3]]) -> Option<&[[f64; 3]]> {
        Some(v)
    }
}

/// Dot product of two vectors.
#[inline(always)]
pub fn dot<D: Dim>(a: &D::Vector, b: &D::Vector) -> f64 {
    let mut s = 0.0;
    for k in 0..D::N {
        s += a[k] * b[k];
    }
    s
}

/// `a += s * b`.
#[inline(always)]
pub fn axpy<D: Dim>(a: &mut D::Vector, s: f64, b: &D::Vector) {
    for k in 0..D::N {
        a[k] += s * b[k];
    }
}

/// `s * a`.
#[inline(always)]
pub fn scaled<D: Dim>(s: f64, a: &D::Vector) -> D::Vector {
    let mut out = *a;
    for k in 0..D::N {
        out[k] *= s;
    }
    out
}
