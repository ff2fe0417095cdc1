// The median of a list of lengths, as the validation report and the zipper's spacing both take it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <vector>

namespace meshzipper {

/// The median of `values` (reordered in place; 0 when empty). For an even count, the mean of the two
/// middle values.
inline double median_of(std::vector<double>& values) {
    if (values.empty()) return 0;
    const auto mid = values.begin() + static_cast<std::ptrdiff_t>(values.size() / 2);
    std::nth_element(values.begin(), mid, values.end());
    if (values.size() % 2 == 1) return *mid;
    const double upper = *mid;
    const double lower = *std::max_element(values.begin(), mid);
    return 0.5 * (lower + upper);
}

/// median_of the square roots of `squares` (reordered in place), with a square root for the one or
/// two values picked rather than for every one: sqrt is monotone and correctly rounded, so the order
/// statistics of the roots are the roots of the order statistics.
inline double median_of_roots(std::vector<double>& squares) {
    if (squares.empty()) return 0;
    const auto mid = squares.begin() + static_cast<std::ptrdiff_t>(squares.size() / 2);
    std::nth_element(squares.begin(), mid, squares.end());
    if (squares.size() % 2 == 1) return std::sqrt(*mid);
    const double upper = std::sqrt(*mid);
    const double lower = std::sqrt(*std::max_element(squares.begin(), mid));
    return 0.5 * (lower + upper);
}

}  // namespace meshzipper
