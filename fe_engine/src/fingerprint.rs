//! A fingerprint of the engine's numerical behaviour: a 64-bit FNV-1a hash of the exact bits of
//! every FE value that a fixed set of verification cases computes ([`PROBE_CASES`]: patch tests,
//! finite-difference tangents of every material, thick and inflated cylinders, beam modes,
//! material-point plasticity paths, friction on a plane, on a moving surface and node-to-segment).
//! Together they exercise the elements, materials, contact laws, the static Newton, the sparse
//! Cholesky and LU and the eigen solver.
//!
//! Stored FE results carry the fingerprint of the engine that made them, and a result is reused
//! only by an engine with the same fingerprint, so that changed element, material, contact or
//! solver code is never mixed with old results. A refactoring that keeps every floating-point
//! operation keeps the fingerprint; any change that moves a probe value by one bit changes it.
//! The probe cases are part of the definition: editing one of them (its mesh, load or rows)
//! changes the fingerprint just as an engine change would. Cost: about 2 s on one core.

use crate::error::{FeError, Result};
use crate::verify;

/// The verification cases whose FE values make the fingerprint (see [`verify::cases`]).
pub const PROBE_CASES: [&str; 9] = [
    "patch",
    "tangents",
    "thick_cylinder",
    "inflated_cylinder",
    "beam_modes",
    "plasticity",
    "friction_block",
    "drum_friction",
    "segment_contact",
];

/// FNV-1a, 64 bit: a stable hash (the same on every build and platform).
#[derive(Clone, Copy, Debug)]
pub struct Fnv1a(u64);

impl Default for Fnv1a {
    fn default() -> Self {
        Fnv1a(0xcbf2_9ce4_8422_2325)
    }
}

impl Fnv1a {
    pub fn write(&mut self, bytes: &[u8]) {
        for b in bytes {
            self.0 ^= u64::from(*b);
            self.0 = self.0.wrapping_mul(0x0100_0000_01b3);
        }
    }

    /// The hash as 16 hexadecimal digits.
    pub fn hex(&self) -> String {
        format!("{:016x}", self.0)
    }
}

/// The hash of `bytes` as 16 hexadecimal digits.
pub fn fnv1a_hex(bytes: &[u8]) -> String {
    let mut h = Fnv1a::default();
    h.write(bytes);
    h.hex()
}

/// Runs the probe cases and hashes, row by row, the case, the quantity and the bits of the FE
/// value. An error if a probe case fails to run or one of its rows fails its check: a broken
/// engine has no fingerprint.
pub fn engine_fingerprint() -> Result<String> {
    let all = verify::cases();
    let mut h = Fnv1a::default();
    for name in PROBE_CASES {
        let case = all
            .iter()
            .find(|c| c.name == name)
            .ok_or_else(|| FeError::InvalidModel(format!("engine fingerprint: no verification case `{name}`")))?;
        for row in (case.run)()? {
            if !row.pass() {
                return Err(FeError::InvalidModel(format!(
                    "engine fingerprint: verification case `{name}` fails its check `{}` (FE {:e}, reference {:e})",
                    row.quantity, row.fe, row.reference
                )));
            }
            h.write(name.as_bytes());
            h.write(row.quantity.as_bytes());
            h.write(&row.fe.to_bits().to_le_bytes());
        }
    }
    Ok(h.hex())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv1a_matches_the_published_test_vectors() {
        assert_eq!(fnv1a_hex(b""), "cbf29ce484222325");
        assert_eq!(fnv1a_hex(b"a"), "af63dc4c8601ec8c");
        assert_eq!(fnv1a_hex(b"foobar"), "85944171f73967e8");
    }

    #[test]
    fn the_fingerprint_is_reproducible_and_independent_of_the_thread_pool() {
        let a = engine_fingerprint().unwrap();
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let b = one.install(|| engine_fingerprint().unwrap());
        assert_eq!(a, b);
        assert_eq!(a.len(), 16);
    }
}
