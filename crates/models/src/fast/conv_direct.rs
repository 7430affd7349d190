//! The convolution's forward, weight gradient and input gradient computed straight from the
//! channels-last input, without a patch matrix: implicit GEMMs on [`super::microkernel`].
//!
//! Forward ([`forward_rows`]): for a group of up to [`GROUP`] output positions ([`WIDE_GROUP`]
//! for 32 channels) and a strip of the output channels, the sums start at the bias and, for
//! each kernel row `ki`, take the `k·c` consecutive input values of each position's patch row
//! ([`ConvGeometry::patch_start`] plus `ki` input rows) as the left operand and the rows
//! `ki·k·c..(ki + 1)·k·c` of `Wᵀ` (`[K, o]`, taps last) as the block. The weight gradient
//! ([`weight_grad_rows`]) and the input gradient ([`input_grad_rows`]) run the same kernel with
//! other operands (their docs). Each value is one chain of fused multiply-adds in a fixed
//! order, so the bits do not depend on the thread count, the grouping or the instruction set.
//! This spares `im2col`'s copy of every input value `k²/s²` times (4× for 8×8/4), the patch
//! gradient's `[n, K]` matrix and the GEMMs' packing per run; the output channels (32 or 64,
//! two or four AVX-512 vectors) make one strip.

use pulp::Simd;

use super::Activation;
use super::conv_geometry::ConvGeometry;
use super::microkernel::{self, GROUP, WIDE_GROUP, with_group};

/// `out` (`[n, o]`, row-major) ← the convolution's outputs at the patch rows `r0..r0 + n` of
/// the batch `x` (`[batch, h, w, c]`), for `Wᵀ` `w_t` (`[K, o]`, taps last) and `bias` (`[o]`);
/// `max(0, ·)` of them with `relu`.
///
/// # Panics
/// If the lengths disagree with `g`.
pub(super) fn forward_rows(
    g: &ConvGeometry,
    x: &[f32],
    w_t: &[f32],
    bias: &[f32],
    r0: usize,
    out: &mut [f32],
    act: Activation,
) {
    assert_eq!(w_t.len(), g.patch_len() * bias.len(), "Wᵀ is [K, o]");
    let ops = Operands {
        g,
        x,
        w_t,
        bias,
        r0,
        act,
    };
    avn_core::simd::arch().dispatch(Direct { ops, out });
}

/// [`forward_rows`]'s inputs.
struct Operands<'a> {
    g: &'a ConvGeometry,
    x: &'a [f32],
    w_t: &'a [f32],
    bias: &'a [f32],
    r0: usize,
    act: Activation,
}

/// [`forward_rows`]'s call, a [`pulp::WithSimd`] (its body compiled for the detected
/// instruction set).
struct Direct<'a> {
    ops: Operands<'a>,
    out: &'a mut [f32],
}

impl pulp::WithSimd for Direct<'_> {
    type Output = ();

    /// Groups of up to [`GROUP`] positions ([`WIDE_GROUP`] where the channels are at most two
    /// vectors); per group, strips of 4, 2 or 1 SIMD vectors of
    /// channels, then the channels outside whole vectors one at a time.
    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Self { ops, out: all } = self;
        let o = ops.bias.len();
        let n = all.len() / o.max(1);
        let vectors = o / S::F32_LANES;
        let group = if vectors >= 4 { GROUP } else { WIDE_GROUP };
        for i0 in (0..n).step_by(group) {
            with_group!((n - i0).min(group), G => {
                let starts: [usize; G] =
                    std::array::from_fn(|i| ops.g.patch_start(ops.r0 + i0 + i));
                let out = &mut all[i0 * o..(i0 + G) * o];
                let mut v = 0;
                while v < vectors {
                    let (j0, width) = (v * S::F32_LANES, microkernel::strip_width(vectors - v));
                    match width {
                        4 => ops.strip::<S, 4, G>(simd, starts, j0, out),
                        2 => ops.strip::<S, 2, G>(simd, starts, j0, out),
                        _ => ops.strip::<S, 1, G>(simd, starts, j0, out),
                    }
                    v += width;
                }
                for (i, row) in out.chunks_exact_mut(o).enumerate() {
                    for (j, y) in row.iter_mut().enumerate().skip(vectors * S::F32_LANES) {
                        let mut s = ops.bias[j];
                        for ki in 0..ops.g.k {
                            let (a, w) = ops.tap_row(starts[i], ki);
                            s = microkernel::accumulate_column(s, a, w, o, j);
                        }
                        *y = if ops.act == Activation::Relu {
                            s.max(0.0)
                        } else {
                            s
                        };
                    }
                }
            });
        }
    }
}

