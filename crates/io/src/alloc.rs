//! Fallible allocation of the large buffers a loader fills (a file's bytes, its vertex and index arrays):
//! a size the machine cannot hold is an error naming what it was for and how many bytes, checked before
//! any work is done, not an abort ("memory allocation of N bytes failed") minutes later.
//!
//! Two checks: the request against the memory the kernel says is available (Linux `MemAvailable` +
//! `SwapFree`; no check elsewhere), so that a file that would push the machine into the OOM killer is
//! refused; then `try_reserve_exact`, which fails cleanly under an address-space limit (`ulimit -v`).

/// An empty vector with room for exactly `len` items, or a one-line error "cannot allocate N bytes for
/// WHAT ...". `what` names the buffer, e.g. "the file's 6000000000 bytes".
pub(crate) fn vec_with_capacity<T>(len: usize, what: &str) -> Result<Vec<T>, String> {
    let bytes = (len as u64).saturating_mul(size_of::<T>() as u64);
    check_available(bytes, what)?;
    let mut vec = Vec::new();
    vec.try_reserve_exact(len).map_err(|_| format!("cannot allocate {bytes} bytes for {what}"))?;
    Ok(vec)
}

/// An error when `bytes` exceed the memory available now (see the module doc).
pub(crate) fn check_available(bytes: u64, what: &str) -> Result<(), String> {
    match available_memory() {
        Some(available) if bytes > available => Err(format!(
            "cannot allocate {bytes} bytes for {what}: only {available} bytes of memory are available"
        )),
        _ => Ok(()),
    }
}

/// Bytes of memory a new allocation can get without the OOM killer: `MemAvailable + SwapFree` from
/// `/proc/meminfo`, or `None` where that file does not exist or cannot be parsed.
fn available_memory() -> Option<u64> {
    let text = std::fs::read_to_string("/proc/meminfo").ok()?;
    let field = |name: &str| -> Option<u64> {
        let line = text.lines().find(|l| l.starts_with(name))?;
        let kib: u64 = line[name.len()..].trim().trim_end_matches("kB").trim().parse().ok()?;
        Some(kib * 1024)
    };
    Some(field("MemAvailable:")? + field("SwapFree:").unwrap_or(0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_impossible_buffer_is_an_error_naming_it_and_its_size() {
        let e = vec_with_capacity::<u64>(usize::MAX / 4, "the test's buffer").unwrap_err();
        assert!(e.starts_with("cannot allocate 18446744073709551615 bytes for the test's buffer"), "{e}");
        assert!(!e.contains('\n'));
        let v = vec_with_capacity::<u32>(1000, "a small buffer").unwrap();
        assert_eq!((v.len(), v.capacity()), (0, 1000));
    }

    #[cfg(target_os = "linux")]
    #[test]
    fn available_memory_is_read_on_linux() {
        let available = available_memory().unwrap();
        // More than 1 MiB and less than the address space: the field was found and scaled from kB.
        assert!(available > 1 << 20 && available < 1 << 60, "{available}");
    }
}
