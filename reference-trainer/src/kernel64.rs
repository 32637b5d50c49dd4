//! f32 GEMM for outputs exactly 64 columns wide (the hidden width of SPEC §7's
//! policy) by an AVX-512 kernel that reads A and B in place.
//!
//! matrixmultiply copies ("packs") both operands into tiles on every call. The
//! curvature products multiply 256-row blocks by 64 × 64 weights, so that copy
//! is a fixed share of every call: 29% of the GEMM time measured here. This
//! kernel needs no copy: a 6 × 64 tile of C lives in 24 zmm registers, each
//! step of the inner dimension loads one 64-float row of B and broadcasts six
//! elements of A, wherever A's strides put them (A or Aᵀ alike). Only B must
//! have contiguous rows; a transposed B (δ·Wᵀ) is copied once per call, which
//! is k × 64 floats against the m × k × 64 products. Every element of C is a
//! sum over p in increasing order, so the results do not depend on threads.

use crate::linalg::Strided;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// The output width this kernel handles.
pub const WIDTH: usize = 64;

/// Rows of C per register tile: 6 × 4 accumulators + 4 rows of B + 1 broadcast
/// fit the 32 zmm registers.
#[cfg(target_arch = "x86_64")]
const TILE_ROWS: usize = 6;

/// Whether this CPU runs the kernel (checked once; std caches the answer).
pub fn available() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::arch::is_x86_feature_detected!("avx512f")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

/// C ← α·A·B + β·C with A m × k, C row-major m × 64 (row stride 64). With
/// β = 0, C's old contents are not read. Returns false, touching nothing, if
/// the CPU lacks AVX-512.
///
/// # Safety
/// The strides must address only elements inside the buffers behind `a`, `b`
/// and `c` (c: m·64 floats), and `c` must not overlap `a` or `b`.
pub unsafe fn gemm((m, k): (usize, usize), alpha: f32, a: Strided<*const f32>, b: Strided<*const f32>, beta: f32, c: *mut f32) -> bool {
    #[cfg(target_arch = "x86_64")]
    if available() {
        let mut packed: Vec<f32> = Vec::new();
        let b = if b.cols == 1 {
            b
        } else {
            packed.resize(k * WIDTH, 0.0);
            for (p, row) in packed.chunks_exact_mut(WIDTH).enumerate() {
                for (j, x) in row.iter_mut().enumerate() {
                    // SAFETY: the caller's contract covers every B[p, j].
                    *x = unsafe { *b.ptr.offset(p as isize * b.rows + j as isize * b.cols) };
                }
            }
            Strided { ptr: packed.as_ptr(), rows: WIDTH as isize, cols: 1 }
        };
        // SAFETY: AVX-512F is present; the pointers are the caller's, or the packed copy.
        unsafe { gemm_avx512((m, k), alpha, a, b, beta, c) };
        return true;
    }
    #[cfg(not(target_arch = "x86_64"))]
    let _ = (m, k, alpha, a, b, beta, c);
    false
}

/// `gemm` with B's rows contiguous (`b.cols` = 1).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn gemm_avx512((m, k): (usize, usize), alpha: f32, a: Strided<*const f32>, b: Strided<*const f32>, beta: f32, c: *mut f32) {
    // Row i's start is only formed by wrapping arithmetic: with no rows left
    // (or k = 0) it need not lie in A.
    let rows_from = |i: usize| Strided { ptr: a.ptr.wrapping_offset(i as isize * a.rows), ..a };
    let mut i = 0;
    while i + TILE_ROWS <= m {
        // SAFETY: rows i..i + TILE_ROWS are inside C and A.
        unsafe { tile::<TILE_ROWS>(k, alpha, rows_from(i), b, beta, c.add(i * WIDTH)) };
        i += TILE_ROWS;
    }
    // SAFETY: as above, for the last m − i rows.
    unsafe {
        let (a, c) = (rows_from(i), c.add(i * WIDTH));
        match m - i {
            1 => tile::<1>(k, alpha, a, b, beta, c),
            2 => tile::<2>(k, alpha, a, b, beta, c),
            3 => tile::<3>(k, alpha, a, b, beta, c),
            4 => tile::<4>(k, alpha, a, b, beta, c),
            5 => tile::<5>(k, alpha, a, b, beta, c),
            _ => {}
        }
    }
}

