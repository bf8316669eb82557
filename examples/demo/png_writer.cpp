// The one translation unit that compiles stb_image_write's implementation (Debian libstb-dev).
#include "canvas.hpp"

#if defined(__GNUC__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmissing-field-initializers"
#pragma GCC diagnostic ignored "-Wsign-compare"
#pragma GCC diagnostic ignored "-Wunused-parameter"
#pragma GCC diagnostic ignored "-Wconversion"
#pragma GCC diagnostic ignored "-Wshadow"
#endif
#define STB_IMAGE_WRITE_IMPLEMENTATION
#include <stb/stb_image_write.h>
#if defined(__GNUC__)
#pragma GCC diagnostic pop
#endif

namespace demo {

bool write_png(const std::string& path, const canvas& c) {
    static_assert(sizeof(rgb) == 3, "pixels are written as packed RGB");
    return stbi_write_png(path.c_str(), c.width(), c.height(), 3, c.pixels().data(), c.width() * 3) != 0;
}

}  // namespace demo
