// Replays every input kept in fuzz/corpus through the in-memory PLY reader: each must either read or
// throw a meshzipper::Error (anything else, or a crash, is a regression of a fuzzer finding).
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include "io/file_util.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <string>

namespace meshzipper {
namespace {

TEST(PlyCorpus, EveryKeptInputReadsOrFailsCleanly) {
    const std::filesystem::path dir = std::filesystem::path(MESHZIPPER_SOURCE_DIR) / "fuzz" / "corpus";
    ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
    std::size_t files = 0, seeds = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir)) {
        if (!entry.is_regular_file() || entry.path().filename() == "README.md") continue;
        const std::string data = io::read_file(entry.path().string());
        ++files;
        const std::string file = entry.path().filename().string();
        // Seeds are valid files (NaN ones once dropped), reject_* inputs must fail; others may do either.
        if (file.rfind("seed_", 0) == 0) {
            ++seeds;
            ReadOptions drop;
            drop.non_finite = NonFinitePolicy::Drop;
            EXPECT_NO_THROW(validate_layout(read_ply_buffer(data.data(), data.size(), file, drop).mesh)) << file;
        }
        if (file.rfind("reject_", 0) == 0) {
            EXPECT_THROW(read_ply_buffer(data.data(), data.size(), file), InvalidInput) << file;
        }
        for (NonFinitePolicy policy : {NonFinitePolicy::Error, NonFinitePolicy::Drop}) {
            ReadOptions o;
            o.non_finite = policy;
            try {
                const Scan s = read_ply_buffer(data.data(), data.size(), file, o);
                validate_layout(s.mesh);
            } catch (const Error&) {
                // a clean rejection
            }
        }
    }
    EXPECT_GE(files, 5u);
    EXPECT_GE(seeds, 5u);
}

}  // namespace
}  // namespace meshzipper
