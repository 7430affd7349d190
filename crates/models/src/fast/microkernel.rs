//! The register-blocked multiply-accumulate under avn's few-row products
//! ([`super::host::rows_times_matrix`]) and direct convolutions ([`super::conv_direct`]):
//! `G` rows of a left operand times a block of a matrix `m`, `J` SIMD vectors of columns, the
//! `G·J` sums held in registers.
//!
//! Per row `t` of the block, `J` loads of `m` serve `G·J` fused multiply-adds (each row's
//! value broadcast once): with `G = 6, J = 4` the 24 accumulators, the 4 vectors of `m` and a
//! broadcast fit AVX-512's 32 registers and the loop is bound by the FMA units, not by loads.
//! Every sum is one chain in the order of `t`, `o ← a[g][t]·m[t, j] + o`, whatever `G`, `J` and
//! the SIMD width, so callers that keep their own order of blocks get the same bits on every
//! instruction set ([`accumulate_column`] is the same chain for a column outside the vectors).

use pulp::Simd;

/// Rows of the left operand per group for strips of 4 vectors: `GROUP · 4` accumulators fit
/// AVX-512's registers.
pub(super) const GROUP: usize = 6;

/// Rows per group for strips of at most 2 vectors (32 channels on AVX-512): `WIDE_GROUP · 2`
/// accumulators, so that each load of `m` still serves 24 multiply-adds.
pub(super) const WIDE_GROUP: usize = 12;

/// The SIMD vectors of the next strip when `left` vectors of columns remain: 4 while there
/// are, then 2, then 1 (the widths the kernels' callers are compiled for).
pub(super) fn strip_width(left: usize) -> usize {
    match left {
        4.. => 4,
        2 | 3 => 2,
        _ => 1,
    }
}

/// Runs `$body` with the const `$g` bound to `$n` (1 to [`WIDE_GROUP`]; `$n` outside that
/// range runs as 1), for the calls of a kernel generic over its group size.
macro_rules! with_group {
    ($n:expr, $g:ident => $body:expr) => {
        match $n {
            12 => {
                const $g: usize = 12;
                $body
            }
            11 => {
                const $g: usize = 11;
                $body
            }
            10 => {
                const $g: usize = 10;
                $body
            }
            9 => {
                const $g: usize = 9;
                $body
            }
            8 => {
                const $g: usize = 8;
                $body
            }
            7 => {
                const $g: usize = 7;
                $body
            }
            6 => {
                const $g: usize = 6;
                $body
            }
            5 => {
                const $g: usize = 5;
                $body
            }
            4 => {
                const $g: usize = 4;
                $body
            }
            3 => {
                const $g: usize = 3;
                $body
            }
            2 => {
                const $g: usize = 2;
                $body
            }
            _ => {
                const $g: usize = 1;
                $body
            }
        }
    };
}
pub(super) use with_group;

/// `acc[g][v] ← a[g][t]·m[t·cols + j0 + v·L + l] + acc[g][v]` (lane `l` of `L`) for
/// `t = 0, 1, …, a[0].len() − 1` in order: the `G` rows `a` (all of one length) times the block
/// `m` (row stride `cols`), `J` vectors of columns from `j0`.
///
/// # Panics
/// If `m` lacks a row or the columns.
#[inline(always)]
pub(super) fn accumulate<S: Simd, const J: usize, const G: usize>(
    simd: S,
    acc: &mut [[S::f32s; J]; G],
    a: [&[f32]; G],
    m: &[f32],
    cols: usize,
    j0: usize,
) {
    let len = a[0].len();
    let a = a.map(|r| &r[..len]);
    accumulate_by(simd, acc, len, |t, g| a[g][t], |t| &m[t * cols + j0..]);
}

/// [`accumulate`] with its operands given by position: `acc[g][v] ← a(t, g)·m(t)[v·L + l] +
/// acc[g][v]` for `t = 0..len` in order, `m(t)` holding at least `J` vectors.
#[inline(always)]
pub(super) fn accumulate_by<'m, S: Simd, const J: usize, const G: usize>(
    simd: S,
    acc: &mut [[S::f32s; J]; G],
    len: usize,
    a: impl Fn(usize, usize) -> f32,
    m: impl Fn(usize) -> &'m [f32],
) {
    for t in 0..len {
        let mv: [S::f32s; J] = load(simd, m(t));
        for (g, acc) in acc.iter_mut().enumerate() {
            let s = simd.splat_f32s(a(t, g));
            for (o, v) in acc.iter_mut().zip(mv) {
                *o = simd.mul_add_f32s(s, v, *o);
            }
        }
    }
}

/// [`accumulate`]'s chain for one column `j` of `m` and one row `a`: `o ← a[t]·m[t·cols + j] + o`.
#[inline(always)]
pub(super) fn accumulate_column(o: f32, a: &[f32], m: &[f32], cols: usize, j: usize) -> f32 {
    a.iter()
        .enumerate()
        .fold(o, |o, (t, &v)| v.mul_add(m[t * cols + j], o))
}

/// The first `J` SIMD vectors of `src`.
///
/// # Panics
/// If `src` is shorter.
#[inline(always)]
pub(super) fn load<S: Simd, const J: usize>(_simd: S, src: &[f32]) -> [S::f32s; J] {
    let v = S::as_simd_f32s(&src[..J * S::F32_LANES]).0;
    std::array::from_fn(|i| v[i])
}

/// Writes `v` to the first `J` SIMD vectors of `dst`.
///
/// # Panics
/// If `dst` is shorter.
#[inline(always)]
pub(super) fn store<S: Simd, const J: usize>(_simd: S, v: [S::f32s; J], dst: &mut [f32]) {
    for (d, v) in S::as_mut_simd_f32s(&mut dst[..J * S::F32_LANES])
        .0
        .iter_mut()
        .zip(v)
    {
        *d = v;
    }
}
