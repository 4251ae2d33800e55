//! Memory budgets: a request whose output would not fit in the memory available is refused, with
//! the size it needs, before anything is allocated. Below every other layer; knows no science.

use std::fmt;

/// A request refused because its output would not fit in memory.
#[derive(Clone, Debug, PartialEq)]
pub struct TooLarge {
    /// The argument that sets the size.
    pub name: String,
    /// Bytes the output would need (saturating at `u128::MAX`).
    pub bytes: u128,
    /// Bytes of memory available when it was asked.
    pub available: u64,
}

fn gib(bytes: u128) -> f64 {
    bytes as f64 / (1u64 << 30) as f64
}

impl fmt::Display for TooLarge {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}: the result would need {} bytes ({:.3} GiB), more than the {:.3} GiB of memory available",
            self.name,
            self.bytes,
            gib(self.bytes),
            gib(self.available as u128)
        )
    }
}

impl std::error::Error for TooLarge {}

/// The memory the system has available now: `MemAvailable` of `/proc/meminfo` (Linux), else the
/// address space (no limit beyond overflow); at most `BALLPLATE_MAX_BYTES` bytes where that
/// environment variable is set (a test suite sharing a machine sets it).
pub fn available_memory() -> u64 {
    let cap = std::env::var("BALLPLATE_MAX_BYTES").ok().and_then(|v| v.trim().parse::<u64>().ok()).unwrap_or(u64::MAX);
    system_memory().min(cap)
}

fn system_memory() -> u64 {
    std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|info| {
            let line = info.lines().find(|l| l.starts_with("MemAvailable:"))?;
            let kib: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
            kib.checked_mul(1024)
        })
        .unwrap_or(isize::MAX as u64)
}

/// `Ok` if `elements` values of `bytes_each` bytes fit in the memory available, else the size.
pub fn check(name: &str, elements: u128, bytes_each: u128) -> Result<(), TooLarge> {
    let bytes = elements.saturating_mul(bytes_each);
    let available = available_memory();
    if bytes <= available as u128 {
        Ok(())
    } else {
        Err(TooLarge { name: name.to_string(), bytes, available })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_small_request_fits_and_an_impossible_one_names_its_size() {
        assert!(check("grid", 1000, 8).is_ok());
        let err = check("samples_per_step", 1u128 << 70, 64).unwrap_err();
        assert_eq!(err.bytes, 1u128 << 76);
        let text = err.to_string();
        assert!(text.starts_with("samples_per_step: the result would need 75557863725914323419136 bytes"), "{text}");
        assert!(check("x", u128::MAX, 2).is_err());
    }

    #[test]
    fn the_available_memory_is_read_from_the_system() {
        let available = available_memory();
        assert!(available > 1 << 20 && available < isize::MAX as u64, "{available}");
    }
}
