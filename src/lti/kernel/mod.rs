//! Small dense kernels of the per-sample paths (controller step, NN updates): allocation-free,
//! over column-major slices (`DMatrix::as_slice` layout, entry `(i, j)` of an `n`-row matrix
//! at `j n + i`), each with a fixed summation order that the callers' results depend on bit
//! for bit (floating-point addition is not associative, so none of these loops may be
//! reordered).
//!
//! - [`gemv`]: `y += Σ alpha_t A_t x_t` in nalgebra's `gemv` order, and the product `A B`
//!   column by column through `gemv`.
//! - [`dot`]: `aᵀ b` in nalgebra's `dot` order.
//! - [`symmetric`]: `L w - q` for a symmetric `L` stored as its lower triangle.
//! - [`cholesky`]: left-looking Cholesky factorization of a column range in place, the
//!   solve with the factor, a batched factor-and-solve, and the column slices of equal work
//!   that spread one factorization over several samples. A pivot that is not positive is a
//!   [`NonPositivePivot`](cholesky::NonPositivePivot) error.
//!
//! Names follow faer: `_in_place` for a kernel that overwrites its argument.

pub(crate) mod cholesky;
pub(crate) mod dot;
pub(crate) mod gemv;
pub(crate) mod symmetric;

pub(crate) use cholesky::{
    cholesky_column_slices, cholesky_in_place, cholesky_solve_batch_in_place, solve_in_place,
};
pub(crate) use dot::{dot, nonzero_rows};
pub(crate) use gemv::{gemm_by_columns, gemv_acc};
pub(crate) use symmetric::symmetric_lower_mul_sub;
