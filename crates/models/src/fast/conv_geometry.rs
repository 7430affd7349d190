//! The shape of one "valid" (unpadded) square-kernel convolution, and the two layout moves of
//! the im2col formulation: gathering the input patches into a matrix (`im2col`) and scattering
//! that matrix's gradient back onto the input (`col2im`, the adjoint of `im2col`).
//!
//! # Layouts (all row-major, `f32`)
//! - input `x`: `[batch, c, h, w]` (NCHW);
//! - weight: `[out, c, k, k]`, read as the matrix `[out, K]` with `K = c·k·k`, row `(ci, ki, kj)`;
//! - patch matrix of a run of images `b0..b1`: `[K, n]` with `n = (b1 − b0)·P`, `P = ho·wo`,
//!   column `(b − b0)·P + oh·wo + ow` holding `x[b, ci, oh·s + ki, ow·s + kj]` in row
//!   `(ci·k + ki)·k + kj` (Caffe's column layout, extended across images).

use std::ops::Range;

/// One convolution's sizes: `c × h × w` inputs, `k × k` kernel, stride `s`, no padding.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct ConvGeometry {
    /// Input channels.
    pub(crate) c: usize,
    /// Input height.
    pub(crate) h: usize,
    /// Input width.
    pub(crate) w: usize,
    /// Kernel side.
    pub(crate) k: usize,
    /// Stride, both axes.
    pub(crate) s: usize,
    /// Output height, `(h − k)/s + 1`.
    pub(crate) ho: usize,
    /// Output width, `(w − k)/s + 1`.
    pub(crate) wo: usize,
}

impl ConvGeometry {
    /// The geometry for a `[c, h, w]` input, or `None` when the kernel does not fit or a size
    /// is zero.
    pub(crate) fn new(c: usize, h: usize, w: usize, k: usize, s: usize) -> Option<Self> {
        if c == 0 || k == 0 || s == 0 || h < k || w < k {
            return None;
        }
        Some(Self {
            c,
            h,
            w,
            k,
            s,
            ho: (h - k) / s + 1,
            wo: (w - k) / s + 1,
        })
    }

    /// Rows of the patch matrix, `c·k·k`.
    pub(crate) fn patch_len(&self) -> usize {
        self.c * self.k * self.k
    }

    /// Output positions per image, `ho·wo`.
    pub(crate) fn positions(&self) -> usize {
        self.ho * self.wo
    }

    /// Values per input image, `c·h·w`.
    pub(crate) fn image_len(&self) -> usize {
        self.c * self.h * self.w
    }

    /// Offsets into an input plane of each output position's top-left tap, `(oh·s)·w + ow·s`,
    /// in position order. Tap `(ki, kj)` of channel `ci` adds [`Self::row_offset`].
    fn position_offsets(&self) -> Vec<usize> {
        let (s, w) = (self.s, self.w);
        (0..self.ho)
            .flat_map(|oh| (0..self.wo).map(move |ow| oh * s * w + ow * s))
            .collect()
    }

    /// The offset in an input image of patch row `(ci, ki, kj)`'s tap at the origin.
    fn row_offset(&self, ci: usize, ki: usize, kj: usize) -> usize {
        (ci * self.h + ki) * self.w + kj
    }

    /// Gathers images `images` of `x` (`[batch, c, h, w]`) into the `[K, n]` patch matrix (see
    /// the module's layouts).
    ///
    /// One gather per (row, image) through a table of position offsets: no loop per output
    /// row, which costs more than the copy itself for the spectrogram's few columns.
    ///
    /// # Panics
    /// If `x` lacks the images.
    pub(crate) fn im2col(&self, x: &[f32], images: Range<usize>) -> Vec<f32> {
        let offsets = self.position_offsets();
        let reach = offsets.last().map_or(0, |o| o + 1);
        let il = self.image_len();
        let mut cols = Vec::with_capacity(self.patch_len() * images.len() * self.positions());
        for ci in 0..self.c {
            for ki in 0..self.k {
                for kj in 0..self.k {
                    let row = self.row_offset(ci, ki, kj);
                    for b in images.clone() {
                        let src = &x[b * il + row..][..reach];
                        // Every offset is below `reach`, so `get` never misses; unlike
                        // indexing it cannot panic, which lets `extend` keep its length in a
                        // register (15–35 % faster here).
                        cols.extend(offsets.iter().map(|&o| src.get(o).copied().unwrap_or(0.0)));
                    }
                }
            }
        }
        cols
    }

