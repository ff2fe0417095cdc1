// Line and token scanning shared by the text readers (OBJ, OFF, ASCII STL, .conf, .aln, .xf).
// Internal. Every reader reports errors as "<file>:<line>: ...", so the line number travels with
// the cursor rather than being recomputed.
#pragma once

#include <meshzipper/errors.h>

#include <fast_float/fast_float.h>

#include <charconv>
#include <cmath>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <system_error>

namespace meshzipper::io {

/// Walks a buffer line by line. LF and CRLF line ends are both accepted (the CR is stripped), so
/// files written on Windows read the same.
class LineCursor {
public:
    explicit LineCursor(std::string_view data) : data_(data) {}

    /// The next line without its line end; false at the end of the data.
    bool next(std::string_view& line) {
        if (pos_ >= data_.size()) return false;
        const std::size_t end = data_.find('\n', pos_);
        const std::size_t stop = end == std::string_view::npos ? data_.size() : end;
        line = data_.substr(pos_, stop - pos_);
        if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
        pos_ = end == std::string_view::npos ? data_.size() : end + 1;
        ++line_;
        return true;
    }
    /// 1-based number of the line last returned by next().
    std::size_t line() const { return line_; }
    /// Bytes not yet consumed (used to bound counts given in headers).
    std::size_t remaining() const { return data_.size() - pos_; }

private:
    std::string_view data_;
    std::size_t pos_ = 0;
    std::size_t line_ = 0;
};

inline bool is_space(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\f' || c == '\v'; }

inline std::string_view trim(std::string_view s) {
    while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
    while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
    return s;
}

/// Splits off the next whitespace-separated token of `rest`; false when none is left.
inline bool next_token(std::string_view& rest, std::string_view& token) {
    std::size_t i = 0;
    while (i < rest.size() && is_space(rest[i])) ++i;
    if (i == rest.size()) {
        rest = {};
        return false;
    }
    std::size_t j = i;
    while (j < rest.size() && !is_space(rest[j])) ++j;
    token = rest.substr(i, j - i);
    rest.remove_prefix(j);
    return true;
}

/// The whole token as a double (NaN and Inf are accepted here, the non-finite policy decides about
/// them later); nullopt when any character is left over, so "1.5x" is not silently read as 1.5.
inline std::optional<double> parse_double(std::string_view token) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);  // fast_float rejects '+'
    if (token.empty()) return std::nullopt;
    double value = 0;
    const auto result = fast_float::from_chars(token.data(), token.data() + token.size(), value);
    if (result.ec != std::errc() || result.ptr != token.data() + token.size()) return std::nullopt;
    return value;
}

/// The whole token as a signed 64-bit integer, or nullopt.
inline std::optional<std::int64_t> parse_int(std::string_view token) {
    if (!token.empty() && token.front() == '+') token.remove_prefix(1);
    if (token.empty()) return std::nullopt;
    std::int64_t value = 0;
    const auto result = std::from_chars(token.data(), token.data() + token.size(), value);
    if (result.ec != std::errc() || result.ptr != token.data() + token.size()) return std::nullopt;
    return value;
}

/// "<path>:<line>", the prefix of every message about a text file.
inline std::string at_line(const std::string& path, std::size_t line) {
    return path + ":" + std::to_string(line);
}

/// The shortest decimal form that reads back to exactly `v` (so text round trips are bit-exact).
inline void append_double(std::string& out, double v) {
    char buf[32];
    const auto result = std::to_chars(buf, buf + sizeof buf, v);
    out.append(buf, result.ptr);
}

/// True when v is exactly a float32 value: text readers report Float32 positions then, so data that
/// came from a float file goes back out as float.
inline bool is_float_exact(double v) { return !std::isfinite(v) || double(float(v)) == v; }

}  // namespace meshzipper::io
