// The exit codes of the meshzipper command line. Each kind of failure has its own code, so that
// scripts and the robustness bench can tell a bad command line from a bad file, a failed read or
// write, and a bug (in the spirit of CGAL's robustness tags).
#pragma once

namespace meshzipper::cli {

enum ExitCode : int {
    Ok = 0,
    BadArguments = 2,   ///< the command line could not be parsed or is inconsistent
    BadInput = 3,       ///< InvalidInput: a malformed file or an invalid parameter value
    IoFailure = 4,      ///< IoError: a file could not be opened, read or written
    InternalError = 5,  ///< InternalError or any other exception: a bug in meshzipper
};

/// The text for the --help footer; kept beside the enum so the two cannot drift apart.
inline constexpr const char* kExitCodeHelp =
    "Exit codes: 0 ok, 2 bad arguments, 3 invalid input (malformed file or parameter), "
    "4 I/O failure (cannot open, read or write), 5 internal error.";

}  // namespace meshzipper::cli
