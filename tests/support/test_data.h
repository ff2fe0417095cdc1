// Where tests find the real scans and where they may write.
#pragma once

#include <string>

namespace meshzipper::test {

/// MESHZIPPER_DATA_DIR/relative. Throws std::runtime_error (a test failure, never a skip) when the
/// file does not exist, so that a checkout without ../shared/data cannot pass silently.
std::string data_path(const std::string& relative);

/// The ten Stanford bunny scans, in bun.conf order, as paths.
std::string bunny_conf();
std::string bunny_scan(const std::string& name);  ///< e.g. "bun045.ply"
std::string bunny_reference();                     ///< bunny/reconstruction/bun_zipper.ply

/// A fresh path in the test build's temporary folder (the folder is created; the file is not).
std::string temp_path(const std::string& name);

}  // namespace meshzipper::test
