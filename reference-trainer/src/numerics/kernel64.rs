//! f32 GEMM for outputs exactly 64 columns wide (the hidden width of SPEC §7's
//! policy), in the canonical order of `simd`: each element of C is the sum over
//! the inner index in increasing order by fused multiply-adds from 0, then
//! α·s, then (β ≠ 0) fma(β, c, α·s). Three implementations of that one order:
//!
//! - AVX-512: a 6 × 64 tile of C lives in 24 zmm registers; each step of the
//!   inner dimension loads one 64-float row of B and broadcasts six elements
//!   of A, wherever A's strides put them (A or Aᵀ alike).
//! - AVX2 + FMA: 6 × 16 tiles in 12 ymm registers, four column blocks per row tile.
//! - Baseline: `f32::mul_add` loops (NEON's fmla on aarch64; a correctly rounded
//!   `fmaf` call on an x86-64 without FMA: slow, but the same bits).
//!
//! None packs A (matrixmultiply copies both operands into tiles on every call:
//! 29% of its GEMM time on the curvature products' 256-row blocks). Only B must
//! have contiguous rows; a transposed B (δ·Wᵀ) is copied once per call, k × 64
//! floats against the m × k × 64 products. The tiling never splits the inner
//! sum, so results depend neither on the path nor on threads.

use crate::numerics::linalg::Strided;
use crate::numerics::simd::SimdPath;
#[cfg(target_arch = "x86_64")]
use std::arch::x86_64::*;

/// The output width this kernel handles.
pub const WIDTH: usize = 64;

/// Rows of C per register tile: 6 × 4 zmm accumulators + 4 rows of B + 1
/// broadcast fit AVX-512's 32 registers, 6 × 2 ymm + 2 + 1 AVX2's 16.
#[cfg(target_arch = "x86_64")]
const TILE_ROWS: usize = 6;

/// C ← α·A·B + β·C with A m × k, C row-major m × 64 (row stride 64), on
/// `path` (which the CPU must have). With β = 0, C's old contents are not read.
///
/// # Safety
/// The strides must address only elements inside the buffers behind `a`, `b`
/// and `c` (c: m·64 floats), `c` must not overlap `a` or `b`, and the CPU must
/// support `path`.
pub unsafe fn gemm_on(
    path: SimdPath,
    (m, k): (usize, usize),
    alpha: f32,
    a: Strided<*const f32>,
    b: Strided<*const f32>,
    beta: f32,
    c: *mut f32,
) {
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
    match path {
        // SAFETY: the CPU has AVX-512F (the caller's contract); B's rows are contiguous.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx512 => unsafe { gemm_avx512((m, k), alpha, a, b, beta, c) },
        // SAFETY: the CPU has AVX2 and FMA (the caller's contract); B's rows are contiguous.
        #[cfg(target_arch = "x86_64")]
        SimdPath::Avx2 => unsafe { gemm_avx2((m, k), alpha, a, b, beta, c) },
        // SAFETY: B's rows are contiguous; the rest is the caller's contract.
        _ => unsafe { gemm_portable((m, k), alpha, a, b, beta, c) },
    }
}

/// `gemm_on` on the process's path.
///
/// # Safety
/// As `gemm_on`, less the CPU's part.
pub unsafe fn gemm(mk: (usize, usize), alpha: f32, a: Strided<*const f32>, b: Strided<*const f32>, beta: f32, c: *mut f32) {
    // SAFETY: the active path is one the CPU supports; the rest is the caller's.
    unsafe { gemm_on(SimdPath::active(), mk, alpha, a, b, beta, c) }
}

