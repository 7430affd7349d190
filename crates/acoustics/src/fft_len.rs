//! FFT sizes that are fast for `realfft`/`rustfft`.

/// The smallest even length `≥ n` whose prime factors are all 2, 3, 5 or 7.
///
/// `realfft` computes a real FFT of length `N` with a complex FFT of length `N/2`, so `N` must be
/// even to be fast; `rustfft` has dedicated butterflies for the radices 2, 3, 4, 5, 6, 8, 9, 12,
/// 16 and a butterfly for 7, so 7-smooth lengths avoid its slower Bluestein and Rader paths. For `n ≤ 2` returns 2.
pub fn next_fast_len(n: usize) -> usize {
    let mut m = n.max(2);
    loop {
        if m.is_multiple_of(2) && is_7_smooth(m) {
            return m;
        }
        m += 1;
    }
}

fn is_7_smooth(mut m: usize) -> bool {
    for p in [2, 3, 5, 7] {
        while m.is_multiple_of(p) {
            m /= p;
        }
    }
    m == 1
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn known_sizes() {
        for (n, want) in [
            (0, 2),
            (1, 2),
            (3, 4),
            (7, 8),
            (31_999, 32_000),
            (32_001, 32_256),
        ] {
            assert_eq!(next_fast_len(n), want, "n = {n}");
        }
        // 88 199 = 2 × 44 100 − 1: the 44.1 kHz first-second case with a 1-s RIR.
        assert_eq!(next_fast_len(88_199), 88_200);
    }
}
