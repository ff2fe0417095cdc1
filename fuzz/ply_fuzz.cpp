// libFuzzer target: any byte string through the in-memory PLY reader. A meshzipper::Error is a
// clean rejection; anything else (another exception, a sanitizer report, a crash) is a finding.
#include <meshzipper/errors.h>
#include <meshzipper/io.h>

#include <cstddef>
#include <cstdint>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
    // The first byte picks the options, so both NaN policies and both edge limits get exercised.
    meshzipper::ReadOptions options;
    if (size > 0) {
        options.non_finite = (data[0] & 1) ? meshzipper::NonFinitePolicy::Drop : meshzipper::NonFinitePolicy::Error;
        if (data[0] & 2) options.range_grid.max_edge_factor = 0;
    }
    try {
        const meshzipper::Scan scan =
            meshzipper::read_ply_buffer(reinterpret_cast<const char*>(data), size, "fuzz.ply", options);
        meshzipper::validate_layout(scan.mesh);  // what was read must be a consistent mesh
    } catch (const meshzipper::Error&) {
    }
    return 0;
}