/// The canonical order without FMA instructions in the build, row by row; B's
/// rows contiguous. On aarch64 `f32::mul_add` is NEON's fmla. On x86-64 it
/// would be a call to a software `fmaf` per product (100× slower), so each row
/// goes by `fma_by_f64` first and again by `f32::mul_add` only if a step fell
/// in the rare case where the two can differ.
unsafe fn gemm_portable((m, k): (usize, usize), alpha: f32, a: Strided<*const f32>, b: Strided<*const f32>, beta: f32, c: *mut f32) {
    for i in 0..m {
        // SAFETY: A[i, p] and row p of B are inside the caller's buffers.
        let operands = |p: usize| unsafe {
            (*a.ptr.offset(i as isize * a.rows + p as isize * a.cols), std::slice::from_raw_parts(b.ptr.offset(p as isize * b.rows), WIDTH))
        };
        let mut acc = [0.0f32; WIDTH];
        let mut doubtful = !cfg!(target_arch = "x86_64");
        if !doubtful {
            for p in 0..k {
                let (x, row) = operands(p);
                for (s, &y) in acc.iter_mut().zip(row) {
                    *s = fma_by_f64(x, y, *s, &mut doubtful);
                }
            }
        }
        if doubtful {
            acc = [0.0; WIDTH];
            for p in 0..k {
                let (x, row) = operands(p);
                for (s, &y) in acc.iter_mut().zip(row) {
                    *s = x.mul_add(y, *s);
                }
            }
        }
        // SAFETY: row i of C is inside the caller's m × 64 buffer and overlaps nothing read.
        let out = unsafe { std::slice::from_raw_parts_mut(c.add(i * WIDTH), WIDTH) };
        for (o, &s) in out.iter_mut().zip(&acc) {
            let scaled = alpha * s;
            *o = if beta == 0.0 { scaled } else { beta.mul_add(*o, scaled) };
        }
    }
}

/// fma(x, y, s) in f32 by f64 arithmetic: x·y is exact in f64, so r = x·y + s
/// is rounded once there, and then to f32. The second rounding can only differ
/// from fma's single rounding when r lands exactly on the midpoint of two f32
/// values (every f32 value and midpoint is an f64, so a rounding that does not
/// land on one cannot cross one), or leaves f32's normal range (its grid is
/// coarser there); both set `doubtful`, for the caller to redo the step exactly.
#[inline(always)]
fn fma_by_f64(x: f32, y: f32, s: f32, doubtful: &mut bool) -> f32 {
    let r = f64::from(x) * f64::from(y) + f64::from(s);
    // The 29 bits an f64 has below an f32's last: a midpoint is 1 followed by zeros.
    let midpoint = r.to_bits() & 0x1fff_ffff == 0x1000_0000;
    let outside = r != 0.0 && !(r.abs() >= f64::from(f32::MIN_POSITIVE) && r.abs() <= f64::from(f32::MAX));
    *doubtful |= midpoint | outside;
    r as f32
}

/// Row i's start, formed by wrapping arithmetic: with no rows left (or k = 0)
/// it need not lie in A.
#[cfg(target_arch = "x86_64")]
fn rows_from(a: Strided<*const f32>, i: usize) -> Strided<*const f32> {
    Strided { ptr: a.ptr.wrapping_offset(i as isize * a.rows), ..a }
}

/// `gemm` on AVX2 + FMA with B's rows contiguous (`b.cols` = 1).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn gemm_avx2((m, k): (usize, usize), alpha: f32, a: Strided<*const f32>, b: Strided<*const f32>, beta: f32, c: *mut f32) {
    let mut i = 0;
    while i < m {
        let rows = (m - i).min(TILE_ROWS);
        let (a, c) = (rows_from(a, i), c.wrapping_add(i * WIDTH));
        for block in 0..WIDTH / 16 {
            let b = Strided { ptr: b.ptr.wrapping_add(block * 16), ..b };
            let c = c.wrapping_add(block * 16);
            // SAFETY: rows i..i + rows of A and C, columns block·16.. + 16 of B and C, are inside the buffers.
            unsafe {
                match rows {
                    6 => tile_avx2::<6>(k, alpha, a, b, beta, c),
                    5 => tile_avx2::<5>(k, alpha, a, b, beta, c),
                    4 => tile_avx2::<4>(k, alpha, a, b, beta, c),
                    3 => tile_avx2::<3>(k, alpha, a, b, beta, c),
                    2 => tile_avx2::<2>(k, alpha, a, b, beta, c),
                    _ => tile_avx2::<1>(k, alpha, a, b, beta, c),
                }
            }
        }
        i += rows;
    }
}

