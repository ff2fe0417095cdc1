// The median of a list of lengths, as the validation report and the zipper's spacing both take it.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <optional>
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

namespace detail {

/// The median of the roots from the one or two middle squares (lower == upper for an odd count).
inline double median_from_middle(std::size_t n, double lower, double upper) {
    return n % 2 == 1 ? std::sqrt(upper) : 0.5 * (std::sqrt(lower) + std::sqrt(upper));
}

/// median_of_roots of square_of(0 .. n - 1) from the values between two quantiles of a sample of
/// them (a few % of the values, in one pass, without storing the others), or nothing when the
/// median falls outside that band (or n is small).
template <class SquareOf>
std::optional<double> median_of_roots_in_band(std::size_t n, SquareOf&& square_of) {
    constexpr std::size_t kSample = 1024, kBand = 64;  // the band: +-4 standard errors of the rank
    if (n < 16 * kSample) return std::nullopt;
    const std::size_t k = n / 2;  // the upper middle; for an even count the lower one is k - 1
    double sample[kSample];
    for (std::size_t i = 0; i < kSample; ++i) sample[i] = square_of(i * (n / kSample));
    std::sort(sample, sample + kSample);
    const double lo = sample[kSample / 2 - kBand], hi = sample[kSample / 2 + kBand];
    std::vector<double> band;
    band.reserve(n / 8);
    std::size_t below = 0;
    double max_below = -std::numeric_limits<double>::infinity();
    for (std::size_t i = 0; i < n; ++i) {
        const double x = square_of(i);
        if (x < lo) {
            ++below;
            max_below = std::max(max_below, x);
        } else if (x <= hi) {
            band.push_back(x);
        }
    }
    // The k-th smallest (and the one before, for an even count) lie in the band, or are the largest
    // value below it: their ranks in the band are theirs among all values less `below`.
    if (below > k || k >= below + band.size()) return std::nullopt;
    const auto mid = band.begin() + static_cast<std::ptrdiff_t>(k - below);
    std::nth_element(band.begin(), mid, band.end());
    const double upper = *mid;
    const double lower = n % 2 == 1 ? upper : (k > below ? *std::max_element(band.begin(), mid) : max_below);
    return median_from_middle(n, lower, upper);
}

}  // namespace detail

/// median_of the square roots of `squares` (reordered in place; the values must not be NaN), with a
/// square root for the one or two values picked rather than for every one: sqrt is monotone and
/// correctly rounded, so the order statistics of the roots are the roots of the order statistics.
/// The spacing of every scan and the check of every mesh take this median of ~10^5 edges: the
/// selection runs on a band of the values around the median when it holds the median
/// (detail::median_of_roots_in_band), else on all of them.
inline double median_of_roots(std::vector<double>& squares) {
    const std::size_t n = squares.size();
    if (n == 0) return 0;
    if (const auto m = detail::median_of_roots_in_band(n, [&](std::size_t i) { return squares[i]; }))
        return *m;
    const auto mid = squares.begin() + static_cast<std::ptrdiff_t>(n / 2);
    std::nth_element(squares.begin(), mid, squares.end());
    const double upper = *mid;
    const double lower = n % 2 == 1 ? upper : *std::max_element(squares.begin(), mid);
    return detail::median_from_middle(n, lower, upper);
}

/// median_of_roots of square_of(0 .. n - 1), a value that is cheap to compute again: the list of
/// them is only made when the median falls outside the band (10^5 values are ~1 MB of fresh memory,
/// a page fault every 512 of them).
template <class SquareOf>
double median_of_roots(std::size_t n, SquareOf&& square_of) {
    if (n == 0) return 0;
    if (const auto m = detail::median_of_roots_in_band(n, square_of)) return *m;
    std::vector<double> squares(n);
    for (std::size_t i = 0; i < n; ++i) squares[i] = square_of(i);
    return median_of_roots(squares);
}

}  // namespace meshzipper