impl Operands<'_> {
    /// Kernel row `ki` of the patch that starts at `start` in `x`, and the rows of `Wᵀ` it
    /// multiplies.
    #[inline(always)]
    fn tap_row(&self, start: usize, ki: usize) -> (&[f32], &[f32]) {
        let span = self.g.k * self.g.c;
        let o = self.bias.len();
        (
            &self.x[start + ki * self.g.w * self.g.c..][..span],
            &self.w_t[ki * span * o..(ki + 1) * span * o],
        )
    }

    /// The outputs of `G` positions (patches at `starts`), `J` vectors of channels from `j0`,
    /// into `out` (`[G, o]`).
    #[inline(always)]
    fn strip<S: Simd, const J: usize, const G: usize>(
        &self,
        simd: S,
        starts: [usize; G],
        j0: usize,
        out: &mut [f32],
    ) {
        let o = self.bias.len();
        let b: [S::f32s; J] = microkernel::load(simd, &self.bias[j0..]);
        let mut acc = [b; G];
        for ki in 0..self.g.k {
            let w = self.tap_row(starts[0], ki).1;
            let a: [&[f32]; G] = starts.map(|s| self.tap_row(s, ki).0);
            microkernel::accumulate(simd, &mut acc, a, w, o, j0);
        }
        let zero = simd.splat_f32s(0.0);
        for (i, acc) in acc.into_iter().enumerate() {
            let acc = if self.act == Activation::Relu {
                acc.map(|v| simd.max_f32s(v, zero))
            } else {
                acc
            };
            microkernel::store(simd, acc, &mut out[i * o + j0..]);
        }
    }
}

/// The weight gradient of the patch rows `r0..r0 + n` of `x` (`[batch, h, w, c]`) for their
/// output gradient `dy` (`[n, o]`): `dW[o, K] = Σ_t dy[t, o] · patch(r0 + t)[K]` (taps last),
/// each value one chain of fused multiply-adds from 0 in the order of `t`, read straight from
/// `x` (no patch matrix).
///
/// Per kernel row, a strip of 3 (or fewer) SIMD vectors of the patch row's `k·c` values is
/// accumulated for [`DW_GROUP`] output channels at once: per `t`, the strip's loads from `x`
/// serve `DW_GROUP · 3` multiply-adds with `dy`'s values broadcast.
///
/// # Panics
/// If the lengths disagree with `g`.
pub(super) fn weight_grad_rows(
    g: &ConvGeometry,
    x: &[f32],
    dy: &[f32],
    r0: usize,
    o: usize,
) -> Vec<f32> {
    let n = dy.len() / o.max(1);
    let starts: Vec<usize> = (0..n).map(|t| g.patch_start(r0 + t)).collect();
    let mut dw = vec![0.0; o * g.patch_len()];
    avn_core::simd::arch().dispatch(WeightGrad {
        g,
        x,
        dy,
        starts: &starts,
        o,
        dw: &mut dw,
    });
    dw
}

/// Output channels per group of [`weight_grad_rows`]: `DW_GROUP · 3` accumulators.
const DW_GROUP: usize = 8;

/// [`weight_grad_rows`]'s call, a [`pulp::WithSimd`].
struct WeightGrad<'a> {
    g: &'a ConvGeometry,
    x: &'a [f32],
    dy: &'a [f32],
    starts: &'a [usize],
    o: usize,
    dw: &'a mut [f32],
}

