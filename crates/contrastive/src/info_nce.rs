//! InfoNCE / NT-Xent (van den Oord et al. 2018, "Representation Learning with Contrastive
//! Predictive Coding"; Chen et al. 2020, "SimCLR"), as AFSO's released `InfoNCELoss` computes it
//! (`docs/reference/av_wan_and_afso.md` §2.2).

use avn_models::fast;
use burn::prelude::*;

/// Features shorter than this are not scaled up by the L2 normalisation (as
/// `torch.nn.functional.normalize`'s `eps`).
const NORM_EPS: f32 = 1e-12;

/// Diagonal entries (a feature with itself) get this logit, so that they drop out of the
/// softmax without an infinity in the graph.
const MASKED_LOGIT: f32 = -1e9;

/// The NT-Xent loss of `N` pairs: `anchors[i]` and `positives[i]` are a positive pair.
///
/// The `2N` features `z = [anchors; positives]` are L2-normalised; the logits are the cosine
/// similarities over `temperature`; each row `k` is a `2N − 1`-way classification of its pair
/// (`k ↔ k + N`) against the other `2N − 2` features, and the loss is the mean cross-entropy
/// over the `2N` rows:
///
/// `L = (1/2N) Σ_k [ −s(k, p(k))/τ + log Σ_{j≠k} exp(s(k, j)/τ) ]`.
///
/// For non-negative features (AFSO's come after a ReLU, so all cosines are ≥ 0) the minimum is
/// `ln(1 + (2N − 2)·e^{−1/τ})`, reached when each pair is identical and different pairs are
/// orthogonal.
///
/// # Shapes
/// `anchors`, `positives`: `[N, d]` → `[1]`.
///
/// # Panics
/// If the shapes differ or `N = 0`.
pub fn info_nce(anchors: Tensor<2>, positives: Tensor<2>, temperature: f32) -> Tensor<1> {
    let [n, d] = anchors.dims();
    assert_eq!(
        positives.dims(),
        [n, d],
        "anchors and positives must have the same shape"
    );
    assert!(n > 0, "InfoNCE needs at least one pair");
    let device = anchors.device();
    let z = Tensor::cat(vec![anchors, positives], 0);
    // max(‖z‖, ε) as max(‖z‖², ε²) under the root: no infinite slope at a zero feature.
    // The row sums, the broadcast of the norms and the product through avn's kernels: one order
    // of summation on every machine (`avn_models::fast`).
    let norm = fast::sum_rows(z.clone().powi_scalar(2))
        .clamp_min(NORM_EPS * NORM_EPS)
        .sqrt();
    let z = z / fast::expand_cols(norm, d);
    let logits = fast::matmul(z.clone(), z.transpose()).div_scalar(temperature);
    let rows = 2 * n;
    let eye = Tensor::<2, Int>::eye(rows, &device).equal_elem(1);
    let logits = logits.mask_fill(eye, MASKED_LOGIT);
    let pairs: Vec<i64> = (0..rows).map(|k| ((k + n) % rows) as i64).collect();
    let pairs = Tensor::<2, Int>::from_data(TensorData::new(pairs, [rows, 1]), &device);
    let positive = logits.clone().gather(1, pairs);
    // A numerically stable log-sum-exp over each row.
    let max = logits.clone().max_dim(1).detach();
    let lse = fast::sum_rows((logits - max.clone()).exp()).log() + max;
    fast::mean(lse - positive)
}
