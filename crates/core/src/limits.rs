//! Documented size limits, checked before allocating, so that an absurd setting or file header
//! is a clear error instead of an aborted process (`docs/reliability.md`).

/// The highest audio sample rate accepted anywhere (WAV files, `--sample-rate`): 384 kHz, the
/// highest rate common audio hardware records.
pub const MAX_SAMPLE_RATE_HZ: u32 = 384_000;

/// The largest sample magnitude accepted in an audio file (sources and impulse responses):
/// 1000, 60 dB above full scale. Real audio and SoundSpaces' impulse responses stay within a few
/// units; a larger finite value (3e38 passed before) overflows the convolution and the
/// spectrogram's power into infinities and NaN.
pub const MAX_SAMPLE_MAGNITUDE: f32 = 1000.0;

/// The most samples (all channels) one audio file may hold: 2^28, 1 GiB as `f32` (2.3 h of
/// 16 kHz stereo, 5.8 min at 384 kHz stereo), checked from the header before decoding.
pub const MAX_AUDIO_SAMPLES: u64 = 1 << 28;

/// The memory this process may use, in bytes: the smallest of the physical memory
/// ([`physical_memory_bytes`]), the cgroup's limit (v2 `memory.max`, v1
/// `memory.limit_in_bytes`) and the address-space limit (`RLIMIT_AS`, from
/// `/proc/self/limits`); `None` where none can be read.
pub fn usable_memory_bytes() -> Option<u64> {
    [
        physical_memory_bytes(),
        cgroup_memory_limit(),
        address_space_limit(),
    ]
    .into_iter()
    .flatten()
    .min()
}

/// The cgroup's memory limit (v2, then v1), when one is set.
fn cgroup_memory_limit() -> Option<u64> {
    [
        "/sys/fs/cgroup/memory.max",
        "/sys/fs/cgroup/memory/memory.limit_in_bytes",
    ]
    .iter()
    .find_map(|p| parse_limit(&std::fs::read_to_string(p).ok()?))
}

/// A limit file's number; `max` (v2's no limit) and v1's huge no-limit value are `None`.
fn parse_limit(text: &str) -> Option<u64> {
    let v: u64 = text.trim().parse().ok()?;
    (v < 1 << 62).then_some(v)
}

/// The soft `RLIMIT_AS` from `/proc/self/limits` ("Max address space  SOFT  HARD  bytes").
fn address_space_limit() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/self/limits").ok()?;
    let line = text.lines().find(|l| l.starts_with("Max address space"))?;
    let soft = line
        .trim_start_matches("Max address space")
        .split_whitespace()
        .next()?;
    soft.parse().ok()
}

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
    fn limits_parse_as_the_kernel_writes_them() {
        assert_eq!(parse_limit("max\n"), None);
        assert_eq!(parse_limit("9223372036854771712\n"), None);
        assert_eq!(parse_limit("536870912\n"), Some(512 << 20));
        if let (Some(u), Some(p)) = (usable_memory_bytes(), physical_memory_bytes()) {
            assert!(u <= p);
        }
    }

    #[test]
    fn physical_memory_is_plausible_where_it_can_be_read() {
        if let Some(b) = physical_memory_bytes() {
            assert!(b > 64 << 20, "{b} bytes");
        }
    }
}
