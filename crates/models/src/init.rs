//! Weight initialisers of the SoundSpaces models, drawn on the host from a seeded RNG so that a
//! seed gives the same network on any backend and any thread count.
//!
//! Layouts follow PyTorch (`[out, in, kh, kw]` for convolutions, `[out, in]` for linear
//! layers); callers transpose where burn stores `[in, out]`.

use avn_core::seed::SplitMixRng;

/// Standard normal draws (Box–Muller on the 24-bit uniforms of [`SplitMixRng`]).
pub fn normal(n: usize, std: f32, rng: &mut SplitMixRng) -> Vec<f32> {
    let mut out = Vec::with_capacity(n + 1);
    while out.len() < n {
        // u1 in (0, 1] so that ln(u1) is finite.
        let u1 = 1.0 - rng.uniform_f32();
        let u2 = rng.uniform_f32();
        let r = (-2.0 * u1.ln()).sqrt();
        let (s, c) = (std::f32::consts::TAU * u2).sin_cos();
        out.push(r * c * std);
        out.push(r * s * std);
    }
    out.truncate(n);
    out
}

/// SoundSpaces' `layer_init`: `nn.init.kaiming_normal_(w, a=√2)` with PyTorch's defaults
/// (fan-in mode, leaky-ReLU gain `√(2/(1+a²))`), i.e. std `√(2/3)/√fan_in`
/// (`docs/reference/soundspaces.md` §6; not standard He init).
pub fn kaiming_normal_a_sqrt2(n: usize, fan_in: usize, rng: &mut SplitMixRng) -> Vec<f32> {
    let std = (2.0f32 / 3.0).sqrt() / (fan_in as f32).sqrt();
    normal(n, std, rng)
}

/// `nn.init.kaiming_normal_(w, nonlinearity="relu")`, fan-in mode: std `√2/√fan_in` (He init;
/// AV-WaN's encoders, `docs/reference/av_wan_and_afso.md` §1.5).
pub fn kaiming_normal_relu(n: usize, fan_in: usize, rng: &mut SplitMixRng) -> Vec<f32> {
    let std = 2.0f32.sqrt() / (fan_in as f32).sqrt();
    normal(n, std, rng)
}

/// PyTorch's `orthogonal_(w, gain)` for a `rows × cols` matrix (row-major): the Q factor of a
/// Gaussian matrix's QR decomposition, with the signs of R's diagonal folded in, transposed
/// when `rows < cols` so that the rows (or the columns) are orthonormal; times `gain`.
pub fn orthogonal(rows: usize, cols: usize, gain: f32, rng: &mut SplitMixRng) -> Vec<f32> {
    let (tall, short) = (rows.max(cols), rows.min(cols));
    // `q` holds `short` column vectors of length `tall`, each contiguous.
    let mut q = normal(tall * short, 1.0, rng);
    // Modified Gram–Schmidt in f64 for accuracy; the sign of R's diagonal is the sign of the
    // norm taken before normalising, which is positive, so Q matches Householder QR with the
    // sign correction PyTorch applies.
    let mut col = vec![0f64; tall];
    let mut done: Vec<Vec<f64>> = Vec::with_capacity(short);
    for j in 0..short {
        for (c, v) in col.iter_mut().zip(&q[j * tall..(j + 1) * tall]) {
            *c = f64::from(*v);
        }
        for prev in &done {
            let dot: f64 = prev.iter().zip(&col).map(|(a, b)| a * b).sum();
            for (c, p) in col.iter_mut().zip(prev) {
                *c -= dot * p;
            }
        }
        let norm = col.iter().map(|c| c * c).sum::<f64>().sqrt().max(1e-12);
        done.push(col.iter().map(|c| c / norm).collect());
    }
    let mut out = vec![0f32; rows * cols];
    for (j, v) in done.iter().enumerate() {
        for (i, x) in v.iter().enumerate() {
            // Column j of the tall matrix is column j of the output when rows ≥ cols, row j
            // when rows < cols.
            let idx = if rows >= cols {
                i * cols + j
            } else {
                j * cols + i
            };
            out[idx] = (*x as f32) * gain;
        }
    }
    q.clear();
    out
}

/// Transposes a row-major `rows × cols` matrix.
pub fn transpose(m: &[f32], rows: usize, cols: usize) -> Vec<f32> {
    let mut out = vec![0f32; m.len()];
    for r in 0..rows {
        for c in 0..cols {
            out[c * rows + r] = m[r * cols + c];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    fn gram(m: &[f32], rows: usize, cols: usize) -> Vec<f64> {
        // Rows · rows when rows ≤ cols.
        let mut g = vec![0f64; rows * rows];
        for a in 0..rows {
            for b in 0..rows {
                g[a * rows + b] = (0..cols)
                    .map(|k| f64::from(m[a * cols + k]) * f64::from(m[b * cols + k]))
                    .sum();
            }
        }
        g
    }

    #[test]
    fn orthogonal_has_orthonormal_rows_or_columns() {
        let mut rng = SplitMixRng::new(1);
        // Wide: rows orthonormal, scaled by the gain.
        let w = orthogonal(4, 9, 0.5, &mut rng);
        let g = gram(&w, 4, 9);
        for a in 0..4 {
            for b in 0..4 {
                let want = if a == b { 0.25 } else { 0.0 };
                assert!(
                    (g[a * 4 + b] - want).abs() < 1e-5,
                    "{a},{b}: {}",
                    g[a * 4 + b]
                );
            }
        }
        // Tall: columns orthonormal (rows of the transpose).
        let t = transpose(&orthogonal(12, 5, 1.0, &mut rng), 12, 5);
        let g = gram(&t, 5, 12);
        for a in 0..5 {
            assert!((g[a * 5 + a] - 1.0).abs() < 1e-5);
        }
    }

    #[test]
    fn kaiming_std_is_the_soundspaces_one() {
        let mut rng = SplitMixRng::new(2);
        let w = kaiming_normal_a_sqrt2(200_000, 100, &mut rng);
        let var = w.iter().map(|x| f64::from(*x).powi(2)).sum::<f64>() / w.len() as f64;
        let want = (2.0 / 3.0) / 100.0;
        assert!((var / want - 1.0).abs() < 0.02, "{var} vs {want}");
        assert_eq!(
            w,
            kaiming_normal_a_sqrt2(200_000, 100, &mut SplitMixRng::new(2))
        );
    }
}
