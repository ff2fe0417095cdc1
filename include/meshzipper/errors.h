// The small exception family of meshzipper. The command line maps each to its own exit code
// (app/exit_codes.h), so scripts and the robustness bench can tell them apart.
#pragma once

#include <stdexcept>
#include <string>

namespace meshzipper {

/// Base class of everything meshzipper throws on purpose.
class Error : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// The input is wrong: a malformed file, an inconsistent mesh, a parameter out of range.
/// Messages name the file and the line or byte offset where it applies.
class InvalidInput : public Error {
public:
    using Error::Error;
};

/// A file could not be opened, read or written.
class IoError : public Error {
public:
    using Error::Error;
};

/// A bug: an invariant of meshzipper itself does not hold. Carries file:line.
class InternalError : public Error {
public:
    using Error::Error;
};

[[noreturn]] void throw_internal_error(const char* file, int line, const std::string& what);

}  // namespace meshzipper

/// Checks an internal invariant in every build; throws InternalError with file:line when it fails.
#define MZ_CHECK(cond, msg)                                                       \
    do {                                                                          \
        if (!(cond)) ::meshzipper::throw_internal_error(__FILE__, __LINE__, msg); \
    } while (0)
