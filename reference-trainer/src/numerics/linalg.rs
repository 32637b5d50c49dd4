//! Dense row-major matrices over the trainer's float types, and the one GEMM
//! everything goes through.
//!
//! matrixmultiply takes arbitrary strides, so transposed operands cost nothing:
//! a `View` is a matrix or its transpose over borrowed data. f32 products with
//! 64-column outputs go to `kernel64` instead, and products with a side of at
//! most 4 to vectorised loops (`skinny`). Each of the three computes in the
//! canonical order that `simd` defines, so every CPU path gives the same bits.

use crate::numerics::kernel64;
use std::fmt::Debug;
use std::iter::Sum;
use std::ops::{Add, AddAssign, Div, Mul, MulAssign, Neg, Sub, SubAssign};

/// The trainer's working precision. pytorch-maml-rl trains in f32 too; f32
/// GEMM runs at 2.2× the f64 rate here (80 vs 35 GFLOP/s, 2000×64·64×64).
/// Every derivative is proven by finite differences on the f64 instance.
pub type Real = f32;

/// What the policy's batch arithmetic needs of a float type.
pub trait Float:
    Copy
    + Default
    + Debug
    + PartialOrd
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
    + AddAssign
    + SubAssign
    + MulAssign
    + Sum
{
    const ZERO: Self;
    const ONE: Self;
    /// The nearest value to `x`.
    fn of(x: f64) -> Self;
    /// The exact value as f64.
    fn wide(self) -> f64;
    /// tanh: the library's for f64; for f32 a rational approximation within
    /// 4e-7 of the true value (see `fast_tanh`), 13× faster than `f32::tanh`.
    fn tanh(self) -> Self;
    /// C ← α·A·B + β·C for A m × k, B k × n: matrixmultiply's, for f32 after
    /// `kernel64` (see `sgemm`).
    ///
    /// # Safety
    /// The strides must address only elements inside the three buffers.
    unsafe fn gemm_raw(
        mkn: (usize, usize, usize),
        alpha: Self,
        a: Strided<*const Self>,
        b: Strided<*const Self>,
        beta: Self,
        c: Strided<*mut Self>,
    );
}

/// An operand of a raw GEMM: its first element and its row and column strides
/// (element (i, j) at `ptr + i·rows + j·cols`), as matrixmultiply takes them.
#[derive(Clone, Copy, Debug)]
pub struct Strided<P> {
    pub ptr: P,
    pub rows: isize,
    pub cols: isize,
}

/// `Float` for a primitive float: its matrixmultiply GEMM and its tanh.
macro_rules! impl_float {
    ($t:ty, $gemm:path, $tanh:path) => {
        impl Float for $t {
            const ZERO: Self = 0.0;
            const ONE: Self = 1.0;
            #[inline]
            fn of(x: f64) -> Self {
                x as $t
            }
            #[inline]
            fn wide(self) -> f64 {
                self as f64
            }
            #[inline]
            fn tanh(self) -> Self {
                $tanh(self)
            }
            #[inline]
            unsafe fn gemm_raw(
                mkn: (usize, usize, usize),
                alpha: Self,
                a: Strided<*const Self>,
                b: Strided<*const Self>,
                beta: Self,
                c: Strided<*mut Self>,
            ) {
                // SAFETY: forwarded from the caller's contract.
                unsafe { $gemm(mkn, alpha, a, b, beta, c) }
            }
        }
    };
}

impl_float!(f64, dgemm, f64::tanh);
impl_float!(f32, sgemm, fast_tanh);

/// f64 products: matrixmultiply's.
///
/// # Safety
/// As `Float::gemm_raw`.
unsafe fn dgemm(
    (m, k, n): (usize, usize, usize),
    alpha: f64,
    a: Strided<*const f64>,
    b: Strided<*const f64>,
    beta: f64,
    c: Strided<*mut f64>,
) {
    // SAFETY: forwarded from the caller's contract.
    unsafe { matrixmultiply::dgemm(m, k, n, alpha, a.ptr, a.rows, a.cols, b.ptr, b.rows, b.cols, beta, c.ptr, c.rows, c.cols) }
}

