//! Lane arrays that start on a cache line.
//!
//! A `Vec<[f64; 8]>` starts wherever the allocator puts it, 16-byte aligned: then every
//! 64-byte lane array straddles two cache lines, and each AVX-512 load or store of one is
//! split in two, which slows the substep (docs/performance.md §6). These buffers start
//! on a 64-byte boundary, so with 8 lanes every lane array is one cache line (with 4, half
//! of one). Safe code: a `Vec` with a few spare values in front of the first used one.

use std::ops::{Deref, DerefMut};

use super::Lanes;

/// The boundary every buffer starts on: a cache line, one AVX-512 register.
const ALIGN_BYTES: usize = 64;
/// Spare values a buffer may need in front to reach the boundary.
const SPARE: usize = ALIGN_BYTES / size_of::<f64>() - 1;

/// A fixed number of `f64`s starting on a 64-byte boundary.
#[derive(Debug)]
pub struct AlignedF64s {
    data: Vec<f64>,
    start: usize,
    len: usize,
}

impl AlignedF64s {
    /// `len` zeros.
    pub fn zeros(len: usize) -> Self {
        let data = vec![0.0; len + SPARE];
        // A `Vec<f64>` is 8-byte aligned, so the boundary is a whole number of values
        // away, fewer than `SPARE + 1`; the buffer never grows, so it stays put.
        let misalignment = data.as_ptr().addr() % ALIGN_BYTES;
        let start = (ALIGN_BYTES - misalignment) % ALIGN_BYTES / size_of::<f64>();
        AlignedF64s { data, start, len }
    }

    /// A copy of `values`.
    pub fn from_slice(values: &[f64]) -> Self {
        let mut buffer = AlignedF64s::zeros(values.len());
        buffer.copy_from_slice(values);
        buffer
    }
}

impl Clone for AlignedF64s {
    /// A copy in a new allocation, aligned anew.
    fn clone(&self) -> Self {
        AlignedF64s::from_slice(self)
    }
}

impl Deref for AlignedF64s {
    type Target = [f64];

    #[inline(always)]
    fn deref(&self) -> &[f64] {
        &self.data[self.start..self.start + self.len]
    }
}

impl DerefMut for AlignedF64s {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.data[self.start..self.start + self.len]
    }
}

/// A fixed number of lane arrays ([`Lanes`]) starting on a 64-byte boundary: what the
/// batch keeps per point and per edge.
#[derive(Debug, Clone)]
pub struct LaneVec<const L: usize> {
    values: AlignedF64s,
}

impl<const L: usize> LaneVec<L> {
    /// `n` arrays of zeros.
    pub fn zeros(n: usize) -> Self {
        LaneVec {
            values: AlignedF64s::zeros(n * L),
        }
    }

    /// One array per value, the value in every lane.
    pub fn splat(values: &[f64]) -> Self {
        let mut out = LaneVec::zeros(values.len());
        for (lanes, &value) in out.iter_mut().zip(values) {
            *lanes = [value; L];
        }
        out
    }
}

impl<const L: usize> Deref for LaneVec<L> {
    type Target = [Lanes<L>];

    #[inline(always)]
    fn deref(&self) -> &[Lanes<L>] {
        // The length is a multiple of `L`: nothing is left over.
        self.values.as_chunks::<L>().0
    }
}

impl<const L: usize> DerefMut for LaneVec<L> {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [Lanes<L>] {
        self.values.as_chunks_mut::<L>().0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn starts_on_a_cache_line(values: &[f64]) -> bool {
        values.as_ptr().addr().is_multiple_of(ALIGN_BYTES)
    }

    #[test]
    fn buffers_and_their_clones_start_on_a_cache_line_and_keep_their_values() {
        // Several allocations of several sizes, so that some land off the boundary.
        let buffers: Vec<AlignedF64s> = (1..40)
            .map(|n| AlignedF64s::from_slice(&(0..n).map(f64::from).collect::<Vec<_>>()))
            .collect();
        for (n, buffer) in (1..40).zip(&buffers) {
            let copy = buffer.clone();
            for values in [&buffer[..], &copy[..]] {
                assert!(starts_on_a_cache_line(values));
                assert_eq!(values.len(), n as usize);
                assert!(values.iter().zip(0..n).all(|(&v, i)| v == f64::from(i)));
            }
        }
    }

    #[test]
    fn lane_vectors_hold_one_array_per_value() {
        let v: LaneVec<4> = LaneVec::splat(&[1.5, -2.0, 0.0]);
        assert_eq!(&v[..], &[[1.5; 4], [-2.0; 4], [0.0; 4]]);
        assert!(starts_on_a_cache_line(v.as_flattened()));
        let z: LaneVec<8> = LaneVec::zeros(5);
        assert_eq!(z.len(), 5);
        assert!(starts_on_a_cache_line(z.as_flattened()));
        assert!(z.iter().all(|lanes| *lanes == [0.0; 8]));
    }
}
