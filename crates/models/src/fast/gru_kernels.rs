//! The masked GRU recurrence ([`crate::MaskedGru`]) fused into one forward and one backward
//! pass on the host, for burn-flex tensors.
//!
//! Per step `t` of `n` sequences, with the input projection `gi = x·W_ih + b_ih` computed
//! beforehand (one GEMM for all steps, by burn):
//! ```text
//! hp = h_{t−1} ⊙ m_t                       (m_t: 0 where an episode starts)
//! gh = hp·W_hh + b_hh                       ([n, 3H]; gates r, z, n in that order)
//! r = σ(gi_r + gh_r)   z = σ(gi_z + gh_z)   c = tanh(gi_n + r ⊙ gh_n)
//! h_t = c + z ⊙ (hp − c)
//! ```
//! The backward runs the steps in reverse with the saved `hp, r, z, c, gh_n`; the weight
//! gradient `dW_hh = Σ_t hpᵀ·dgh` is one GEMM over all steps at the end.
//!
//! The per-step products have only `n` (5–16) rows, where a packing GEMM would copy the whole
//! weight (3 MB for H = 512) every step: [`rows_times_matrix`] streams it instead.
//!
//! # Layouts
//! Row-major `f32`: `gi` `[T·n, 3H]` time-major, `h0` `[n, H]`, `masks` `[T·n]`, `w_hh`
//! `[H, 3H]` (burn's `[in, out]`), `b_hh` `[3H]`, output `[T·n, H]`.

use burn::backend::flex::FlexTensor;

use super::host::{matmul, rows_times_matrix, tensor};

/// The values a backward pass needs, each `[T·n, H]`.
#[derive(Clone, Debug)]
pub(crate) struct GruSaved {
    /// The masked previous state `hp`.
    hp: Vec<f32>,
    /// The reset gate.
    r: Vec<f32>,
    /// The update gate.
    z: Vec<f32>,
    /// The candidate state.
    c: Vec<f32>,
    /// The recurrent projection's candidate part `gh_n` (bias included).
    ghn: Vec<f32>,
}

fn sigmoid(x: f32) -> f32 {
    1.0 / (1.0 + (-x).exp())
}

/// Runs the recurrence; returns the outputs and, when `save`, what [`backward`] needs.
pub(crate) fn forward(
    gi: &[f32],
    h0: &[f32],
    masks: &[f32],
    w_hh: &[f32],
    b_hh: &[f32],
    hidden: usize,
    save: bool,
) -> (Vec<f32>, Option<GruSaved>) {
    let (h, n) = (hidden, h0.len() / hidden);
    let rows = masks.len();
    let mut out = vec![0.0_f32; rows * h];
    let mut saved = save.then(|| GruSaved {
        hp: vec![0.0; rows * h],
        r: vec![0.0; rows * h],
        z: vec![0.0; rows * h],
        c: vec![0.0; rows * h],
        ghn: vec![0.0; rows * h],
    });
    let mut hp = vec![0.0_f32; n * h];
    let mut gh = vec![0.0_f32; n * 3 * h];
    for t in 0..rows / n {
        let prev = if t == 0 {
            h0
        } else {
            &out[(t - 1) * n * h..t * n * h]
        };
        for ((dst, src), m) in hp
            .chunks_exact_mut(h)
            .zip(prev.chunks_exact(h))
            .zip(&masks[t * n..])
        {
            for (d, s) in dst.iter_mut().zip(src) {
                *d = s * m;
            }
        }
        for row in gh.chunks_exact_mut(3 * h) {
            row.copy_from_slice(b_hh);
        }
        rows_times_matrix(&hp, h, w_hh, 3 * h, &mut gh);
        let base = t * n * h;
        for i in 0..n {
            let gi_row = &gi[(t * n + i) * 3 * h..][..3 * h];
            let gh_row = &gh[i * 3 * h..][..3 * h];
            let o = base + i * h;
            for j in 0..h {
                let r = sigmoid(gi_row[j] + gh_row[j]);
                let z = sigmoid(gi_row[h + j] + gh_row[h + j]);
                let ghn = gh_row[2 * h + j];
                let c = (gi_row[2 * h + j] + r * ghn).tanh();
                let p = hp[i * h + j];
                out[o + j] = c + z * (p - c);
                if let Some(s) = saved.as_mut() {
                    (
                        s.hp[o + j],
                        s.r[o + j],
                        s.z[o + j],
                        s.c[o + j],
                        s.ghn[o + j],
                    ) = (p, r, z, c, ghn);
                }
            }
        }
    }
    (out, saved)
}