/// R rows × 16 columns of C: R × 2 accumulators over the whole inner
/// dimension, then one pass that applies α and β.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
#[inline]
unsafe fn tile_avx2<const R: usize>(k: usize, alpha: f32, a: Strided<*const f32>, b: Strided<*const f32>, beta: f32, c: *mut f32) {
    let mut acc = [[_mm256_setzero_ps(); 2]; R];
    for p in 0..k as isize {
        // SAFETY: B[p, 0..16] (from this block's start) and A[r, p] for r < R are inside the caller's buffers.
        unsafe {
            let row = b.ptr.offset(p * b.rows);
            let bv = [_mm256_loadu_ps(row), _mm256_loadu_ps(row.add(8))];
            for (r, acc) in acc.iter_mut().enumerate() {
                let av = _mm256_set1_ps(*a.ptr.offset(r as isize * a.rows + p * a.cols));
                acc[0] = _mm256_fmadd_ps(av, bv[0], acc[0]);
                acc[1] = _mm256_fmadd_ps(av, bv[1], acc[1]);
            }
        }
    }
    let (alpha, beta_v) = (_mm256_set1_ps(alpha), _mm256_set1_ps(beta));
    for (r, acc) in acc.iter().enumerate() {
        for (q, &x) in acc.iter().enumerate() {
            // SAFETY: C's row r, these 16 columns, are inside the caller's m × 64 buffer.
            unsafe {
                let out = c.add(r * WIDTH + q * 8);
                let scaled = _mm256_mul_ps(alpha, x);
                let value = if beta == 0.0 { scaled } else { _mm256_fmadd_ps(beta_v, _mm256_loadu_ps(out), scaled) };
                _mm256_storeu_ps(out, value);
            }
        }
    }
}

