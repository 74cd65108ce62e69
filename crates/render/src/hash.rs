//! A 64-bit FNV-1a hash: the checksum of saved film and render states and the
//! fingerprint of a scene and its settings (see [`crate::render_state`]).
//!
//! FNV-1a (Fowler, Noll, Vo): h ← (h ⊕ byte) · 0x100000001b3 from the offset
//! basis 0xcbf29ce484222325. Each step is a bijection of h, so any change of
//! one byte changes the hash. Not cryptographic: it detects accidents
//! (corruption, truncation, a different scene), not forgery.

use std::fmt;

const OFFSET_BASIS: u64 = 0xcbf2_9ce4_8422_2325;
const PRIME: u64 = 0x0000_0100_0000_01b3;

/// A running FNV-1a hash. Feed it bytes with [`Fnv64::update`], or text with
/// `write!` (it implements [`fmt::Write`], so a `Debug` representation can be
/// hashed without building the string).
#[derive(Clone, Copy, Debug)]
pub struct Fnv64(u64);

impl Default for Fnv64 {
    fn default() -> Self {
        Self(OFFSET_BASIS)
    }
}

impl Fnv64 {
    /// Adds `bytes` to the hash.
    pub fn update(&mut self, bytes: &[u8]) {
        for &b in bytes {
            self.0 = (self.0 ^ u64::from(b)).wrapping_mul(PRIME);
        }
    }

    /// The hash of everything added so far.
    pub fn finish(&self) -> u64 {
        self.0
    }
}

impl fmt::Write for Fnv64 {
    fn write_str(&mut self, s: &str) -> fmt::Result {
        self.update(s.as_bytes());
        Ok(())
    }
}

/// The FNV-1a hash of `bytes`.
pub fn fnv64(bytes: &[u8]) -> u64 {
    let mut hash = Fnv64::default();
    hash.update(bytes);
    hash.finish()
}

/// The hash of `value`'s `Debug` representation: a fingerprint of plain data
/// whose `Debug` prints every field (floats print exactly: Rust's shortest
/// round-trip form).
pub fn debug_hash(value: &impl fmt::Debug) -> u64 {
    let mut hash = Fnv64::default();
    // Writing to a hasher cannot fail; a `Debug` impl that fails hashes what it wrote.
    let _ = fmt::write(&mut hash, format_args!("{value:?}"));
    hash.finish()
}

/// `bytes` followed by their FNV-1a hash (u64, little-endian).
pub fn seal(mut bytes: Vec<u8>) -> Vec<u8> {
    let checksum = fnv64(&bytes);
    bytes.extend_from_slice(&checksum.to_le_bytes());
    bytes
}

/// The payload of [`seal`]'s output, or `None` if it is shorter than a
/// checksum or the checksum does not match.
pub fn unseal(bytes: &[u8]) -> Option<&[u8]> {
    let split = bytes.len().checked_sub(8)?;
    let (payload, checksum) = bytes.split_at(split);
    (fnv64(payload).to_le_bytes() == checksum).then_some(payload)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_the_published_fnv1a_values() {
        // From the FNV reference test vectors.
        assert_eq!(fnv64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv64(b"a"), 0xaf63_dc4c_8601_ec8c);
        assert_eq!(fnv64(b"foobar"), 0x8594_4171_f739_67e8);
        assert_eq!(debug_hash(&"foobar"), fnv64(b"\"foobar\""));
    }

    #[test]
    fn sealed_bytes_round_trip_and_any_flipped_byte_or_truncation_is_caught() {
        let sealed = seal(b"film state".to_vec());
        assert_eq!(unseal(&sealed), Some(&b"film state"[..]));
        for i in 0..sealed.len() {
            let mut bad = sealed.clone();
            bad[i] ^= 0x10;
            assert_eq!(unseal(&bad), None, "byte {i}");
        }
        assert_eq!(unseal(&sealed[..sealed.len() - 1]), None);
        assert_eq!(unseal(&sealed[..3]), None);
    }
}
