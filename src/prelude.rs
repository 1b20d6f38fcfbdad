//! What `std`'s prelude gives and `core`'s does not, for the `no_std` build: each module of the
//! core says `use crate::prelude::*;`. With `std` on it is empty, so that nothing changes there:
//! std's own `Vec`, `format!` and `f64` methods are the ones used.

#[cfg(not(feature = "std"))]
pub(crate) use alloc::{
    boxed::Box,
    format,
    string::{String, ToString},
    vec,
    vec::Vec,
};

/// The `f64` methods `core` lacks, from `libm` (the crate's one implementation of transcendental
/// functions on every target). Only without `std`; where std is linked anyway (a host build), its
/// inherent methods win and these go unused.
#[cfg(not(feature = "std"))]
#[cfg_attr(not(target_os = "none"), allow(dead_code))]
pub(crate) trait Float: Sized {
    fn sqrt(self) -> Self;
    fn powi(self, n: i32) -> Self;
    fn powf(self, e: Self) -> Self;
    fn floor(self) -> Self;
    fn ceil(self) -> Self;
    fn round(self) -> Self;
    fn exp(self) -> Self;
    fn ln(self) -> Self;
    fn hypot(self, y: Self) -> Self;
}

#[cfg(not(feature = "std"))]
impl Float for f64 {
    fn sqrt(self) -> f64 {
        libm::sqrt(self)
    }
    /// compiler-rt's `__powidf2`, which std's `powi` calls where LLVM does not fold it: the same
    /// products in the same order, so the same bits.
    fn powi(self, n: i32) -> f64 {
        let (mut a, mut b, mut r) = (self, n, 1.0);
        loop {
            if b & 1 != 0 {
                r *= a;
            }
            b /= 2;
            if b == 0 {
                break;
            }
            a *= a;
        }
        if n < 0 { 1.0 / r } else { r }
    }
    fn powf(self, e: f64) -> f64 {
        libm::pow(self, e)
    }
    fn floor(self) -> f64 {
        libm::floor(self)
    }
    fn ceil(self) -> f64 {
        libm::ceil(self)
    }
    fn round(self) -> f64 {
        libm::round(self)
    }
    fn exp(self) -> f64 {
        libm::exp(self)
    }
    fn ln(self) -> f64 {
        libm::log(self)
    }
    fn hypot(self, y: f64) -> f64 {
        libm::hypot(self, y)
    }
}
