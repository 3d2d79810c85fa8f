//! Large working arrays on memory the kernel may back with huge pages.
//!
//! The landmark floods of the router read a table of 96 bytes a cell (1.6
//! GB on a 4096² map) and an 8-byte label a cell in wavefront order: on
//! 4 KiB pages nearly every table access misses the TLB, and first touching
//! the memory costs a page fault every 4 KiB. [`Pages`] maps such an array
//! anonymously (zero-filled) and asks for transparent huge pages
//! (`madvise(MADV_HUGEPAGE)`, Linux; a hint the kernel may ignore, and
//! elsewhere nothing is asked). On the realistic 4096² DEM of
//! `benchmarks/bench_router.py` this made a forward flood about 15 % faster
//! (measured with huge pages for the whole process, `docs/benchmarks.md` §5).

use bytemuck::Pod;
use std::marker::PhantomData;

/// A zero-filled array of `len` values of `T` on its own anonymous mapping.
pub struct Pages<T: Pod> {
    map: memmap2::MmapMut,
    len: usize,
    _of: PhantomData<T>,
}

impl<T: Pod> Pages<T> {
    /// `len` zeros (all bits 0), or `None` when the memory cannot be mapped.
    #[must_use]
    pub fn zeroed(len: usize) -> Option<Self> {
        let bytes = len.checked_mul(std::mem::size_of::<T>())?;
        // A mapping of 0 bytes is refused: map one byte for an empty array.
        let map = memmap2::MmapMut::map_anon(bytes.max(1)).ok()?;
        #[cfg(target_os = "linux")]
        {
            // A hint: without huge pages the array works the same, slower.
            let _ = map.advise(memmap2::Advice::HugePage);
        }
        Some(Self { map, len, _of: PhantomData })
    }

    /// `len` copies of `value`.
    #[must_use]
    pub fn filled(len: usize, value: T) -> Option<Self> {
        let mut pages = Self::zeroed(len)?;
        pages.fill(value);
        Some(pages)
    }
}

impl<T: Pod> Pages<T> {
    /// A copy of `values`.
    #[must_use]
    pub fn from_slice(values: &[T]) -> Option<Self> {
        let mut pages = Self::zeroed(values.len())?;
        pages.copy_from_slice(values);
        Some(pages)
    }
}

impl<T: Pod> Clone for Pages<T> {
    /// A copy on a new mapping.
    ///
    /// # Panics
    /// When the memory for the copy cannot be mapped.
    fn clone(&self) -> Self {
        Self::from_slice(self).expect("memory for a copy of the array")
    }
}

impl<T: Pod + std::fmt::Debug> std::fmt::Debug for Pages<T> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Pages").field("len", &self.len).finish_non_exhaustive()
    }
}

impl<T: Pod> std::ops::Deref for Pages<T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        // A page-aligned mapping of exactly `len · size_of::<T>()` bytes (or one byte when empty).
        bytemuck::cast_slice(&self.map[..self.len * std::mem::size_of::<T>()])
    }
}

impl<T: Pod> std::ops::DerefMut for Pages<T> {
    fn deref_mut(&mut self) -> &mut [T] {
        let bytes = self.len * std::mem::size_of::<T>();
        bytemuck::cast_slice_mut(&mut self.map[..bytes])
    }
}

/// The memory the system could give now (Linux `MemAvailable`), or
/// `None` when it cannot be read.
#[must_use]
pub fn available_bytes() -> Option<u64> {
    let info = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

#[cfg(test)]
#[allow(clippy::float_cmp)] // exact values stored and read back
mod tests {
    use super::Pages;

    #[test]
    fn zeroed_filled_and_empty() {
        let mut a = Pages::<[f32; 3]>::zeroed(5).expect("mapped");
        assert_eq!(a.len(), 5);
        assert!(a.iter().all(|x| *x == [0.0; 3]));
        a[4][2] = 7.5;
        assert_eq!(a[4], [0.0, 0.0, 7.5]);
        let b = Pages::filled(1000, f64::INFINITY).expect("mapped");
        assert!(b.iter().all(|&x| x == f64::INFINITY));
        let e = Pages::<u32>::zeroed(0).expect("mapped");
        assert!(e.is_empty());
        assert!(Pages::<u64>::zeroed(usize::MAX).is_none(), "the byte count overflows");
    }

    #[test]
    #[cfg(target_os = "linux")]
    fn available_memory_is_read() {
        assert!(super::available_bytes().is_some_and(|b| b > 0));
    }
}