/// `gemm` on AVX-512 with B's rows contiguous (`b.cols` = 1).
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn gemm_avx512((m, k): (usize, usize), alpha: f32, a: Strided<*const f32>, b: Strided<*const f32>, beta: f32, c: *mut f32) {
    let rows_from = |i: usize| rows_from(a, i);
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
    fn every_path_gives_the_same_bits_within_the_rounding_bound_of_a_naive_product() {
        let paths: Vec<SimdPath> = SimdPath::ALL.into_iter().filter(|p| p.supported()).collect();
        let mut seed = 5u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 40) as f32 / (1u64 << 24) as f32) - 0.5
        };
        // Every remainder of the 6-row tile, inner dimensions 0 to 2000.
        for (m, k) in [(1, 3), (5, 64), (6, 2), (7, 0), (11, 1), (13, 64), (64, 256), (256, 64), (64, 2000)] {
            for (ta, tb, alpha, beta) in
                [(false, false, 1.0, 0.0), (true, false, 1.0, 1.0), (false, true, 0.5, 0.0), (true, true, -1.0, -1.5)]
            {
                let a: Vec<f32> = (0..m * k).map(|_| next()).collect();
                let b: Vec<f32> = (0..k * WIDTH).map(|_| next()).collect();
                // A[i, p] and B[p, j], plain (row-major) or as the transpose of row-major data.
                let (rsa, csa) = if ta { (1, m as isize) } else { (k as isize, 1) };
                let (rsb, csb) = if tb { (1, k as isize) } else { (WIDTH as isize, 1) };
                let old: Vec<f32> = (0..m * WIDTH).map(|_| next()).collect();
                let (sa, sb) = (Strided { ptr: a.as_ptr(), rows: rsa, cols: csa }, Strided { ptr: b.as_ptr(), rows: rsb, cols: csb });
                let results: Vec<Vec<f32>> = paths
                    .iter()
                    .map(|&path| {
                        let mut c = if beta == 0.0 { vec![f32::NAN; m * WIDTH] } else { old.clone() };
                        // SAFETY: the strides address exactly the m × k and k × 64 buffers; the CPU has the path.
                        unsafe { gemm_on(path, (m, k), alpha, sa, sb, beta, c.as_mut_ptr()) };
                        c
                    })
                    .collect();
                for (path, c) in paths.iter().zip(&results) {
                    let same = c.iter().zip(&results[0]).all(|(x, y)| x.to_bits() == y.to_bits());
                    assert!(same, "{m}x{k} ta {ta} tb {tb}: {} differs from {}", path.name(), paths[0].name());
                }
                let c = &results[0];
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

    #[test]
    fn fma_by_f64_equals_fused_multiply_add_or_says_it_may_not() {
        // Random operands over many scales, and the midpoint cases built on purpose:
        // x·y + s exactly halfway between two f32 values after a first rounding.
        let mut seed = 9u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            seed
        };
        let (mut checked, mut flagged) = (0u32, 0u32);
        for _ in 0..2_000_000 {
            let r = next();
            let scale = |bits: u64| ((bits % 60) as i32 - 30) as f32;
            let f = |bits: u64, e: u64| ((bits >> 40) as f32 / (1u64 << 24) as f32 - 0.5) * scale(e).exp2();
            let (x, y, s) = (f(r, r >> 7), f(next(), r >> 13), f(next(), r >> 19));
            let mut doubtful = false;
            let got = fma_by_f64(x, y, s, &mut doubtful);
            checked += 1;
            if doubtful {
                flagged += 1;
            } else {
                assert_eq!(got.to_bits(), x.mul_add(y, s).to_bits(), "fma({x:e}, {y:e}, {s:e})");
            }
        }
        assert!(flagged < checked / 1000, "{flagged} of {checked} flagged");
        // A double rounding worked by hand: 8392705 · 16769026 = 2⁴⁷ + 2, so x·y = 2⁻²⁴ + 2⁻⁷⁰
        // for x = 8392705·2⁻²³ and y = 16769026·2⁻⁴⁸, both f32. 1 + x·y rounds in f64 to
        // 1 + 2⁻²⁴, the midpoint of 1 and 1 + 2⁻²³, which then ties to even: 1. The
        // single rounding of fma goes up: 1 + 2⁻²³. The step must be flagged.
        let (x, y) = (8_392_705.0f32 * 2f32.powi(-23), 16_769_026.0f32 * 2f32.powi(-48));
        let mut doubtful = false;
        let twice = fma_by_f64(x, y, 1.0, &mut doubtful);
        assert!(doubtful);
        assert_eq!((twice, x.mul_add(y, 1.0)), (1.0, 1.0 + f32::EPSILON));
    }

    #[test]
    fn each_element_is_one_fused_chain_in_increasing_order_then_alpha_then_fused_beta() {
        // Values worked by hand, with ε = 2⁻²³ and q = 1 + 2ε (an f32): q² = 1 + 4ε + 4ε²
        // is not, so whether its 4ε² survives tells the orders apart.
        let eps = f64::from(f32::EPSILON);
        let q = 1.0f32 + 2.0 * f32::EPSILON;
        let kept = (4.0 * eps * (1.0 + eps)) as f32; // 4ε + 4ε², exact in f32
        let a = [-1.0f32, q];
        let mut b = vec![0.0f32; 2 * WIDTH];
        (b[0], b[1], b[WIDTH]) = (1.0, 1.0, q);
        let (sa, sb) = (Strided { ptr: a.as_ptr(), rows: 2, cols: 1 }, Strided { ptr: b.as_ptr(), rows: WIDTH as isize, cols: 1 });
        for path in SimdPath::ALL.into_iter().filter(|p| p.supported()) {
            // Column 0: fma(q, q, fma(−1, 1, 0)) = −1 + q² exactly = 4ε + 4ε². Unfused,
            // q² rounds to 1 + 4ε first (4ε); inner index decreasing, fma(−1, 1, round(q²)) = 4ε too.
            // Column 1: fma(q, 0, fma(−1, 1, 0)) = −1.
            let mut c = vec![f32::NAN; WIDTH];
            // SAFETY: a is 1 × 2, b 2 × 64, c 1 × 64; the CPU has the path.
            unsafe { gemm_on(path, (1, 2), 1.0, sa, sb, 0.0, c.as_mut_ptr()) };
            assert_eq!((c[0], c[1], c[2]), (kept, -1.0, 0.0), "{}", path.name());
            // β = q on c = (0, q, 0, …): column 1 is fma(q, q, −1) = 4ε + 4ε² (unfused: 4ε),
            // column 0 is fma(q, 0, s) = s.
            let mut c = vec![0.0f32; WIDTH];
            c[1] = q;
            // SAFETY: as above.
            unsafe { gemm_on(path, (1, 2), 1.0, sa, sb, q, c.as_mut_ptr()) };
            assert_eq!((c[0], c[1]), (kept, kept), "{}", path.name());
            // α scales s before β·c is added: 2·s = 8ε + 8ε².
            let mut c = vec![f32::NAN; WIDTH];
            // SAFETY: as above.
            unsafe { gemm_on(path, (1, 2), 2.0, sa, sb, 0.0, c.as_mut_ptr()) };
            assert_eq!((c[0], c[1]), (2.0 * kept, -2.0), "{}", path.name());
        }
    }
}
