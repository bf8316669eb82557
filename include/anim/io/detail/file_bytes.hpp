// SPDX-License-Identifier: MIT
#pragma once
// Reads a whole file into memory for the readers that parse from a buffer (.ani, BVH, glTF),
// and writes a buffer out (save_ani); errors start with the path, as every reader's errors do
// (docs/io.md). Through <cstdio>, not <fstream>: the stream headers are about 3,100 lines that
// every unit including anim would parse for these two calls (docs/benchmarks.md, "Compile
// time (2026-12-20, second pass)").

#include <anim/core/config.hpp>
#include <anim/core/status.hpp>

#include <cstdio>
#include <string>

namespace anim::io::detail {

/// The file opened in binary `mode` ("rb" or "wb"), or null.
inline std::FILE* open_file(const std::string& path, const char* mode) noexcept {
#ifdef _MSC_VER
    std::FILE* file = nullptr;  // MSVC deprecates fopen (warning C4996)
    return fopen_s(&file, path.c_str(), mode) == 0 ? file : nullptr;
#else
    return std::fopen(path.c_str(), mode);
#endif
}

/// Closes the file when the function using it returns.
struct file_closer {
    std::FILE* file;
    explicit file_closer(std::FILE* f) noexcept : file(f) {}
    file_closer(const file_closer&) = delete;
    file_closer& operator=(const file_closer&) = delete;
    ~file_closer() {
        if (file) std::fclose(file);
    }
};

/// The file's bytes, read with one sized read.
ANIM_COMPILED_INLINE result<std::string> read_file_bytes(const std::string& path);

/// Writes `size` bytes to `path`, replacing the file.
ANIM_COMPILED_INLINE status write_file_bytes(const std::string& path, const void* data, std::size_t size);

}  // namespace anim::io::detail

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

ANIM_COMPILED_INLINE result<std::string> read_file_bytes(const std::string& path) {
    const file_closer file{open_file(path, "rb")};
    if (!file.file) return status{errc::invalid_argument, path + ": cannot open the file"};
    const long size = std::fseek(file.file, 0, SEEK_END) == 0 ? std::ftell(file.file) : -1L;
    if (size < 0 || std::fseek(file.file, 0, SEEK_SET) != 0)
        return status{errc::invalid_argument, path + ": cannot read the file's size"};
    std::string bytes(static_cast<std::size_t>(size), '\0');
    if (std::fread(bytes.data(), 1, bytes.size(), file.file) != bytes.size())
        return status{errc::invalid_argument, path + ": reading the file failed"};
    return bytes;
}

ANIM_COMPILED_INLINE status write_file_bytes(const std::string& path, const void* data, std::size_t size) {
    std::FILE* file = open_file(path, "wb");
    if (!file) return {errc::invalid_argument, path + ": cannot open the file for writing"};
    const bool written = std::fwrite(data, 1, size, file) == size;
    // A failed close can lose buffered bytes: it fails the write too.
    if (std::fclose(file) != 0 || !written) return {errc::invalid_argument, path + ": writing the file failed"};
    return {};
}

}  // namespace anim::io::detail
#endif
