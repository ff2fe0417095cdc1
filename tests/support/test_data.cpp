#include "support/test_data.h"

#include <filesystem>
#include <stdexcept>

namespace meshzipper::test {

std::string data_path(const std::string& relative) {
    const std::filesystem::path p = std::filesystem::path(MESHZIPPER_DATA_DIR) / relative;
    if (!std::filesystem::exists(p))
        throw std::runtime_error("test data missing: " + p.string() +
                                 " (the real scans must be in ../shared/data beside the source tree)");
    return p.string();
}

std::string bunny_conf() { return data_path("bunny/data/bun.conf"); }
std::string bunny_scan(const std::string& name) { return data_path("bunny/data/" + name); }
std::string bunny_reference() { return data_path("bunny/reconstruction/bun_zipper.ply"); }

std::string temp_path(const std::string& name) {
    const std::filesystem::path dir(MESHZIPPER_TEST_TMP);
    std::filesystem::create_directories(dir);
    return (dir / name).string();
}

}  // namespace meshzipper::test
