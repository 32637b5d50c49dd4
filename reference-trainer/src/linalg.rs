//! Dense row-major matrices and the one GEMM everything goes through.
//!
//! matrixmultiply takes arbitrary strides, so transposed operands cost nothing:
//! a `View` is a matrix or its transpose over borrowed data.

/// An owned row-major matrix.
#[derive(Clone, Debug, PartialEq)]
pub struct Mat {
    pub rows: usize,
    pub cols: usize,
    pub data: Vec<f64>,
}

impl Mat {
    pub fn zeros(rows: usize, cols: usize) -> Self {
        Mat { rows, cols, data: vec![0.0; rows * cols] }
    }

    pub fn from_vec(rows: usize, cols: usize, data: Vec<f64>) -> Self {
        assert_eq!(data.len(), rows * cols, "matrix data length");
        Mat { rows, cols, data }
    }

    pub fn row(&self, i: usize) -> &[f64] {
        &self.data[i * self.cols..(i + 1) * self.cols]
    }

    pub fn row_mut(&mut self, i: usize) -> &mut [f64] {
        &mut self.data[i * self.cols..(i + 1) * self.cols]
    }

    pub fn view(&self) -> View<'_> {
        View::new(&self.data, self.rows, self.cols)
    }
}

/// A borrowed matrix with strides; `t()` swaps them.
#[derive(Clone, Copy, Debug)]
pub struct View<'a> {
    data: &'a [f64],
    rows: usize,
    cols: usize,
    row_stride: isize,
    col_stride: isize,
}

impl<'a> View<'a> {
    /// A row-major `rows × cols` matrix over `data`.
    pub fn new(data: &'a [f64], rows: usize, cols: usize) -> Self {
        assert!(data.len() >= rows * cols, "view past the end of its data");
        View { data, rows, cols, row_stride: cols as isize, col_stride: 1 }
    }

    pub fn t(self) -> Self {
        View { rows: self.cols, cols: self.rows, row_stride: self.col_stride, col_stride: self.row_stride, ..self }
    }

    pub fn rows(&self) -> usize {
        self.rows
    }

    pub fn cols(&self) -> usize {
        self.cols
    }
}

/// C ← α·A·B + β·C, with C row-major `A.rows × B.cols`.
pub fn gemm(alpha: f64, a: View<'_>, b: View<'_>, beta: f64, c: &mut [f64]) {
    assert_eq!(a.cols, b.rows, "inner dimensions");
    let (m, k, n) = (a.rows, a.cols, b.cols);
    assert!(c.len() >= m * n, "output too small");
    if m == 0 || n == 0 {
        return;
    }
    // SAFETY: the asserts above and in `View::new` keep every index that the
    // strides address inside the three slices; `c` is borrowed mutably alone.
    unsafe {
        matrixmultiply::dgemm(
            m,
            k,
            n,
            alpha,
            a.data.as_ptr(),
            a.row_stride,
            a.col_stride,
            b.data.as_ptr(),
            b.row_stride,
            b.col_stride,
            beta,
            c.as_mut_ptr(),
            n as isize,
            1,
        );
    }
}

/// A·B as a new matrix.
pub fn matmul(a: View<'_>, b: View<'_>) -> Mat {
    let mut c = Mat::zeros(a.rows, b.cols);
    gemm(1.0, a, b, 0.0, &mut c.data);
    c
}

pub fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// y ← y + α·x.
pub fn axpy(alpha: f64, x: &[f64], y: &mut [f64]) {
    for (y, x) in y.iter_mut().zip(x) {
        *y += alpha * x;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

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
        gemm(2.0, a.view(), b.view().t(), 1.0, &mut d.data);
        assert_eq!(d.row(2)[1], 1.0 + 2.0 * (5.0 * 2.0 + 6.0 * 0.0));
    }
}
