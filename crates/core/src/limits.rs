//! Documented size limits, checked before allocating, so that an absurd setting or file header
//! is a clear error instead of an aborted process (`docs/reliability.md`).

/// The highest audio sample rate accepted anywhere (WAV files, `--sample-rate`): 384 kHz, the
/// highest rate common audio hardware records.
pub const MAX_SAMPLE_RATE_HZ: u32 = 384_000;

/// The machine's physical memory in bytes (`MemTotal` of `/proc/meminfo`), or `None` where it
/// cannot be read (not Linux, no `/proc`).
pub fn physical_memory_bytes() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let line = text.lines().find(|l| l.starts_with("MemTotal:"))?;
    let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    kib.checked_mul(1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn physical_memory_is_plausible_where_it_can_be_read() {
        if let Some(b) = physical_memory_bytes() {
            assert!(b > 64 << 20, "{b} bytes");
        }
    }
}