/// f32 products: outputs 64 columns wide (the hidden layers') by `kernel64`,
/// everything else by matrixmultiply.
///
/// # Safety
/// As `Float::gemm_raw`.
unsafe fn sgemm(
    (m, k, n): (usize, usize, usize),
    alpha: f32,
    a: Strided<*const f32>,
    b: Strided<*const f32>,
    beta: f32,
    c: Strided<*mut f32>,
) {
    if n == kernel64::WIDTH && c.rows == n as isize && c.cols == 1 {
        // SAFETY: the caller's contract, and C row-major m × 64 as kernel64 needs.
        return unsafe { kernel64::gemm((m, k), alpha, a, b, beta, c.ptr) };
    }
    // SAFETY: forwarded from the caller's contract.
    unsafe { matrixmultiply::sgemm(m, k, n, alpha, a.ptr, a.rows, a.cols, b.ptr, b.rows, b.cols, beta, c.ptr, c.rows, c.cols) }
}

/// tanh in f32 by the 13/6 rational minimax approximation that Eigen uses
/// (`generic_fast_tanh_float`), on x clamped to ±7.905 where tanh rounds to ±1.
/// Branch-free, so the compiler vectorises the loops that call it.
#[inline]
pub fn fast_tanh(x: f32) -> f32 {
    let x = x.clamp(-7.905_311, 7.905_311);
    let x2 = x * x;
    let mut p = -2.760_768_5e-16f32;
    p = p * x2 + 2.000_188e-13;
    p = p * x2 + -8.604_672e-11;
    p = p * x2 + 5.122_297e-8;
    p = p * x2 + 1.485_722_4e-5;
    p = p * x2 + 6.372_619e-4;
    p = p * x2 + 4.893_524_6e-3;
    p *= x;
    let mut q = 1.198_258_4e-6f32;
    q = q * x2 + 1.185_347e-4;
    q = q * x2 + 2.268_434_7e-3;
    q = q * x2 + 4.893_525e-3;
    p / q
}

/// An owned row-major matrix.
#[derive(Clone, Debug, PartialEq, Default)]
pub struct Mat<F> {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<F>,
}

impl<F: Float> Mat<F> {
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Mat { rows, cols, data: vec![F::ZERO; rows * cols] }
    }

    pub fn from_vec(rows: usize, cols: usize, data: Vec<F>) -> Self {
        assert_eq!(data.len(), rows * cols, "matrix data length");
        Mat { rows, cols, data }
    }

    /// Reshapes in place, keeping the allocation; the contents are unspecified.
    pub fn reshape(&mut self, rows: usize, cols: usize) {
        self.rows = rows;
        self.cols = cols;
        self.data.resize(rows * cols, F::ZERO);
    }

    /// Adds `row` to every row.
    pub fn add_to_rows(&mut self, row: &[F]) {
        assert_eq!(row.len(), self.cols, "row length");
        for chunk in self.data.chunks_exact_mut(self.cols.max(1)) {
            chunk.iter_mut().zip(row).for_each(|(x, &b)| *x += b);
        }
    }

    pub fn row(&self, i: usize) -> &[F] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    pub fn row_mut(&mut self, i: usize) -> &mut [F] {
        &mut self.data[i * self.cols..(i + 1) * self.cols]
    }

    pub fn view(&self) -> View<'_, F> {
        View::new(&self.data, self.rows, self.cols)
    }

    /// The elements of rows `r`, row-major.
    pub fn rows_data(&self, r: std::ops::Range<usize>) -> &[F] {
        &self.data[r.start * self.cols..r.end * self.cols]
    }

    /// Rows `r` as a matrix.
    pub fn rows_view(&self, r: std::ops::Range<usize>) -> View<'_, F> {
        View::new(self.rows_data(r.clone()), r.len(), self.cols)
    }

    /// Σ over rows, added into `out`.
    pub fn add_column_sums(&self, out: &mut [F]) {
        add_column_sums(&self.data, self.cols, out);
    }
}

any_cpu! {
/// Σ over the rows of the row-major `data` (`cols` wide), added into `out`.
fn add_column_sums<F: Float>(data: &[F], cols: usize, out: &mut [F]) {
    for row in data.chunks_exact(cols.max(1)) {
        for (o, &x) in out.iter_mut().zip(row) {
            *o += x;
        }
    }
}
}

