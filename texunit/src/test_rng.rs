//! Test-only random streams, shared by the unit tests.

/// Marsaglia's 32-bit xorshift (13, 17, 5) from `seed` (non-zero), one state per call.
pub(crate) fn xorshift32(mut seed: u32) -> impl FnMut() -> u32 {
    move || {
        seed ^= seed << 13;
        seed ^= seed >> 17;
        seed ^= seed << 5;
        seed
    }
}
