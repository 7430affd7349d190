//! A vectorisable `ln(1 + x)` for the spectrogram's last step.
//!
//! libm's `log1pf` is a scalar call of about 9 ns; over the 8 970 values of a 44.1 kHz binaural
//! spectrogram that is ~80 µs, a tenth of an environment step. This version is branch-free
//! inside the loop, so the compiler vectorises it.

/// `ln(1 + x)` for every value, in place, for `x ≥ 0` (magnitudes). Maximum relative error is
/// about 3e-7 (tested against `f64::ln_1p` over `[0, 1e6]`); `+∞` and NaN are not expected
/// and give unspecified finite values.
///
/// Method: `u = 1 + x` is split as `u = 2^e · m` with `m ∈ [√½, √2)`; `ln m = 2·atanh(s)` with
/// `s = (m − 1)/(m + 1)`, `|s| ≤ 0.1716`, by its odd series to `s⁹`; then
/// `ln(1 + x) ≈ ln(u) · x / (u − 1)` (Goldberg, "What every computer scientist should know about
/// floating-point arithmetic", 1991, Theorem 4) restores the accuracy lost in forming `1 + x`.
pub(crate) fn ln_1p_in_place(values: &mut [f32]) {
    for v in values.iter_mut() {
        *v = ln_1p(*v);
    }
}

#[inline(always)]
fn ln_1p(x: f32) -> f32 {
    let u = 1.0 + x;
    let bits = u.to_bits();
    // Subtracting the bits of √½ makes the exponent field count from m ∈ [√½, √2).
    let offset = bits.wrapping_sub(0x3F35_04F3);
    let e = (offset as i32 >> 23) as f32;
    let m = f32::from_bits((offset & 0x007F_FFFF).wrapping_add(0x3F35_04F3));
    let s = (m - 1.0) / (m + 1.0);
    let s2 = s * s;
    let series = 1.0 + s2 * (1.0 / 3.0 + s2 * (1.0 / 5.0 + s2 * (1.0 / 7.0 + s2 * (1.0 / 9.0))));
    let ln_u = e * std::f32::consts::LN_2 + 2.0 * s * series;
    let d = u - 1.0;
    // For u = 1 (x below half an ulp of 1), ln(1 + x) = x to within rounding.
    if d == 0.0 { x } else { ln_u * (x / d) }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_f64_ln_1p() {
        let mut xs: Vec<f32> = vec![0.0, 1e-30, 1e-12, 5e-8, 1e-7, 1e-4, 0.5, 1.0, 2.0, 1e6];
        let mut x = 1e-9_f32;
        while x < 1e6 {
            xs.push(x);
            x *= 1.013;
        }
        let mut got = xs.clone();
        ln_1p_in_place(&mut got);
        for (&x, &g) in xs.iter().zip(&got) {
            let want = f64::from(x).ln_1p();
            let err = (f64::from(g) - want).abs() / want.max(f64::MIN_POSITIVE);
            assert!(
                x == 0.0 && g == 0.0 || err < 4e-7,
                "x {x}: {g} vs {want} (rel {err:.2e})"
            );
        }
    }
}
