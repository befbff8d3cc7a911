//! The isotropic `lambda` of two quads at once (AVX2 + FMA builds): the `Length`
//! formula's larger squared length and [`log2_f64`](super::log2_f64) in the two `f64`
//! lanes of one register, the same operations per lane as the scalar
//! [`Jacobian::lambda`], so bit for bit its values (tested). A pair of isotropic
//! lookups then spends one LOD sequence instead of two, and the two quads' LOD
//! latencies overlap instead of adding up.

#![allow(unsafe_code)]

use core::arch::x86_64::*;

use super::{Jacobian, LOG2_COEFFS, SQRT_HALF_BITS};

/// `[a.lambda(Length), b.lambda(Length)]` when all eight derivatives are finite and
/// neither Jacobian is zero (the scalar path's `log2_f64` branch); `None` otherwise.
#[inline(always)]
pub(crate) fn lambda_length_pair(a: &Jacobian, b: &Jacobian) -> Option<[f32; 2]> {
    // SAFETY: this module is compiled only when the build enables AVX2 and FMA.
    unsafe { lambda_pair(a, b) }
}

#[inline]
#[target_feature(enable = "avx2,fma")]
fn lambda_pair(a: &Jacobian, b: &Jacobian) -> Option<[f32; 2]> {
    let v = _mm256_setr_ps(a.ux, a.vx, a.uy, a.vy, b.ux, b.vx, b.uy, b.vy);
    let abs = _mm256_and_ps(v, _mm256_castsi256_ps(_mm256_set1_epi32(i32::MAX)));
    // NaN compares false, so it leaves too.
    if _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LT_OQ>(
        abs,
        _mm256_set1_ps(f32::INFINITY),
    )) != 0xff
    {
        return None;
    }
    // Squares exact in f64; `hadd` gives `[ux² + vx²` of a, of b, `uy² + vy²` of a, of
    // b`]`, each the scalar path's sum of the same two products.
    let lo = _mm256_cvtps_pd(_mm256_castps256_ps128(v));
    let hi = _mm256_cvtps_pd(_mm256_extractf128_ps::<1>(v));
    let sums = _mm256_hadd_pd(_mm256_mul_pd(lo, lo), _mm256_mul_pd(hi, hi));
    // Both finite, so `max` is the scalar `f64::max`.
    let m = _mm_max_pd(
        _mm256_castpd256_pd128(sums),
        _mm256_extractf128_pd::<1>(sums),
    );
    if _mm_movemask_pd(_mm_cmpgt_pd(m, _mm_setzero_pd())) != 0b11 {
        return None;
    }
    // `log2_f64`, lane by lane: `k` from the offset bits (`(u >> 52) << 52` is `u`'s top
    // twelve bits; `k + 1024` is a small integer, made `f64` by the `2^52` trick), `r`
    // and Estrin's scheme on the same coefficients.
    let bits = _mm_castpd_si128(m);
    let u = _mm_sub_epi64(bits, _mm_set1_epi64x(SQRT_HALF_BITS as i64));
    let top = _mm_and_si128(u, _mm_set1_epi64x(0xFFF0_0000_0000_0000_u64 as i64));
    let r = _mm_sub_pd(_mm_castsi128_pd(_mm_sub_epi64(bits, top)), _mm_set1_pd(1.0));
    let biased = _mm_srli_epi64::<52>(_mm_add_epi64(u, _mm_set1_epi64x(1024 << 52)));
    let k = _mm_sub_pd(
        _mm_castsi128_pd(_mm_or_si128(biased, _mm_set1_epi64x(0x4330_0000_0000_0000))),
        _mm_set1_pd((1u64 << 52) as f64 + 1024.0),
    );
    let c = |i: usize| _mm_set1_pd(LOG2_COEFFS[i]);
    let p = |i: usize| _mm_fmadd_pd(c(i + 1), r, c(i));
    let r2 = _mm_mul_pd(r, r);
    let r4 = _mm_mul_pd(r2, r2);
    let r8 = _mm_mul_pd(r4, r4);
    let q0 = _mm_fmadd_pd(r2, p(2), p(0));
    let q1 = _mm_fmadd_pd(r2, p(6), p(4));
    let q2 = _mm_fmadd_pd(r2, c(10), p(8));
    let q = _mm_fmadd_pd(r8, q2, _mm_fmadd_pd(r4, q1, q0));
    let log2 = _mm_fmadd_pd(r, q, k);
    let lambda = _mm_cvtpd_ps(_mm_mul_pd(_mm_set1_pd(0.5), log2));
    let mut out = [0.0f32; 4];
    // SAFETY: `out` is 16 writable bytes; `storeu` has no alignment requirement.
    unsafe { _mm_storeu_ps(out.as_mut_ptr(), lambda) };
    Some([out[0], out[1]])
}
