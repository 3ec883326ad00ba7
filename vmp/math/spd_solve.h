// SPDX-License-Identifier: MIT
// The small dense solve of the Gauss-Newton fits (the normal equations of a few dozen parameters).
#pragma once
#include <cstddef>
#include <vector>

namespace vmp {

// Solves A x = b for a symmetric positive definite A [n, n] (row-major) by Cholesky: A is overwritten by its
// factor, b by x. False (A and b then undefined) if A is not positive definite.
bool solve_spd(std::vector<double>& A, std::vector<double>& b, size_t n);

}  // namespace vmp
