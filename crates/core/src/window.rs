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
    /// `O(N)` moves, no allocation.
    pub fn make_contiguous(&mut self) -> &[S] {
        if self.head + self.len > N || self.head != 0 {
            self.buf.rotate_left(self.head.min(N));
            self.head = 0;
        }
        self.buf.get(..self.len).unwrap_or(&[])
    }
}

impl<'a, S: Copy + Default, const N: usize> IntoIterator for &'a Window<S, N> {
    type Item = &'a S;
    type IntoIter = Chain<Iter<'a, S>, Iter<'a, S>>;

    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}
