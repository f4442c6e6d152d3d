// Whole-file writes that never leave a half-written file: data goes to a temporary name in the same
// directory, which is then renamed over the target (rename is atomic on POSIX file systems).
#pragma once
#include <stdexcept>
#include <string>

namespace rivulet {

/// A file or directory that cannot be written. The message names the path and the system's reason.
class IoError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// Writes `data` to `path` through a temporary file in the same directory. Throws IoError.
void write_file_atomic(const std::string& path, const std::string& data);

}  // namespace rivulet
