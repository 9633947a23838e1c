//! How much memory this process may still allocate: the least of what the system has available
//! (`MemAvailable` plus free swap) and what the process's own limits leave (`ulimit -v`, the
//! address space; `ulimit -d`, the data segment). Readers check a volume's voxels against it
//! before allocating them, so a volume that cannot fit is a one-line error rather than an
//! allocation abort, and the command line streams a chunked image that does not fit.
//!
//! Linux's `/proc` answers; elsewhere nothing is known and every size fits.

/// Bytes this process may still allocate, or `None` when the system does not say.
pub fn available_bytes() -> Option<u64> {
    let meminfo = std::fs::read_to_string("/proc/meminfo").ok()?;
    let status = std::fs::read_to_string("/proc/self/status").ok()?;
    let limits = std::fs::read_to_string("/proc/self/limits").ok()?;
    Some(available_from(&meminfo, &status, &limits))
}

/// What a whole read keeps free beside its voxels for [`check`]: the tables, row buffers and
/// thread stacks that grow with them — an eighth more, at least 8 MiB.
pub fn reserve(bytes: u64) -> u64 {
    (bytes / 8).max(8 << 20)
}

/// Checks that `bytes` (a volume's voxels, with what decoding holds beside them) and `spare`
/// more may still be allocated, before they are.
pub fn check(bytes: u64, spare: u64) -> Result<(), crate::Problem> {
    let needed = bytes.saturating_add(spare);
    match available_bytes() {
        Some(available) if needed > available => Err(crate::Problem::Memory { needed, available }),
        _ => Ok(()),
    }
}

/// [`available_bytes`] from the texts of `/proc/meminfo`, `/proc/self/status` and
/// `/proc/self/limits`.
fn available_from(meminfo: &str, status: &str, limits: &str) -> u64 {
    let kib = |text: &str, key: &str| -> Option<u64> {
        let line = text.lines().find(|l| l.starts_with(key))?;
        let value = line[key.len()..]
            .trim_start_matches(':')
            .split_whitespace()
            .next()?;
        value.parse::<u64>().ok().map(|k| k.saturating_mul(1024))
    };
    let soft_limit = |name: &str| -> Option<u64> {
        let line = limits.lines().find(|l| l.starts_with(name))?;
        line[name.len()..].split_whitespace().next()?.parse().ok()
    };
    let system = kib(meminfo, "MemAvailable")
        .unwrap_or(u64::MAX)
        .saturating_add(kib(meminfo, "SwapFree").unwrap_or(0));
    let address_space = soft_limit("Max address space").map_or(u64::MAX, |cap| {
        cap.saturating_sub(kib(status, "VmSize").unwrap_or(0))
    });
    let data = soft_limit("Max data size").map_or(u64::MAX, |cap| {
        cap.saturating_sub(kib(status, "VmData").unwrap_or(0))
    });
    system.min(address_space).min(data)
}

#[cfg(test)]
mod tests {
    use super::available_from;

    const MEMINFO: &str = "MemTotal:       32000000 kB\nMemFree:         1000000 kB\n\
                           MemAvailable:   20000000 kB\nSwapTotal:  0 kB\nSwapFree:        1000 kB\n";
    const STATUS: &str = "Name:\tvoltf\nVmPeak:\t  500000 kB\nVmSize:\t  400000 kB\n\
                          VmData:\t  100000 kB\n";
    const UNLIMITED: &str = "Limit                     Soft Limit           Hard Limit           Units\n\
                             Max data size             unlimited            unlimited            bytes\n\
                             Max address space         unlimited            unlimited            bytes\n";

    #[test]
    fn the_least_of_the_system_and_the_process_limits() {
        // No process limit: what the system has, swap included.
        assert_eq!(
            available_from(MEMINFO, STATUS, UNLIMITED),
            (20_000_000 + 1000) * 1024
        );
        // `ulimit -v 768000` (KiB): the cap less the address space already mapped.
        let capped = UNLIMITED.replace(
            "Max address space         unlimited            unlimited",
            "Max address space         786432000            786432000",
        );
        assert_eq!(
            available_from(MEMINFO, STATUS, &capped),
            786_432_000 - 400_000 * 1024
        );
        // `ulimit -d`: the data segment's cap less what it holds.
        let data = UNLIMITED.replace(
            "Max data size             unlimited            unlimited",
            "Max data size             204800000            unlimited",
        );
        assert_eq!(
            available_from(MEMINFO, STATUS, &data),
            204_800_000 - 100_000 * 1024
        );
        // Nothing said at all: no bound.
        assert_eq!(available_from("", "", ""), u64::MAX);
    }
}