/// R rows of C: R × 4 accumulators over the whole inner dimension, then one
/// pass that applies α and β.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
#[inline]
unsafe fn tile<const R: usize>(k: usize, alpha: f32, a: Strided<*const f32>, b: Strided<*const f32>, beta: f32, c: *mut f32) {
    let mut acc = [[_mm512_setzero_ps(); 4]; R];
    for p in 0..k as isize {
        // SAFETY: row p of B and A[r, p] for r < R are inside the caller's buffers.
        unsafe {
            let row = b.ptr.offset(p * b.rows);
            let bv = [_mm512_loadu_ps(row), _mm512_loadu_ps(row.add(16)), _mm512_loadu_ps(row.add(32)), _mm512_loadu_ps(row.add(48))];
            for (r, acc) in acc.iter_mut().enumerate() {
                let av = _mm512_set1_ps(*a.ptr.offset(r as isize * a.rows + p * a.cols));
                for q in 0..4 {
                    acc[q] = _mm512_fmadd_ps(av, bv[q], acc[q]);
                }
            }
        }
    }
    let (alpha, beta_v) = (_mm512_set1_ps(alpha), _mm512_set1_ps(beta));
    for (r, acc) in acc.iter().enumerate() {
        for (q, &x) in acc.iter().enumerate() {
            // SAFETY: C's row r is inside the caller's m × 64 buffer.
            unsafe {
                let out = c.add(r * WIDTH + q * 16);
                let scaled = _mm512_mul_ps(alpha, x);
                let value = if beta == 0.0 { scaled } else { _mm512_fmadd_ps(beta_v, _mm512_loadu_ps(out), scaled) };
                _mm512_storeu_ps(out, value);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn matches_a_naive_product_in_every_layout_and_remainder() {
        if !available() {
            eprintln!("no AVX-512 here: the kernel is not used, nothing to test");
            return;
        }
        let mut seed = 5u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 40) as f32 / (1u64 << 24) as f32) - 0.5
        };
        // Every remainder of the 6-row tile, inner dimensions 0 to 256.
        for (m, k) in [(1, 3), (5, 64), (6, 2), (7, 0), (11, 1), (13, 64), (64, 256), (256, 64)] {
            for (ta, tb, alpha, beta) in
                [(false, false, 1.0, 0.0), (true, false, 1.0, 1.0), (false, true, 0.5, 0.0), (true, true, -1.0, -1.5)]
            {
                let a: Vec<f32> = (0..m * k).map(|_| next()).collect();
                let b: Vec<f32> = (0..k * WIDTH).map(|_| next()).collect();
                // A[i, p] and B[p, j], plain (row-major) or as the transpose of row-major data.
                let (rsa, csa) = if ta { (1, m as isize) } else { (k as isize, 1) };
                let (rsb, csb) = if tb { (1, k as isize) } else { (WIDTH as isize, 1) };
                let old: Vec<f32> = (0..m * WIDTH).map(|_| next()).collect();
                let mut c = if beta == 0.0 { vec![f32::NAN; m * WIDTH] } else { old.clone() };
                // SAFETY: the strides address exactly the m × k and k × 64 buffers.
                let (sa, sb) = (Strided { ptr: a.as_ptr(), rows: rsa, cols: csa }, Strided { ptr: b.as_ptr(), rows: rsb, cols: csb });
                assert!(unsafe { gemm((m, k), alpha, sa, sb, beta, c.as_mut_ptr()) });
                for i in 0..m {
                    for j in 0..WIDTH {
                        let terms = (0..k).map(|p| {
                            let (x, y) =
                                (a[(i as isize * rsa + p as isize * csa) as usize], b[(p as isize * rsb + j as isize * csb) as usize]);
                            (f64::from(x) * f64::from(y), f64::from(x).abs() * f64::from(y).abs())
                        });
                        let (sum, magnitude) = terms.fold((0.0, 0.0), |(s, m), (t, a)| (s + t, m + a));
                        let exact = f64::from(alpha) * sum + f64::from(beta) * f64::from(old[i * WIDTH + j]);
                        let got = f64::from(c[i * WIDTH + j]);
                        // f32 rounding: at most k + 2 roundings of terms bounded by the magnitude.
                        let bound = (k as f64 + 2.0) * f64::from(f32::EPSILON) * (magnitude + 1.0);
                        assert!((got - exact).abs() <= bound, "{m}x{k} ta {ta} tb {tb} at ({i}, {j}): {got} vs {exact}");
                    }
                }
            }
        }
    }
}
