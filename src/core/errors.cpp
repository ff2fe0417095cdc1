#include <meshzipper/errors.h>

#include <string>

namespace meshzipper {

void throw_internal_error(const char* file, int line, const std::string& what) {
    throw InternalError(std::string(file) + ":" + std::to_string(line) + ": internal error: " + what);
}

}  // namespace meshzipper
