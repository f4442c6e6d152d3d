#include "io/atomic_file.h"

#include <cerrno>
#include <cstdio>
#include <cstring>

namespace rivulet {

void write_file_atomic(const std::string& path, const std::string& data) {
    const std::string temp = path + ".part";
    std::FILE* f = std::fopen(temp.c_str(), "wb");
    if (!f) throw IoError("cannot write " + path + ": " + std::strerror(errno));
    const bool written = std::fwrite(data.data(), 1, data.size(), f) == data.size();
    const int write_errno = errno;
    const bool closed = std::fclose(f) == 0;
    if (!written || !closed) {
        std::remove(temp.c_str());
        throw IoError("cannot write " + path + ": " + std::strerror(written ? errno : write_errno));
    }
    if (std::rename(temp.c_str(), path.c_str()) != 0) {
        const int rename_errno = errno;
        std::remove(temp.c_str());
        throw IoError("cannot write " + path + ": " + std::strerror(rename_errno));
    }
}

}  // namespace rivulet