    /// Adds the patch-matrix gradient `cols` (`[K, n]` for `dx.len() / image_len` images) onto
    /// those images' input gradient `dx` (`[images, c, h, w]`): the adjoint of [`Self::im2col`].
    ///
    /// # Panics
    /// If the lengths disagree.
    pub(crate) fn col2im_add(&self, cols: &[f32], dx: &mut [f32]) {
        let offsets = self.position_offsets();
        let reach = offsets.last().map_or(0, |o| o + 1);
        let (p, il) = (self.positions(), self.image_len());
        let images = dx.len() / il;
        assert_eq!(dx.len(), images * il, "input gradient size");
        let n = images * p;
        assert_eq!(cols.len(), self.patch_len() * n, "patch matrix size");
        let mut rows = cols.chunks_exact(n);
        for ci in 0..self.c {
            for ki in 0..self.k {
                for kj in 0..self.k {
                    let row = self.row_offset(ci, ki, kj);
                    let src_row = rows.next().expect("one row per (c, ki, kj)");
                    for (b, src) in src_row.chunks_exact(p).enumerate() {
                        let dst = &mut dx[b * il + row..][..reach];
                        for (&o, v) in offsets.iter().zip(src) {
                            if let Some(d) = dst.get_mut(o) {
                                *d += *v;
                            }
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ramp(n: usize) -> Vec<f32> {
        (0..n).map(|i| (i as f32 * 0.37).sin()).collect()
    }

    #[test]
    fn geometry_refuses_kernels_that_do_not_fit() {
        assert!(ConvGeometry::new(1, 4, 8, 5, 1).is_none());
        assert!(ConvGeometry::new(1, 8, 8, 3, 0).is_none());
        let g = ConvGeometry::new(2, 65, 26, 5, 2).expect("fits");
        assert_eq!((g.ho, g.wo, g.patch_len()), (31, 11, 50));
    }

    #[test]
    fn im2col_picks_the_strided_patch_values() {
        let g = ConvGeometry::new(2, 9, 7, 3, 2).expect("fits");
        let x = ramp(3 * g.image_len());
        let cols = g.im2col(&x, 1..3);
        assert_eq!(cols.len(), g.patch_len() * 2 * g.positions());
        let n = 2 * g.positions();
        for bi in 0..2 {
            for ci in 0..2 {
                for (ki, kj) in [(0, 0), (1, 2), (2, 1)] {
                    for (oh, ow) in [(0, 0), (3, 2), (2, 1)] {
                        let row = (ci * 3 + ki) * 3 + kj;
                        let col = bi * g.positions() + oh * g.wo + ow;
                        let xi = (((bi + 1) * 2 + ci) * 9 + oh * 2 + ki) * 7 + ow * 2 + kj;
                        assert_eq!(cols[row * n + col], x[xi]);
                    }
                }
            }
        }
    }

    /// `col2im_add` is the adjoint of `im2col`: ⟨im2col(x), y⟩ = ⟨x, col2im(y)⟩.
    #[test]
    fn col2im_is_the_adjoint_of_im2col() {
        for (c, h, w, k, s) in [
            (1, 12, 12, 8, 4),
            (3, 11, 9, 3, 1),
            (2, 13, 10, 5, 2),
            (2, 17, 16, 8, 5),
        ] {
            let g = ConvGeometry::new(c, h, w, k, s).expect("fits");
            let x = ramp(2 * g.image_len());
            let y: Vec<f32> = ramp(g.patch_len() * 2 * g.positions() + 5)[5..].to_vec();
            let cols = g.im2col(&x, 0..2);
            let lhs: f64 = cols.iter().zip(&y).map(|(a, b)| f64::from(a * b)).sum();
            let mut dx = vec![0.0; x.len()];
            g.col2im_add(&y, &mut dx);
            let rhs: f64 = x.iter().zip(&dx).map(|(a, b)| f64::from(a * b)).sum();
            assert!(
                (lhs - rhs).abs() < 1e-4 * lhs.abs().max(1.0),
                "{lhs} vs {rhs}"
            );
        }
    }
}