impl pulp::WithSimd for WeightGrad<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Self {
            g,
            x,
            dy,
            starts,
            o,
            dw,
        } = self;
        let (span, kl, lanes) = (g.k * g.c, g.patch_len(), S::F32_LANES);
        let vectors = span / lanes;
        for ki in 0..g.k {
            // Kernel row `ki` of patch row `t` starts at `starts[t] + off` in `x`.
            let off = ki * g.w * g.c;
            let mut v = 0;
            while v < vectors {
                let j = match vectors - v {
                    3.. => 3,
                    n => n,
                };
                let col = ki * span + v * lanes;
                for o0 in (0..o).step_by(DW_GROUP) {
                    with_group!((o - o0).min(DW_GROUP), G => {
                        let dw = &mut dw[o0 * kl..];
                        let from = off + v * lanes;
                        match j {
                            3 => weight_strip::<S, 3, G>(simd, x, dy, starts, o, o0, from, col, kl, dw),
                            2 => weight_strip::<S, 2, G>(simd, x, dy, starts, o, o0, from, col, kl, dw),
                            _ => weight_strip::<S, 1, G>(simd, x, dy, starts, o, o0, from, col, kl, dw),
                        }
                    });
                }
                v += j;
            }
            for q in vectors * lanes..span {
                for oi in 0..o {
                    dw[oi * kl + ki * span + q] =
                        starts.iter().enumerate().fold(0.0, |s, (t, &st)| {
                            dy[t * o + oi].mul_add(x[st + off + q], s)
                        });
                }
            }
        }
    }
}

/// One strip of [`WeightGrad`]: the `G` output channels from `o0`, `J` vectors of the patch
/// from offset `from` of each patch row (column `col` of `dW`, row stride `kl`; `dw` from row
/// `o0`).
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn weight_strip<S: Simd, const J: usize, const G: usize>(
    simd: S,
    x: &[f32],
    dy: &[f32],
    starts: &[usize],
    o: usize,
    o0: usize,
    from: usize,
    col: usize,
    kl: usize,
    dw: &mut [f32],
) {
    let zero = simd.splat_f32s(0.0);
    let mut acc = [[zero; J]; G];
    microkernel::accumulate_by(
        simd,
        &mut acc,
        starts.len(),
        |t, g| dy[t * o + o0 + g],
        |t| &x[starts[t] + from..],
    );
    for (g, acc) in acc.into_iter().enumerate() {
        microkernel::store(simd, acc, &mut dw[g * kl + col..]);
    }
}

/// Adds the input gradient of the patch rows of a run of whole images to their `dx`
/// (`[images, h, w, c]`) for their output gradient `dy` (`[n, o]`, row `t` the run's patch row
/// `t`) and the taps-last weight `w` (`[o, K]`): `dx[patch(t)] += Σ_o dy[t, o] · w[o, K]`,
/// without the whole patch-gradient matrix.
///
/// For a group of up to [`GROUP`] patch rows, strips of SIMD vectors of the patch gradient are
/// summed over the output channels, each value one chain of fused multiply-adds from 0, into
/// the group's `[G, K]` block (in L1); the block's rows are then added to `dx` in order, as
/// `col2im` adds them. Where the stride is below the kernel the patches overlap, and every
/// element of `dx` takes its terms in the order of the patch rows, whatever the strips, the
/// thread count and the instruction set.
///
/// # Panics
/// If the lengths disagree with `g`.
pub(super) fn input_grad_rows(g: &ConvGeometry, dy: &[f32], w: &[f32], o: usize, dx: &mut [f32]) {
    assert_eq!(w.len(), o * g.patch_len(), "w is [o, K]");
    assert_eq!(
        dy.len() * g.image_len(),
        dx.len() * g.positions() * o,
        "dy and dx hold the same images"
    );
    avn_core::simd::arch().dispatch(InputGrad { g, dy, w, o, dx });
}

/// [`input_grad_rows`]'s call, a [`pulp::WithSimd`].
struct InputGrad<'a> {
    g: &'a ConvGeometry,
    dy: &'a [f32],
    w: &'a [f32],
    o: usize,
    dx: &'a mut [f32],
}

