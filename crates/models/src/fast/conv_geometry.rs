//! The shape of one "valid" (unpadded) square-kernel convolution, and the layout moves of the
//! im2col formulation: gathering the input patches into a matrix (`im2col`), scattering that
//! matrix's gradient back onto the input (`col2im`, the adjoint of `im2col`), and reordering
//! the weight's taps to match.
//!
//! # Layouts (all row-major, `f32`)
//! - input `x`: `[batch, h, w, c]` (NHWC, channels last), output `[batch, ho, wo, o]`;
//! - weight: PyTorch's `[o, c, k, k]`; the kernels use it reordered to `[o, k, k, c]`
//!   ([`ConvGeometry::taps_last`]), read as the matrix `[o, K]` with `K = k·k·c`, column
//!   `(ki·k + kj)·c + ci`;
//! - patch matrix of the patch rows `r0..r1`: `[r1 − r0, K]`, where patch row `r = b·P + oh·wo
//!   + ow` (`P = ho·wo`) is image `b`'s output position `(oh, ow)` and holds
//!   `x[b, oh·s + ki, ow·s + kj, ci]` in column `(ki·k + kj)·c + ci`; a run of whole images
//!   `b0..b1` is the rows `b0·P..b1·P`.
//!
//! With channels last, one kernel row of a patch (`kj = 0..k`, all channels) is `k·c`
//! consecutive input values, so a patch is `k` slice copies: no per-value index table, and
//! `col2im` is `k` slice additions per patch. The output rows of a run, `[n, o]`, are already
//! the next layer's channels-last input.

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

    /// Values in one kernel row of a patch, `k·c`: consecutive in a channels-last input.
    fn span(&self) -> usize {
        self.k * self.c
    }

    /// The offset in an input image of kernel row `ki` of output position `(oh, ow)`'s patch.
    fn tap_row(&self, oh: usize, ow: usize, ki: usize) -> usize {
        ((oh * self.s + ki) * self.w + ow * self.s) * self.c
    }

    /// The offset in a batch `[batch, h, w, c]` of patch row `r`'s first value (kernel row 0 of
    /// image `r / P`'s position `r % P`); kernel row `ki` starts `ki·w·c` values later.
    pub(crate) fn patch_start(&self, r: usize) -> usize {
        let (b, pos) = (r / self.positions(), r % self.positions());
        b * self.image_len() + self.tap_row(pos / self.wo, pos % self.wo, 0)
    }

    /// Gathers the patch rows `rows` of `x` (`[batch, h, w, c]`) into a `[rows.len(), K]`
    /// patch matrix (see the module's layouts; row `b·P + oh·wo + ow` of the whole batch is
    /// image `b`'s position `(oh, ow)`, so a range may start and end inside an image): `k` slice
    /// copies of `k·c` values per row.
    ///
    /// # Panics
    /// If `x` lacks the rows' images.
    pub(crate) fn im2col(&self, x: &[f32], rows: Range<usize>) -> Vec<f32> {
        let span = self.span();
        let mut cols = Vec::with_capacity(self.patch_len() * rows.len());
        // The first layers' short spans as fixed-size copies (a few vector moves, where a
        // `memcpy` call of 32–40 bytes costs more than the copy).
        match span {
            8 => self.gather::<8>(x, rows, &mut cols),
            10 => self.gather::<10>(x, rows, &mut cols),
            16 => self.gather::<16>(x, rows, &mut cols),
            32 => self.gather::<32>(x, rows, &mut cols),
            _ => self.gather::<0>(x, rows, &mut cols),
        }
        cols
    }

    /// [`Self::im2col`]'s loop, its spans copied as `[f32; N]` when `N` is the span (`0`: any
    /// span, through a slice copy).
    fn gather<const N: usize>(&self, x: &[f32], rows: Range<usize>, cols: &mut Vec<f32>) {
        let (il, span, p) = (self.image_len(), self.span(), self.positions());
        let mut r = rows.start;
        while r < rows.end {
            let (b, first) = (r / p, r % p);
            let last = p.min(first + rows.end - r);
            let img = &x[b * il..][..il];
            for pos in first..last {
                let (oh, ow) = (pos / self.wo, pos % self.wo);
                for ki in 0..self.k {
                    let src = &img[self.tap_row(oh, ow, ki)..][..span];
                    match <&[f32; N]>::try_from(src) {
                        Ok(fixed) if N > 0 => cols.extend_from_slice(fixed),
                        _ => cols.extend_from_slice(src),
                    }
                }
            }
            r += last - first;
        }
    }

    /// Adds the patch-matrix gradient `cols` (`[n, K]` for `dx.len() / image_len` images) onto
    /// those images' input gradient `dx` (`[images, h, w, c]`): the adjoint of
    /// [`Self::im2col`], `k` slice additions per output position.
    ///
    /// # Panics
    /// If the lengths disagree.
    pub(crate) fn col2im_add(&self, cols: &[f32], dx: &mut [f32]) {
        let (p, il, kl, span) = (
            self.positions(),
            self.image_len(),
            self.patch_len(),
            self.span(),
        );
        let images = dx.len() / il;
        assert_eq!(dx.len(), images * il, "input gradient size");
        assert_eq!(cols.len(), kl * images * p, "patch matrix size");
        let mut patches = cols.chunks_exact(kl);
        for img in dx.chunks_exact_mut(il) {
            for oh in 0..self.ho {
                for ow in 0..self.wo {
                    let patch = patches.next().expect("one patch per position");
                    for (ki, src) in patch.chunks_exact(span).enumerate() {
                        let at = self.tap_row(oh, ow, ki);
                        for (d, v) in img[at..at + span].iter_mut().zip(src) {
                            *d += *v;
                        }
                    }
                }
            }
        }
    }

    /// `weight` (`[o, c, k, k]`, PyTorch's order) reordered to `[o, k, k, c]`, the patch
    /// matrix's column order.
    pub(crate) fn taps_last(&self, weight: &[f32]) -> Vec<f32> {
        self.reorder(weight, true)
    }

    /// `weight` (`[o, c, k, k]`, PyTorch's order) as `Wᵀ` `[K, o]` with its rows in the patch
    /// matrix's column order, `(ki·k + kj)·c + ci`: the direct convolution's right operand, in
    /// one pass (rows written in order; the reads of a channel's `k²` taps stay in a few cache
    /// lines per output channel).
    pub(crate) fn taps_last_transposed(&self, weight: &[f32]) -> Vec<f32> {
        let (c, kk, kl) = (self.c, self.k * self.k, self.patch_len());
        let o = weight.len() / kl;
        let mut out = vec![0.0; weight.len()];
        for ci in 0..c {
            for t in 0..kk {
                let row = &mut out[(t * c + ci) * o..][..o];
                for (oi, d) in row.iter_mut().enumerate() {
                    *d = weight[oi * kl + ci * kk + t];
                }
            }
        }
        out
    }

    /// The inverse of [`Self::taps_last`]: `[o, k, k, c]` back to `[o, c, k, k]`.
    pub(crate) fn channels_first(&self, weight: &[f32]) -> Vec<f32> {
        self.reorder(weight, false)
    }

    /// Moves each tap `t = ki·k + kj` of channel `ci` between PyTorch's index `ci·k² + t` and
    /// the taps-last index `t·c + ci` (towards the latter when `to_taps_last`).
    fn reorder(&self, weight: &[f32], to_taps_last: bool) -> Vec<f32> {
        let (c, kk, kl) = (self.c, self.k * self.k, self.patch_len());
        let mut out = vec![0.0; weight.len()];
        for (src, dst) in weight.chunks_exact(kl).zip(out.chunks_exact_mut(kl)) {
            for ci in 0..c {
                for t in 0..kk {
                    let (first, last) = (ci * kk + t, t * c + ci);
                    if to_taps_last {
                        dst[last] = src[first];
                    } else {
                        dst[first] = src[last];
                    }
                }
            }
        }
        out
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
        let cols = g.im2col(&x, g.positions()..3 * g.positions());
        assert_eq!(cols.len(), g.patch_len() * 2 * g.positions());
        let kl = g.patch_len();
        for bi in 0..2 {
            for ci in 0..2 {
                for (ki, kj) in [(0, 0), (1, 2), (2, 1)] {
                    for (oh, ow) in [(0, 0), (3, 2), (2, 1)] {
                        let col = (ki * 3 + kj) * 2 + ci;
                        let row = bi * g.positions() + oh * g.wo + ow;
                        let xi = (((bi + 1) * 9 + oh * 2 + ki) * 7 + ow * 2 + kj) * 2 + ci;
                        assert_eq!(cols[row * kl + col], x[xi]);
                    }
                }
            }
        }
        // A range that starts and ends inside images is the same rows of the whole.
        let p = g.positions();
        let whole = g.im2col(&x, 0..3 * p);
        assert_eq!(g.im2col(&x, 5..p + 7), whole[5 * kl..(p + 7) * kl]);
    }

    #[test]
    fn taps_last_reorders_the_weight_and_channels_first_undoes_it() {
        let g = ConvGeometry::new(3, 9, 9, 2, 1).expect("fits");
        let w = ramp(4 * g.patch_len());
        let t = g.taps_last(&w);
        // o = 1, ci = 2, ki = 1, kj = 0: PyTorch index ((1·3 + 2)·2 + 1)·2 + 0, taps-last
        // index 1·12 + (1·2 + 0)·3 + 2.
        assert_eq!(t[12 + 2 * 3 + 2], w[((3 + 2) * 2 + 1) * 2]);
        assert_eq!(g.channels_first(&t), w);
        // Wᵀ is the taps-last weight transposed.
        let kl = g.patch_len();
        assert_eq!(
            g.taps_last_transposed(&w),
            crate::init::transpose(&t, 4, kl)
        );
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
            let cols = g.im2col(&x, 0..2 * g.positions());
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
