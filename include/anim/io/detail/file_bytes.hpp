// SPDX-License-Identifier: MIT
#pragma once
// Reads a whole file into memory for the readers that parse from a buffer (.ani, BVH, glTF);
// the error starts with the path, as every reader's errors do (docs/io.md).

#include <anim/core/status.hpp>

#include <fstream>
#include <string>

namespace anim::io::detail {

/// The file's bytes, read with one sized read.
inline result<std::string> read_file_bytes(const std::string& path) {
    std::ifstream file(path, std::ios::binary | std::ios::ate);
    if (!file) return status{errc::invalid_argument, path + ": cannot open the file"};
    const std::streamoff size = file.tellg();
    if (size < 0) return status{errc::invalid_argument, path + ": cannot read the file's size"};
    std::string bytes(static_cast<std::size_t>(size), '\0');
    file.seekg(0);
    if (!file.read(bytes.data(), static_cast<std::streamsize>(size)))
        return status{errc::invalid_argument, path + ": reading the file failed"};
    return bytes;
}

}  // namespace anim::io::detail