/// The gradients of [`forward`]'s inputs for the output gradient `d_out` (`[T·n, H]`).
#[derive(Debug)]
pub(crate) struct GruGrads {
    /// `[T·n, 3H]`.
    pub(crate) gi: Vec<f32>,
    /// `[n, H]`.
    pub(crate) h0: Vec<f32>,
    /// `[H, 3H]`.
    pub(crate) w_hh: FlexTensor,
    /// `[3H]`.
    pub(crate) b_hh: Vec<f32>,
}

/// Back-propagates `d_out` through the recurrence saved by [`forward`] (consumed: its `hp`
/// becomes the weight gradient's operand without a copy).
pub(crate) fn backward(
    d_out: &[f32],
    saved: GruSaved,
    masks: &[f32],
    w_hh: &[f32],
    hidden: usize,
    n: usize,
) -> GruGrads {
    let h = hidden;
    let rows = masks.len();
    // W_hhᵀ `[3H, H]`, row-major, for the per-step products.
    let mut wt = vec![0.0_f32; 3 * h * h];
    for (i, row) in w_hh.chunks_exact(3 * h).enumerate() {
        for (j, &v) in row.iter().enumerate() {
            wt[j * h + i] = v;
        }
    }
    let mut d_gi = vec![0.0_f32; rows * 3 * h];
    let mut d_gh = vec![0.0_f32; rows * 3 * h];
    // The gradient reaching h_{t−1} (after its mask) from the later steps.
    let mut carry = vec![0.0_f32; n * h];
    let mut d_hp = vec![0.0_f32; n * h];
    for t in (0..rows / n).rev() {
        for i in 0..n {
            let row = t * n + i;
            let o = row * h;
            let (gi_row, gh_row) = (
                &mut d_gi[row * 3 * h..][..3 * h],
                &mut d_gh[row * 3 * h..][..3 * h],
            );
            for j in 0..h {
                let dh = d_out[o + j] + carry[i * h + j];
                let (p, r, z, c, ghn) = (
                    saved.hp[o + j],
                    saved.r[o + j],
                    saved.z[o + j],
                    saved.c[o + j],
                    saved.ghn[o + j],
                );
                let dc = dh * (1.0 - z);
                let dz = dh * (p - c);
                let dan = dc * (1.0 - c * c);
                let dar = dan * ghn * r * (1.0 - r);
                let daz = dz * z * (1.0 - z);
                gi_row[j] = dar;
                gi_row[h + j] = daz;
                gi_row[2 * h + j] = dan;
                gh_row[j] = dar;
                gh_row[h + j] = daz;
                gh_row[2 * h + j] = dan * r;
                d_hp[i * h + j] = dh * z;
            }
        }
        rows_times_matrix(
            &d_gh[t * n * 3 * h..][..n * 3 * h],
            3 * h,
            &wt,
            h,
            &mut d_hp,
        );
        for ((dst, src), m) in carry
            .chunks_exact_mut(h)
            .zip(d_hp.chunks_exact(h))
            .zip(&masks[t * n..])
        {
            for (d, s) in dst.iter_mut().zip(src) {
                *d = s * m;
            }
        }
    }
    let mut d_b = vec![0.0_f32; 3 * h];
    for row in d_gh.chunks_exact(3 * h) {
        for (a, b) in d_b.iter_mut().zip(row) {
            *a += b;
        }
    }
    // dW_hh = hpᵀ·dgh over all steps.
    let hp = tensor(saved.hp, [rows, h]);
    let d_w = matmul(&hp.transpose(0, 1), &tensor(d_gh, [rows, 3 * h]));
    GruGrads {
        gi: d_gi,
        h0: carry,
        w_hh: d_w,
        b_hh: d_b,
    }
}
