//! Fixed-capacity sample windows for streaming estimation.
//!
//! [`Window<S, N>`] is a ring buffer of at most `N` samples on the stack (no allocation):
//!
//! - [`push`](Window::push) appends and, like `heapless::Vec::push`, hands the sample back in
//!   `Err` when the window is full (block windows: estimate, [`clear`](Window::clear), refill);
//! - [`push_sliding`](Window::push_sliding) appends and evicts the oldest sample when full
//!   (sliding windows), returning the evicted one;
//! - [`make_contiguous`](Window::make_contiguous) rotates the storage in place so the samples
//!   are one slice, oldest first, which is what the estimators take.
//!
//! Warm start: every estimator takes the previous window's estimate as its starting point
//! (`warm: Some(&previous)`); on a sliding window, where consecutive windows share most of their
//! samples, Newton then needs one or two steps instead of three or four. The encoder goes
//! further: [`Encoder::slide_ticks`](crate::Encoder::slide_ticks) takes the samples
//! [`push_sliding`](Window::push_sliding) evicted and updates the previous solve's derivatives
//! by them and by the new samples, instead of a pass at the start.
//!
//! ```
//! use ratefuse_core::{Gyro, Window};
//!
//! let gyro = Gyro::new(0.5_f64, 1.0, 0.0)?;
//! let mut w = Window::<f64, 64>::new();
//! let mut previous = None;
//! for k in 0..256 {
//!     let y = 10.0 + 0.3 * ((k * 37 % 101) as f64 / 101.0 - 0.5); // a stand-in for samples
//!     w.push_sliding(y);
//!     if w.is_full() && k % 16 == 15 {
//!         let est = gyro.estimate(w.make_contiguous(), previous.as_ref())?;
//!         previous = Some(est);
//!     }
//! }
//! assert!((previous.unwrap().value - 10.0).abs() < 0.1);
//! # Ok::<(), ratefuse_core::Error>(())
//! ```

use core::iter::Chain;
use core::slice::Iter;

/// A ring buffer holding at most `N` samples.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Window<S, const N: usize> {
    buf: [S; N],
    /// Index of the oldest sample.
    head: usize,
    len: usize,
}

impl<S: Copy + Default, const N: usize> Default for Window<S, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<S: Copy + Default, const N: usize> Window<S, N> {
    /// An empty window.
    pub fn new() -> Self {
        Self { buf: [S::default(); N], head: 0, len: 0 }
    }

    /// The capacity `N`.
    pub const fn capacity(&self) -> usize {
        N
    }

    /// Samples held.
    pub fn len(&self) -> usize {
        self.len
    }

    /// `true` when empty.
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }

    /// `true` when `N` samples are held.
    pub fn is_full(&self) -> bool {
        self.len == N
    }

    /// Empties the window.
    pub fn clear(&mut self) {
        self.head = 0;
        self.len = 0;
    }

    /// Storage index of the `i`-th oldest sample (`i < N`).
    fn slot(&self, i: usize) -> usize {
        let j = self.head + i;
        if j >= N { j - N } else { j }
    }

    /// Appends `sample`, or returns it in `Err` when the window is full.
    ///
    /// # Errors
    /// The rejected sample, when full.
    pub fn push(&mut self, sample: S) -> Result<(), S> {
        if self.len >= N {
            return Err(sample);
        }
        let i = self.slot(self.len);
        match self.buf.get_mut(i) {
            Some(x) => {
                *x = sample;
                self.len += 1;
                Ok(())
            }
            None => Err(sample),
        }
    }

    /// Appends `sample`, evicting and returning the oldest when the window is full. With
    /// `N = 0` the sample itself is returned.
    pub fn push_sliding(&mut self, sample: S) -> Option<S> {
        if self.len < N {
            // cannot fail: there is room
            return self.push(sample).err();
        }
        let head = self.head;
        let Some(x) = self.buf.get_mut(head) else {
            return Some(sample);
        };
        let old = core::mem::replace(x, sample);
        self.head = if head + 1 >= N { 0 } else { head + 1 };
        Some(old)
    }

    /// Removes and returns the oldest sample.
    pub fn pop_oldest(&mut self) -> Option<S> {
        if self.len == 0 {
            return None;
        }
        let old = self.buf.get(self.head).copied();
        self.head = self.slot(1);
        self.len -= 1;
        old
    }

    /// Drops the `k` oldest samples (all of them if `k >= len`), for block hops.
    pub fn discard_oldest(&mut self, k: usize) {
        if k >= self.len {
            self.clear();
        } else {
            self.head = self.slot(k);
            self.len -= k;
        }
    }

    /// The `i`-th oldest sample.
    pub fn get(&self, i: usize) -> Option<&S> {
        if i < self.len { self.buf.get(self.slot(i)) } else { None }
    }

    /// The newest sample.
    pub fn newest(&self) -> Option<&S> {
        self.len.checked_sub(1).and_then(|i| self.get(i))
    }

    /// The samples as two slices, oldest first (the second is empty when contiguous).
    pub fn as_slices(&self) -> (&[S], &[S]) {
        let end = self.head + self.len;
        if end <= N {
            (self.buf.get(self.head..end).unwrap_or(&[]), &[])
        } else {
            let first = self.buf.get(self.head..).unwrap_or(&[]);
            let second = self.buf.get(..end - N).unwrap_or(&[]);
            (first, second)
        }
    }

    /// Iterates oldest first.
    pub fn iter(&self) -> Chain<Iter<'_, S>, Iter<'_, S>> {
        let (a, b) = self.as_slices();
        a.iter().chain(b.iter())
    }

    /// Rotates the storage so the samples form one slice, oldest first, and returns it.
    /// No allocation; `O(N)` moves per `ROTATE_CHUNK` (8) samples of rotation, one `memmove` for
    /// the sliding window's usual rotation by one or two samples.
    pub fn make_contiguous(&mut self) -> &[S] {
        // `head + len > N` implies `head != 0`
        if self.head != 0 {
            rotate_left(&mut self.buf, self.head);
            self.head = 0;
        }
        self.buf.get(..self.len).unwrap_or(&[])
    }
}

