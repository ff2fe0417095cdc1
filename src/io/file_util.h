// Whole-file reading and all-or-nothing writing, shared by every reader and writer.
#pragma once

#include <fstream>
#include <string>

namespace meshzipper::io {

/// The whole file as bytes; throws IoError naming the path when it cannot be read.
std::string read_file(const std::string& path);

/// The lower-case extension with its dot (".ply"), or "".
std::string lower_extension(const std::string& path);

/// Writes to a temporary file beside `path`; commit() flushes, checks the stream and renames it over
/// `path`. If commit() is never reached (an exception), the destructor removes the temporary, so a
/// failed write never leaves a half file under the real name.
class AtomicFile {
public:
    explicit AtomicFile(std::string path);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    std::ofstream& stream() { return out_; }
    void commit();

private:
    std::string path_;
    std::string temp_path_;
    std::ofstream out_;
    bool committed_ = false;
};

}  // namespace meshzipper::io