impl pulp::WithSimd for InputGrad<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: Simd>(self, simd: S) {
        let Self { g, dy, w, o, dx } = self;
        let (span, kl, lanes) = (g.k * g.c, g.patch_len(), S::F32_LANES);
        let vectors = kl / lanes;
        let n = dy.len() / o.max(1);
        let mut block = vec![0.0_f32; GROUP * kl];
        for i0 in (0..n).step_by(GROUP) {
            with_group!((n - i0).min(GROUP), G => {
                let dy = &dy[i0 * o..(i0 + G) * o];
                let block = &mut block[..G * kl];
                let mut v = 0;
                while v < vectors {
                    let op = Strip { dy, o, w, kl, col: v * lanes };
                    let width = microkernel::strip_width(vectors - v);
                    match width {
                        4 => op.store::<S, 4, G>(simd, block),
                        2 => op.store::<S, 2, G>(simd, block),
                        _ => op.store::<S, 1, G>(simd, block),
                    }
                    v += width;
                }
                for q in vectors * lanes..kl {
                    for (r, row) in block.chunks_exact_mut(kl).enumerate() {
                        row[q] = (0..o)
                            .fold(0.0_f32, |s, t| dy[r * o + t].mul_add(w[t * kl + q], s));
                    }
                }
                for (r, row) in block.chunks_exact(kl).enumerate() {
                    let start = g.patch_start(i0 + r);
                    for (ki, src) in row.chunks_exact(span).enumerate() {
                        add_assign(simd, &mut dx[start + ki * g.w * g.c..][..span], src);
                    }
                }
            });
        }
    }
}

/// `dst[i] += src[i]`, SIMD vectors then the rest.
#[inline(always)]
fn add_assign<S: Simd>(simd: S, dst: &mut [f32], src: &[f32]) {
    let (dv, dt) = S::as_mut_simd_f32s(dst);
    let (sv, st) = S::as_simd_f32s(src);
    for (d, s) in dv.iter_mut().zip(sv) {
        *d = simd.add_f32s(*d, *s);
    }
    for (d, s) in dt.iter_mut().zip(st) {
        *d += s;
    }
}

/// One strip of [`InputGrad`]: `dy` holds the group's rows, `w`'s columns from `col`.
struct Strip<'a> {
    dy: &'a [f32],
    o: usize,
    w: &'a [f32],
    kl: usize,
    col: usize,
}

