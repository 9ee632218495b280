//! The one content hash of the project: 64-bit FNV-1a (Fowler, Noll and Vo; the
//! published offset basis 0xcbf29ce484222325 and prime 0x100000001b3).
//!
//! Used for cache and resume keys (a creep run's scenario hash, a study case's key) and,
//! through `#[path]` in `build.rs`, for the source hash of a build. Not cryptographic:
//! it tells versions of the project's own files apart, nothing more.

/// Incremental 64-bit FNV-1a.
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Self::new()
    }
}

impl Fnv1a {
    /// The offset basis.
    pub const fn new() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }

    /// Feed `bytes`.
    pub fn eat(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 ^= u64::from(b);
            self.0 = self.0.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }

    /// The hash so far.
    pub const fn value(&self) -> u64 {
        self.0
    }

    /// The hash so far as 16 lower-case hex digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// 64-bit FNV-1a of `s`, hex.
#[allow(dead_code)] // build.rs includes this file and uses only `Fnv1a`
pub fn fnv1a(s: &str) -> String {
    fnv1a_bytes(s.as_bytes())
}

/// 64-bit FNV-1a of `bytes`, hex.
#[allow(dead_code)] // build.rs includes this file and uses only `Fnv1a`
pub fn fnv1a_bytes(bytes: &[u8]) -> String {
    let mut h = Fnv1a::new();
    h.eat(bytes);
    h.hex()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// FNV-1a's published test vectors (64-bit): "" and "a".
    #[test]
    fn fnv1a_matches_the_reference_vectors() {
        assert_eq!(fnv1a(""), "cbf29ce484222325");
        assert_eq!(fnv1a("a"), "af63dc4c8601ec8c");
        assert_eq!(fnv1a_bytes(b"foobar"), "85944171f73967e8");
    }
}
