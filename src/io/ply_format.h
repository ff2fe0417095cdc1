// What the PLY reader and writer share: type names, and loading / storing one binary scalar in
// either byte order. Internal.
#pragma once

#include <meshzipper/mesh.h>

#include <bit>
#include <cstdint>
#include <cstring>
#include <optional>
#include <string_view>

namespace meshzipper::io::ply {

/// The scalar type a PLY header names, with the sized aliases (int8 ... float64), or nullopt.
inline std::optional<ScalarType> parse_scalar_type(std::string_view s) {
    struct Name {
        std::string_view name;
        ScalarType type;
    };
    static constexpr Name kNames[] = {
        {"char", ScalarType::Int8},      {"int8", ScalarType::Int8},       {"uchar", ScalarType::UInt8},
        {"uint8", ScalarType::UInt8},    {"short", ScalarType::Int16},     {"int16", ScalarType::Int16},
        {"ushort", ScalarType::UInt16},  {"uint16", ScalarType::UInt16},   {"int", ScalarType::Int32},
        {"int32", ScalarType::Int32},    {"uint", ScalarType::UInt32},     {"uint32", ScalarType::UInt32},
        {"float", ScalarType::Float32},  {"float32", ScalarType::Float32}, {"double", ScalarType::Float64},
        {"float64", ScalarType::Float64},
    };
    for (const Name& n : kNames)
        if (n.name == s) return n.type;
    return std::nullopt;
}

template <typename T>
T byte_swapped(T v) {
    if constexpr (sizeof(T) == 1) {
        return v;
    } else {
        using U = std::conditional_t<sizeof(T) == 2, std::uint16_t,
                                     std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>;
        U u;
        std::memcpy(&u, &v, sizeof u);
        if constexpr (sizeof(T) == 2)
            u = __builtin_bswap16(u);
        else if constexpr (sizeof(T) == 4)
            u = __builtin_bswap32(u);
        else
            u = __builtin_bswap64(u);
        std::memcpy(&v, &u, sizeof u);
        return v;
    }
}

/// Reads a T stored at p (unaligned) in the file's byte order; Swap when it differs from the host's.
template <typename T, bool Swap>
inline T load(const char* p) {
    T v;
    std::memcpy(&v, p, sizeof v);
    if constexpr (Swap) v = byte_swapped(v);
    return v;
}

template <typename T, bool Swap>
inline void store(char* p, T v) {
    if constexpr (Swap) v = byte_swapped(v);
    std::memcpy(p, &v, sizeof v);
}

/// Calls f with a value-initialised object of the C++ type that holds a ScalarType (int8_t ... double),
/// so that per-type loops are instantiated once per type and the switch stays outside them.
template <typename F>
decltype(auto) visit_type(ScalarType t, F&& f) {
    switch (t) {
        case ScalarType::Int8: return f(std::int8_t{});
        case ScalarType::UInt8: return f(std::uint8_t{});
        case ScalarType::Int16: return f(std::int16_t{});
        case ScalarType::UInt16: return f(std::uint16_t{});
        case ScalarType::Int32: return f(std::int32_t{});
        case ScalarType::UInt32: return f(std::uint32_t{});
        case ScalarType::Float32: return f(float{});
        case ScalarType::Float64: break;
    }
    return f(double{});
}

inline constexpr bool kHostIsBigEndian = std::endian::native == std::endian::big;

}  // namespace meshzipper::io::ply