/// A borrowed matrix with strides; `t()` swaps them.
#[derive(Clone, Copy, Debug)]
pub struct View<'a, F> {
    data: &'a [F],
    rows: usize,
    cols: usize,
    row_stride: isize,
    col_stride: isize,
}

impl<'a, F: Float> View<'a, F> {
    /// A row-major `rows × cols` matrix over `data`.
    pub fn new(data: &'a [F], rows: usize, cols: usize) -> Self {
        assert!(data.len() >= rows * cols, "view past the end of its data");
        View { data, rows, cols, row_stride: cols as isize, col_stride: 1 }
    }

    pub fn t(self) -> Self {
        View { rows: self.cols, cols: self.rows, row_stride: self.col_stride, col_stride: self.row_stride, ..self }
    }

    #[inline]
    fn at(&self, i: usize, j: usize) -> F {
        self.data[i * self.row_stride as usize + j * self.col_stride as usize]
    }

    /// Row i as a slice; only for a view whose rows are contiguous.
    #[inline]
    fn row_slice(&self, i: usize) -> &[F] {
        assert_eq!(self.col_stride, 1, "row_slice of a view with strided rows");
        let start = i * self.row_stride as usize;
        &self.data[start..start + self.cols]
    }
}

/// Defines a generic function over `F: Float` whose loops are compiled three
/// times: for the baseline target (SSE2, 4 f32 lanes), for AVX2 + FMA (8) and
/// for AVX-512 (16), run on the process's `SimdPath`. The same operations in
/// the same order, separate multiplies and adds (Rust never fuses them), so the
/// same results on every path; only the vector width differs.
macro_rules! any_cpu {
    ($(#[$attr:meta])* $vis:vis fn $name:ident<F: Float>($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? $body:block) => {
        $(#[$attr])*
        $vis fn $name<F: Float>($($arg: $ty),*) $(-> $ret)? {
            #[inline(always)]
            fn portable<F: Float>($($arg: $ty),*) $(-> $ret)? $body
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx512f")]
            unsafe fn avx512<F: Float>($($arg: $ty),*) $(-> $ret)? {
                portable($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = "avx2,fma")]
            unsafe fn avx2<F: Float>($($arg: $ty),*) $(-> $ret)? {
                portable($($arg),*)
            }
            match $crate::numerics::simd::SimdPath::active() {
                // SAFETY: the active path is one the CPU has.
                #[cfg(target_arch = "x86_64")]
                $crate::numerics::simd::SimdPath::Avx512 => unsafe { avx512($($arg),*) },
                // SAFETY: as above.
                #[cfg(target_arch = "x86_64")]
                $crate::numerics::simd::SimdPath::Avx2 => unsafe { avx2($($arg),*) },
                _ => portable($($arg),*),
            }
        }
    };
}
pub(crate) use any_cpu;

/// Output sides up to this go to `skinny`: 2D navigation's action and
/// observation dimensions, where matrixmultiply's 16-wide tiles would waste
/// most of their work. Measured on 256-row blocks: 2 columns 4.2 µs by loops
/// against 7.9 by matrixmultiply, 6 columns 10.7 against 7.7. (A small inner
/// dimension wastes nothing there, so it stays.)
const SKINNY: usize = 4;

/// C ← A·B + β·C, with C row-major `A.rows × B.cols`. With β = 0, C's old
/// contents are not read. There is no α: with α = 1 matrixmultiply's FMA
/// kernels agree bit for bit whatever their tile shapes (see `simd`), with
/// other α their edge tiles round differently.
pub fn gemm<F: Float>(a: View<'_, F>, b: View<'_, F>, beta: F, c: &mut [F]) {
    let alpha = F::ONE;
    assert_eq!(a.cols, b.rows, "inner dimensions");
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert!(c.len() >= m * n, "output too small");
    if m == 0 || n == 0 {
        return;
    }
    if skinny(alpha, a, b, beta, &mut c[..m * n]) {
        return;
    }
    // SAFETY: the asserts above and in `View::new` keep every index that the
    // strides address inside the three slices; `c` is borrowed mutably alone.
    unsafe {
        F::gemm_raw(
            (m, k, n),
            alpha,
            Strided { ptr: a.data.as_ptr(), rows: a.row_stride, cols: a.col_stride },
            Strided { ptr: b.data.as_ptr(), rows: b.row_stride, cols: b.col_stride },
            beta,
            Strided { ptr: c.as_mut_ptr(), rows: n as isize, cols: 1 },
        );
    }
}

any_cpu! {
/// The product by plain loops that the compiler vectorises, when C has at most
/// `SKINNY` columns or rows and the large operand's layout suits; false otherwise.
fn skinny<F: Float>(alpha: F, a: View<'_, F>, b: View<'_, F>, beta: F, c: &mut [F]) -> bool {
    let (m, k, n) = (a.rows, a.cols, b.cols);
    let scale = |acc: F, old: &mut F| *old = if beta == F::ZERO { alpha * acc } else { alpha * acc + beta * *old };
    if n <= SKINNY && a.col_stride == 1 {
        // Rows of A against the few columns of B: dot products over k.
        let bt: Vec<F> = (0..n).flat_map(|j| (0..k).map(move |p| b.at(p, j))).collect();
        for (i, c_row) in c.chunks_exact_mut(n).enumerate() {
            let a_row = a.row_slice(i);
            for (j, out) in c_row.iter_mut().enumerate() {
                scale(dot_lanes(a_row, &bt[j * k..(j + 1) * k]), out);
            }
        }
    } else if n <= SKINNY && a.row_stride == 1 {
        // A = Xᵀ for a row-major X (k × m): Σ_p X_p·B[p, j] as scaled row sums.
        let mut acc = vec![F::ZERO; n * m];
        for p in 0..k {
            let x_row = &a.data[p * a.col_stride as usize..][..m];
            for j in 0..n {
                axpy(b.at(p, j), x_row, &mut acc[j * m..(j + 1) * m]);
            }
        }
        for (i, c_row) in c.chunks_exact_mut(n).enumerate() {
            for (j, out) in c_row.iter_mut().enumerate() {
                scale(acc[j * m + i], out);
            }
        }
    } else if m <= SKINNY && b.col_stride == 1 {
        // A few rows of C, each a long combination of the rows of B.
        let mut acc = vec![F::ZERO; m * n];
        for p in 0..k {
            let b_row = b.row_slice(p);
            for i in 0..m {
                axpy(a.at(i, p), b_row, &mut acc[i * n..(i + 1) * n]);
            }
        }
        c.iter_mut().zip(&acc).for_each(|(out, &x)| scale(x, out));
    } else {
        return false;
    }
    true
}
}

/// aᵀb in F with eight fixed partial sums (a fixed order, so the same bits
/// every run) that the compiler keeps in vector lanes.
#[inline]
pub fn dot_lanes<F: Float>(a: &[F], b: &[F]) -> F {
    let mut lanes = [F::ZERO; 8];
    let (a8, b8) = (a.chunks_exact(8), b.chunks_exact(8));
    let tail: F = a8.remainder().iter().zip(b8.remainder()).map(|(&x, &y)| x * y).sum();
    for (x, y) in a8.zip(b8) {
        for l in 0..8 {
            lanes[l] += x[l] * y[l];
        }
    }
    lanes.iter().copied().sum::<F>() + tail
}

/// aᵀb, accumulated in f64 so that long f32 vectors keep their digits.
#[inline]
pub fn dot<F: Float>(a: &[F], b: &[F]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x.wide() * y.wide()).sum()
}

/// y ← y + α·x.
#[inline]
pub fn axpy<F: Float>(alpha: F, x: &[F], y: &mut [F]) {
    for (y, &x) in y.iter_mut().zip(x) {
        *y += alpha * x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn matmul<F: Float>(a: View<'_, F>, b: View<'_, F>) -> Mat<F> {
        let mut c = Mat::zeros(a.rows, b.cols);
        gemm(a, b, F::ZERO, &mut c.data);
        c
    }

    #[test]
    fn gemm_with_transposes_matches_a_naive_product() {
        let a = Mat::from_vec(3, 2, vec![1.0, 2.0, 3.0, 4.0, 5.0, 6.0]);
        let b = Mat::from_vec(3, 2, vec![0.5, -1.0, 2.0, 0.0, 1.0, 3.0]);
        // Aᵀ·B: 2 × 2.
        let c = matmul(a.view().t(), b.view());
        let naive = |i: usize, j: usize| (0..3).map(|k| a.row(k)[i] * b.row(k)[j]).sum::<f64>();
        for i in 0..2 {
            for j in 0..2 {
                assert_eq!(c.row(i)[j], naive(i, j));
            }
        }
        // A·Bᵀ: 3 × 3, accumulated with β = 1.
        let mut d = Mat::from_vec(3, 3, vec![1.0; 9]);
        gemm(a.view(), b.view().t(), 1.0, &mut d.data);
        assert_eq!(d.row(2)[1], 1.0 + (5.0 * 2.0 + 6.0 * 0.0));
        // The f32 instance agrees on exactly representable values.
        let a32 = Mat::from_vec(3, 2, a.data.iter().map(|&x| x as f32).collect());
        let b32 = Mat::from_vec(3, 2, b.data.iter().map(|&x| x as f32).collect());
        let c32 = matmul(a32.view().t(), b32.view());
        assert!(c32.data.iter().zip(&c.data).all(|(x, y)| f64::from(*x) == *y));
    }

    #[test]
    fn skinny_products_match_a_naive_product_in_every_layout() {
        // Shapes with one small side (the skinny paths) and none (matrixmultiply),
        // each operand plain or transposed, β = 0 and β ≠ 0.
        let mut seed = 1u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 33) as f64 / (1u64 << 31) as f64) - 0.5
        };
        for (m, k, n) in [(37, 19, 2), (37, 2, 19), (2, 37, 19), (3, 1, 4), (1, 9, 1), (37, 19, 23), (5, 0, 3)] {
            for (ta, tb, beta) in [(false, false, 0.0), (true, false, 0.5), (false, true, 0.0), (true, true, -1.5)] {
                let a_data: Vec<f64> = (0..m * k).map(|_| next()).collect();
                let b_data: Vec<f64> = (0..k * n).map(|_| next()).collect();
                let a = if ta { View::new(&a_data, k, m).t() } else { View::new(&a_data, m, k) };
                let b = if tb { View::new(&b_data, n, k).t() } else { View::new(&b_data, k, n) };
                let old: Vec<f64> = (0..m * n).map(|_| next()).collect();
                let mut c = if beta == 0.0 { vec![f64::NAN; m * n] } else { old.clone() };
                gemm(a, b, beta, &mut c);
                for i in 0..m {
                    for j in 0..n {
                        let exact = (0..k).map(|p| a.at(i, p) * b.at(p, j)).sum::<f64>() + beta * old[i * n + j];
                        let got = c[i * n + j];
                        assert!((got - exact).abs() < 1e-13, "{m}x{k}x{n} ta {ta} tb {tb}: {got} vs {exact}");
                    }
                }
            }
        }
    }

    /// The canonical order of a product that matrixmultiply computes (see
    /// `simd`): per element, fused chains over blocks of `MM_KC` inner indices
    /// from 0, each added to C in block order; the first block adds β·C.
    fn blocked_fma_model(a: View<'_, f32>, b: View<'_, f32>, beta: f32, old: &[f32]) -> Vec<f32> {
        const MM_KC: usize = 256;
        let (m, k, n) = (a.rows, a.cols, b.cols);
        let mut c = vec![0.0f32; m * n];
        for i in 0..m {
            for j in 0..n {
                let mut value = None;
                for start in (0..k).step_by(MM_KC) {
                    let s = (start..(start + MM_KC).min(k)).fold(0.0f32, |s, p| a.at(i, p).mul_add(b.at(p, j), s));
                    value = Some(match value {
                        None if beta == 0.0 => s,
                        None => beta * old[i * n + j] + s,
                        Some(c) => c + s,
                    });
                }
                c[i * n + j] = value.unwrap_or(if beta == 0.0 { 0.0 } else { beta * old[i * n + j] });
            }
        }
        c
    }

    #[test]
    fn f32_products_matrixmultiply_computes_follow_the_blocked_fma_order_bit_for_bit() {
        // The shapes that reach matrixmultiply in training: the velocity robots'
        // output layer forward (rows × 64 · 64 × act) and its weight gradient
        // (64 × rows · rows × act, rows past one 256 block), with a few others.
        // Whichever of its kernels this CPU runs (AVX-512 16 × 16, AVX2 + FMA 8 × 8,
        // NEON) must give these bits; `valgrind` hides AVX-512 to check the second here.
        let mut seed = 11u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 40) as f32 / (1u64 << 24) as f32) - 0.5
        };
        for (m, k, n, ta) in
            [(2000, 64, 6, false), (4000, 64, 8, false), (64, 4000, 6, true), (64, 1000, 8, true), (37, 300, 13, false), (9, 513, 24, true)]
        {
            for beta in [0.0f32, 1.0] {
                let a_data: Vec<f32> = (0..m * k).map(|_| next()).collect();
                let b_data: Vec<f32> = (0..k * n).map(|_| next()).collect();
                let a = if ta { View::new(&a_data, k, m).t() } else { View::new(&a_data, m, k) };
                let b = View::new(&b_data, k, n);
                let old: Vec<f32> = (0..m * n).map(|_| next()).collect();
                let mut c = if beta == 0.0 { vec![f32::NAN; m * n] } else { old.clone() };
                gemm(a, b, beta, &mut c);
                let model = blocked_fma_model(a, b, beta, &old);
                let differ = c.iter().zip(&model).filter(|(x, y)| x.to_bits() != y.to_bits()).count();
                assert_eq!(differ, 0, "{m}x{k}x{n} (Aᵀ {ta}, β {beta}): {differ} of {} elements differ", m * n);
            }
        }
    }

    #[test]
    fn the_baselines_f64_gram_products_follow_the_blocked_fma_order_bit_for_bit() {
        // advantage::baseline_values forms XᵀX with nalgebra, which hands it to
        // matrixmultiply's dgemm (α = 1, β = 0): 2D navigation's 8 features,
        // HalfCheetah's 44 and Ant's 226, over episodes × horizon rows.
        let mut seed = 13u64;
        let mut next = move || {
            seed = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64) - 0.5
        };
        for (rows, features) in [(2000, 8), (4000, 44), (600, 226)] {
            let x = nalgebra::DMatrix::from_fn(rows, features, |_, _| next());
            let gram = x.transpose() * &x;
            for i in 0..features {
                for j in 0..features {
                    let mut value: Option<f64> = None;
                    for start in (0..rows).step_by(256) {
                        let s = (start..(start + 256).min(rows)).fold(0.0f64, |s, p| x[(p, i)].mul_add(x[(p, j)], s));
                        value = Some(value.map_or(s, |c| c + s));
                    }
                    assert_eq!(gram[(i, j)].to_bits(), value.unwrap().to_bits(), "{rows}x{features} at ({i}, {j})");
                }
            }
        }
    }

    #[test]
    fn gemm_with_zero_beta_ignores_the_old_output() {
        let a = Mat::from_vec(1, 2, vec![1.0f32, 2.0]);
        let b = Mat::from_vec(2, 1, vec![3.0f32, 4.0]);
        let mut c = vec![f32::NAN];
        gemm(a.view(), b.view(), 0.0, &mut c);
        assert_eq!(c, vec![11.0]);
    }

    #[test]
    fn fast_tanh_is_within_four_tenths_of_a_micro_of_tanh_and_saturates() {
        // Every 1e-4 on [−10, 10], against the f64 library tanh of the same f32 input.
        let worst = (-100_000..=100_000)
            .map(|i| i as f32 * 1e-4)
            .map(|x| (f64::from(fast_tanh(x)) - f64::from(x).tanh()).abs())
            .fold(0.0f64, f64::max);
        assert!(worst < 4e-7, "max |fast_tanh − tanh| = {worst:e}"); // measured 3.6e-7, near the clamp
        assert_eq!(fast_tanh(0.0), 0.0);
        assert_eq!(fast_tanh(-2.5), -fast_tanh(2.5));
        assert!((f64::from(fast_tanh(1e30)) - 1.0).abs() < 1e-7 && (f64::from(fast_tanh(-1e30)) + 1.0).abs() < 1e-7);
    }

    #[test]
    fn dot_accumulates_in_double_precision() {
        // 1 + 2⁻³⁰: an f32 sum rounds it to 1, the f64 accumulator keeps it.
        let tiny = (-30.0f32).exp2();
        assert_eq!(dot(&[1.0f32, 1.0], &[1.0, tiny]), 1.0 + f64::from(tiny));
    }
}
