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

    /// Gathers images `images` of `x` (`[batch, c, h, w]`) into `cols` as the `[K, n]` patch
    /// matrix (see the module's layouts), replacing its contents.
    ///
    /// # Panics
    /// If `x` lacks the images.
    pub(crate) fn im2col(&self, x: &[f32], images: Range<usize>, cols: &mut Vec<f32>) {
        let (wo, s) = (self.wo, self.s);
        cols.clear();
        cols.reserve(self.patch_len() * images.len() * self.positions());
        let plane_len = self.h * self.w;
        for ci in 0..self.c {
            for ki in 0..self.k {
                for kj in 0..self.k {
                    for b in images.clone() {
                        let plane = &x[(b * self.c + ci) * plane_len..][..plane_len];
                        for oh in 0..self.ho {
                            let src = &plane[(oh * s + ki) * self.w + kj..];
                            match s {
                                1 => cols.extend_from_slice(&src[..wo]),
                                2 => gather::<2>(cols, src, wo),
                                4 => gather::<4>(cols, src, wo),
                                _ => cols.extend(src.iter().step_by(s).take(wo)),
                            }
                        }
                    }
                }
            }
        }
    }

    /// Adds the patch-matrix gradient `cols` (`[K, n]` for `dx.len() / image_len` images) onto
    /// those images' input gradient `dx` (`[images, c, h, w]`): the adjoint of [`Self::im2col`].
    ///
    /// # Panics
    /// If the lengths disagree.
    pub(crate) fn col2im_add(&self, cols: &[f32], dx: &mut [f32]) {
        let (p, wo, s) = (self.positions(), self.wo, self.s);
        let images = dx.len() / self.image_len();
        assert_eq!(dx.len(), images * self.image_len(), "input gradient size");
        let n = images * p;
        assert_eq!(cols.len(), self.patch_len() * n, "patch matrix size");
        let mut rows = cols.chunks_exact(n);
        for ci in 0..self.c {
            for ki in 0..self.k {
                for kj in 0..self.k {
                    let row = rows.next().expect("one row per (c, ki, kj)");
                    for (b, src_img) in row.chunks_exact(p).enumerate() {
                        let plane =
                            &mut dx[(b * self.c + ci) * self.h * self.w..][..self.h * self.w];
                        for (oh, src) in src_img.chunks_exact(wo).enumerate() {
                            let dst = &mut plane[(oh * s + ki) * self.w + kj..];
                            match s {
                                1 => {
                                    for (d, v) in dst.iter_mut().zip(src) {
                                        *d += *v;
                                    }
                                }
                                2 => scatter_add::<2>(dst, src),
                                4 => scatter_add::<4>(dst, src),
                                _ => {
                                    for (d, v) in dst.iter_mut().step_by(s).zip(src) {
                                        *d += *v;
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

/// Appends `src[0], src[S], …, src[(n − 1)·S]` to `dst`; `S` a constant so that the compiler
/// turns the strided loads into wide loads and shuffles.
fn gather<const S: usize>(dst: &mut Vec<f32>, src: &[f32], n: usize) {
    let src = &src[..(n - 1) * S + 1];
    dst.extend((0..n).map(|i| src[i * S]));
}

/// `dst[i·S] += src[i]` for every `i` of `src`, `S` a constant (see [`gather`]).
fn scatter_add<const S: usize>(dst: &mut [f32], src: &[f32]) {
    let Some(last) = src.len().checked_sub(1) else {
        return;
    };
    let dst = &mut dst[..last * S + 1];
    for (i, v) in src.iter().enumerate() {
        dst[i * S] += *v;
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
        let mut cols = Vec::new();
        g.im2col(&x, 1..3, &mut cols);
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
            let mut cols = Vec::new();
            g.im2col(&x, 0..2, &mut cols);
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