impl Strip<'_> {
    /// The strip's `J` vectors for the `G` rows of the group, into `block` (`[G, kl]`).
    #[inline(always)]
    fn store<S: Simd, const J: usize, const G: usize>(&self, simd: S, block: &mut [f32]) {
        let Self { dy, o, w, kl, col } = *self;
        let mut acc = [[simd.splat_f32s(0.0); J]; G];
        microkernel::accumulate_by(
            simd,
            &mut acc,
            o,
            |t, r| dy[r * o + t],
            |t| &w[t * kl + col..],
        );
        for (r, acc) in acc.into_iter().enumerate() {
            microkernel::store(simd, acc, &mut block[r * kl + col..]);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use pulp::Simd;

    fn ramp(n: usize, f: f32) -> Vec<f32> {
        (0..n).map(|i| (i as f32 * f).sin()).collect()
    }

    /// `call` for the CPU's widest instruction set, or in scalar code.
    fn dispatch<W: pulp::WithSimd<Output = ()>>(call: W, scalar: bool) {
        if scalar {
            pulp::Scalar.vectorize(call);
        } else {
            avn_core::simd::arch().dispatch(call);
        }
    }

    /// `run` on a copy of `init` with the widest SIMD and with scalar code; asserts that both
    /// give the same bits and returns the result.
    fn same_bits(init: &[f32], run: impl Fn(&mut [f32], bool)) -> Vec<f32> {
        let (mut wide, mut scalar) = (init.to_vec(), init.to_vec());
        run(&mut wide, false);
        run(&mut scalar, true);
        assert!(
            wide.iter()
                .zip(&scalar)
                .all(|(a, b)| a.to_bits() == b.to_bits())
        );
        wide
    }

    /// `[n, K]` patch rows from `r0`, as `im2col` gathers them.
    fn patches(g: &ConvGeometry, x: &[f32], r0: usize, n: usize) -> Vec<f32> {
        g.im2col(x, r0..r0 + n)
    }

    /// Sizes for which every path runs on AVX-512: 117 output channels (strips of 4, 2 and 1
    /// vectors and 5 scalar channels), 37 (at most two vectors: the wide groups), 64; patch rows
    /// of 85 values (dW strips of 3 and 2 vectors and 5 scalar values), 15 (scalar only) and
    /// 64; partial groups; runs that start inside an image.
    fn geometries() -> [(ConvGeometry, usize); 3] {
        [
            (ConvGeometry::new(17, 11, 9, 5, 2).expect("fits"), 117),
            (ConvGeometry::new(5, 11, 9, 3, 2).expect("fits"), 37),
            (ConvGeometry::new(16, 10, 10, 4, 2).expect("fits"), 64),
        ]
    }

    #[test]
    fn direct_forward_is_the_patch_product_on_every_instruction_set() {
        for (g, o) in geometries() {
            forward_case(g, o);
        }
    }

    fn forward_case(g: ConvGeometry, o: usize) {
        let kl = g.patch_len();
        let x = ramp(3 * g.image_len(), 0.37);
        let w = ramp(o * kl, 0.11);
        let bias = ramp(o, 0.7);
        let w_t = g.taps_last_transposed(&w);
        let taps = g.taps_last(&w);
        let (r0, n) = (7, 2 * g.positions() - 3);
        let cols = patches(&g, &x, r0, n);
        for act in [Activation::Identity, Activation::Relu] {
            let wide = same_bits(&vec![f32::NAN; n * o], |out, scalar| {
                let ops = Operands {
                    g: &g,
                    x: &x,
                    w_t: &w_t,
                    bias: &bias,
                    r0,
                    act,
                };
                dispatch(Direct { ops, out }, scalar);
            });
            for r in 0..n {
                for j in 0..o {
                    let want: f64 = f64::from(bias[j])
                        + (0..kl)
                            .map(|q| f64::from(cols[r * kl + q]) * f64::from(taps[j * kl + q]))
                            .sum::<f64>();
                    let want = if act == Activation::Relu {
                        want.max(0.0)
                    } else {
                        want
                    };
                    let got = f64::from(wide[r * o + j]);
                    assert!(
                        (got - want).abs() < 1e-5 * want.abs().max(1.0),
                        "{got} vs {want}"
                    );
                }
            }
        }
    }

    #[test]
    fn direct_gradients_are_the_patch_products_on_every_instruction_set() {
        for (g, o) in geometries() {
            weight_case(g, o);
        }
    }

    fn weight_case(g: ConvGeometry, o: usize) {
        let kl = g.patch_len();
        let x = ramp(3 * g.image_len(), 0.29);
        let (r0, n) = (4, 2 * g.positions() + 1);
        let dy = ramp(n * o, 0.13);
        let cols = patches(&g, &x, r0, n);
        let starts: Vec<usize> = (0..n).map(|t| g.patch_start(r0 + t)).collect();
        let wide = same_bits(&vec![f32::NAN; o * kl], |dw, scalar| {
            let (x, dy, starts) = (&x, &dy, &starts);
            dispatch(
                WeightGrad {
                    g: &g,
                    x,
                    dy,
                    starts,
                    o,
                    dw,
                },
                scalar,
            );
        });
        assert_eq!(weight_grad_rows(&g, &x, &dy, r0, o), wide);
        for oi in 0..o {
            for q in 0..kl {
                let want: f64 = (0..n)
                    .map(|t| f64::from(dy[t * o + oi]) * f64::from(cols[t * kl + q]))
                    .sum();
                let got = f64::from(wide[oi * kl + q]);
                assert!(
                    (got - want).abs() < 1e-5 * want.abs().max(1.0),
                    "{got} vs {want}"
                );
            }
        }
        // The input gradient of two whole images against col2im of the patch gradient.
        let w = ramp(o * kl, 0.07);
        let dy = ramp(2 * g.positions() * o, 0.19);
        let init = ramp(2 * g.image_len(), 0.5);
        let wide = same_bits(&init, |dx, scalar| {
            dispatch(
                InputGrad {
                    g: &g,
                    dy: &dy,
                    w: &w,
                    o,
                    dx,
                },
                scalar,
            );
        });
        let rows = 2 * g.positions();
        let dcols: Vec<f32> = (0..rows * kl)
            .map(|i| {
                let (t, q) = (i / kl, i % kl);
                (0..o)
                    .map(|oi| f64::from(dy[t * o + oi]) * f64::from(w[oi * kl + q]))
                    .sum::<f64>() as f32
            })
            .collect();
        let mut want = init.clone();
        g.col2im_add(&dcols, &mut want);
        for (got, want) in wide.iter().zip(&want) {
            assert!(
                (got - want).abs() < 1e-4 * want.abs().max(1.0),
                "{got} vs {want}"
            );
        }
    }
}