/// Samples moved through the stack per pass of [`rotate_left`].
const ROTATE_CHUNK: usize = 8;

/// `buf.rotate_left(k)` (no-op for `k >= buf.len()`, which a window never asks for), in passes
/// of at most [`ROTATE_CHUNK`] samples: the first ones saved, the rest moved down by one
/// `copy_within`, the saved ones put at the end. `core`'s `rotate_left` is the same result at
/// 1.7 kB of Cortex-M4 code for each sample type (three algorithms); this is a few hundred
/// bytes, with no panic path (every bound is checked before it is used).
fn rotate_left<S: Copy + Default>(buf: &mut [S], k: usize) {
    let n = buf.len();
    if k >= n {
        return;
    }
    let mut left = k;
    while left > 0 {
        let step = left.min(ROTATE_CHUNK);
        let mut saved = [S::default(); ROTATE_CHUNK];
        for (s, x) in saved.iter_mut().zip(buf.iter()).take(step) {
            *s = *x;
        }
        buf.copy_within(step.., 0);
        for (x, s) in buf.iter_mut().skip(n - step).zip(saved.iter()) {
            *x = *s;
        }
        left -= step;
    }
}

impl<'a, S: Copy + Default, const N: usize> IntoIterator for &'a Window<S, N> {
    type Item = &'a S;
    type IntoIter = Chain<Iter<'a, S>, Iter<'a, S>>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every rotation of every length up to 3 chunks and a bit, against `core`'s `rotate_left`
    /// (exact: the same permutation of distinct values).
    #[test]
    fn rotate_left_is_cores_rotation() {
        for n in 0..=(3 * ROTATE_CHUNK + 3) {
            for k in 0..n {
                let mut ours: std::vec::Vec<u32> = (0..n as u32).collect();
                let mut expected = ours.clone();
                expected.rotate_left(k);
                rotate_left(&mut ours, k);
                assert_eq!(ours, expected, "n = {n}, k = {k}");
            }
        }
    }

    /// A window of 128 (the firmware's), slid by every count of pushes from 0 to 3 windows
    /// between two `make_contiguous` calls, holds the last 128 samples oldest first; a block
    /// window after `discard_oldest` holds what is left, oldest first.
    #[test]
    fn make_contiguous_gives_the_samples_oldest_first() {
        const N: usize = 128;
        let mut w = Window::<i64, N>::new();
        let mut next = 0_i64;
        for pushes in 0..=3 * N {
            for _ in 0..pushes {
                w.push_sliding(next);
                next += 1;
            }
            let first = (next - w.len() as i64).max(0);
            let expected: std::vec::Vec<i64> = (first..next).collect();
            assert_eq!(w.make_contiguous(), expected.as_slice(), "after {pushes} pushes");
            assert_eq!(w.iter().copied().collect::<std::vec::Vec<_>>(), expected);
        }
        let mut b = Window::<f32, N>::new();
        for k in 0..N {
            assert!(b.push(k as f32).is_ok());
        }
        for hop in [1, ROTATE_CHUNK, ROTATE_CHUNK + 1, N / 2, N - 1] {
            let mut c = b;
            c.discard_oldest(hop);
            let expected: std::vec::Vec<f32> = (hop..N).map(|k| k as f32).collect();
            assert_eq!(c.make_contiguous(), expected.as_slice(), "hop {hop}");
            assert!(c.push(-1.0).is_ok());
            assert_eq!(c.make_contiguous().last(), Some(&-1.0));
        }
    }
}
