#include "io/file_util.h"

#include <meshzipper/errors.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <random>

namespace meshzipper::io {

std::string read_file(const std::string& path) {
    std::error_code ec;
    if (std::filesystem::is_directory(path, ec)) throw IoError(path + ": is a directory, not a file");
    std::ifstream in(path, std::ios::binary);
    if (!in) throw IoError(path + ": cannot open for reading: " + std::strerror(errno));
    in.seekg(0, std::ios::end);
    const std::streamoff size = in.tellg();
    if (size < 0) throw IoError(path + ": cannot determine the file size");
    std::string data(static_cast<std::size_t>(size), '\0');
    in.seekg(0, std::ios::beg);
    if (size > 0 && !in.read(data.data(), size)) throw IoError(path + ": read failed");
    return data;
}

std::string lower_extension(const std::string& path) {
    std::string ext = std::filesystem::path(path).extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
    return ext;
}

AtomicFile::AtomicFile(std::string path) : path_(std::move(path)) {
    std::random_device rd;
    temp_path_ = path_ + ".tmp" + std::to_string(rd() % 1000000);
    out_.open(temp_path_, std::ios::binary | std::ios::trunc);
    if (!out_) throw IoError(path_ + ": cannot open for writing: " + std::strerror(errno));
    out_.exceptions(std::ios::badbit);
}

AtomicFile::~AtomicFile() {
    if (!committed_) {
        out_.close();
        std::remove(temp_path_.c_str());
    }
}

void AtomicFile::commit() {
    out_.flush();
    if (!out_) throw IoError(path_ + ": write failed");
    out_.close();
    if (out_.fail()) throw IoError(path_ + ": write failed on close");
    std::error_code ec;
    std::filesystem::rename(temp_path_, path_, ec);
    if (ec) throw IoError(path_ + ": cannot rename the finished file into place: " + ec.message());
    committed_ = true;
}

}  // namespace meshzipper::io
