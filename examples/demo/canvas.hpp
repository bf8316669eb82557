#pragma once
// A tiny RGB canvas for the demo's pictures: anti-aliased thick lines and discs (coverage
// from the distance to the shape), rounded rectangles, and a 5x7 bitmap font. Written for
// the demo only; it is not part of the library.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace demo {

struct rgb {
    std::uint8_t r = 0, g = 0, b = 0;
};

inline rgb mix(rgb a, rgb b, float t) {
    const auto f = [t](std::uint8_t x, std::uint8_t y) {
        return static_cast<std::uint8_t>(
            std::lround(static_cast<float>(x) + (static_cast<float>(y) - static_cast<float>(x)) * t));
    };
    return {f(a.r, b.r), f(a.g, b.g), f(a.b, b.b)};
}

class canvas {
public:
    canvas(int width, int height, rgb background)
        : width_(width), height_(height), pixels_(static_cast<std::size_t>(width * height), background) {}

    int width() const { return width_; }
    int height() const { return height_; }
    const std::vector<rgb>& pixels() const { return pixels_; }

    /// Blends `c` into pixel (x, y) with coverage `alpha` in [0, 1].
    void blend(int x, int y, rgb c, float alpha) {
        if (x < 0 || y < 0 || x >= width_ || y >= height_ || !(alpha > 0.0f)) return;
        rgb& p = pixels_[static_cast<std::size_t>(y * width_ + x)];
        p = mix(p, c, std::min(alpha, 1.0f));
    }

    /// A segment of the given thickness with round caps.
    void line(float x0, float y0, float x1, float y1, float thickness, rgb c) {
        const float r = thickness * 0.5f;
        const float dx = x1 - x0, dy = y1 - y0, len2 = dx * dx + dy * dy;
        cover(std::min(x0, x1) - r, std::min(y0, y1) - r, std::max(x0, x1) + r, std::max(y0, y1) + r, c,
              [&](float px, float py) {
                  float t = len2 > 0.0f ? ((px - x0) * dx + (py - y0) * dy) / len2 : 0.0f;
                  t = std::clamp(t, 0.0f, 1.0f);
                  const float ex = px - (x0 + t * dx), ey = py - (y0 + t * dy);
                  return std::sqrt(ex * ex + ey * ey) - r;
              });
    }

    void disc(float x, float y, float radius, rgb c) { line(x, y, x, y, 2.0f * radius, c); }

    /// Filled rectangle with corner radius `radius`, optionally outlined.
    void rounded_rect(float x0, float y0, float x1, float y1, float radius, rgb fill) {
        const float cx = (x0 + x1) * 0.5f, cy = (y0 + y1) * 0.5f;
        const float hx = (x1 - x0) * 0.5f - radius, hy = (y1 - y0) * 0.5f - radius;
        cover(x0, y0, x1, y1, fill, [&](float px, float py) {
            const float qx = std::max(std::abs(px - cx) - hx, 0.0f), qy = std::max(std::abs(py - cy) - hy, 0.0f);
            return std::sqrt(qx * qx + qy * qy) - radius;
        });
    }

    void rect(int x0, int y0, int x1, int y1, rgb c) {
        for (int y = std::max(0, y0); y < std::min(height_, y1); ++y)
            for (int x = std::max(0, x0); x < std::min(width_, x1); ++x)
                pixels_[static_cast<std::size_t>(y * width_ + x)] = c;
    }

    /// Text in the 5x7 font, upper case, each font pixel `scale` pixels; returns the width.
    int text(int x, int y, std::string_view s, rgb c, int scale = 2) {
        int cx = x;
        for (char ch : s) {
            const std::uint8_t* rows = glyph(ch);
            for (int row = 0; row < 7; ++row)
                for (int col = 0; col < 5; ++col)
                    if (rows && (rows[row] >> (4 - col) & 1u))
                        for (int sy = 0; sy < scale; ++sy)
                            for (int sx = 0; sx < scale; ++sx)
                                blend(cx + col * scale + sx, y + row * scale + sy, c, 1.0f);
            cx += 6 * scale;
        }
        return cx - x;
    }
    static int text_width(std::string_view s, int scale = 2) { return static_cast<int>(s.size()) * 6 * scale - scale; }

private:
    /// Coverage of a shape given as a signed distance (negative inside), one sample per pixel
    /// centre: 1 px wide smooth edge.
    template <class Distance>
    void cover(float x0, float y0, float x1, float y1, rgb c, Distance d) {
        const int ix0 = std::max(0, static_cast<int>(std::floor(x0 - 1))),
                  iy0 = std::max(0, static_cast<int>(std::floor(y0 - 1)));
        const int ix1 = std::min(width_ - 1, static_cast<int>(std::ceil(x1 + 1)));
        const int iy1 = std::min(height_ - 1, static_cast<int>(std::ceil(y1 + 1)));
        for (int y = iy0; y <= iy1; ++y)
            for (int x = ix0; x <= ix1; ++x) {
                const float dist = d(static_cast<float>(x) + 0.5f, static_cast<float>(y) + 0.5f);
                blend(x, y, c, std::clamp(0.5f - dist, 0.0f, 1.0f));
            }
    }

    static const std::uint8_t* glyph(char ch) {
        // Rows top to bottom, 5 bits each (bit 4 = leftmost column).
        struct entry {
            char c;
            std::uint8_t rows[7];
        };
        static const entry font[] = {
            {'0', {0x0E, 0x11, 0x13, 0x15, 0x19, 0x11, 0x0E}}, {'1', {0x04, 0x0C, 0x04, 0x04, 0x04, 0x04, 0x0E}},
            {'2', {0x0E, 0x11, 0x01, 0x02, 0x04, 0x08, 0x1F}}, {'3', {0x1E, 0x01, 0x01, 0x0E, 0x01, 0x01, 0x1E}},
            {'4', {0x02, 0x06, 0x0A, 0x12, 0x1F, 0x02, 0x02}}, {'5', {0x1F, 0x10, 0x1E, 0x01, 0x01, 0x11, 0x0E}},
            {'6', {0x06, 0x08, 0x10, 0x1E, 0x11, 0x11, 0x0E}}, {'7', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x08, 0x08}},
            {'8', {0x0E, 0x11, 0x11, 0x0E, 0x11, 0x11, 0x0E}}, {'9', {0x0E, 0x11, 0x11, 0x0F, 0x01, 0x02, 0x0C}},
            {'A', {0x0E, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}}, {'B', {0x1E, 0x11, 0x11, 0x1E, 0x11, 0x11, 0x1E}},
            {'C', {0x0E, 0x11, 0x10, 0x10, 0x10, 0x11, 0x0E}}, {'D', {0x1C, 0x12, 0x11, 0x11, 0x11, 0x12, 0x1C}},
            {'E', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x1F}}, {'F', {0x1F, 0x10, 0x10, 0x1E, 0x10, 0x10, 0x10}},
            {'G', {0x0E, 0x11, 0x10, 0x17, 0x11, 0x11, 0x0F}}, {'H', {0x11, 0x11, 0x11, 0x1F, 0x11, 0x11, 0x11}},
            {'I', {0x0E, 0x04, 0x04, 0x04, 0x04, 0x04, 0x0E}}, {'J', {0x07, 0x02, 0x02, 0x02, 0x02, 0x12, 0x0C}},
            {'K', {0x11, 0x12, 0x14, 0x18, 0x14, 0x12, 0x11}}, {'L', {0x10, 0x10, 0x10, 0x10, 0x10, 0x10, 0x1F}},
            {'M', {0x11, 0x1B, 0x15, 0x15, 0x11, 0x11, 0x11}}, {'N', {0x11, 0x11, 0x19, 0x15, 0x13, 0x11, 0x11}},
            {'O', {0x0E, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'P', {0x1E, 0x11, 0x11, 0x1E, 0x10, 0x10, 0x10}},
            {'Q', {0x0E, 0x11, 0x11, 0x11, 0x15, 0x12, 0x0D}}, {'R', {0x1E, 0x11, 0x11, 0x1E, 0x14, 0x12, 0x11}},
            {'S', {0x0F, 0x10, 0x10, 0x0E, 0x01, 0x01, 0x1E}}, {'T', {0x1F, 0x04, 0x04, 0x04, 0x04, 0x04, 0x04}},
            {'U', {0x11, 0x11, 0x11, 0x11, 0x11, 0x11, 0x0E}}, {'V', {0x11, 0x11, 0x11, 0x11, 0x11, 0x0A, 0x04}},
            {'W', {0x11, 0x11, 0x11, 0x15, 0x15, 0x15, 0x0A}}, {'X', {0x11, 0x11, 0x0A, 0x04, 0x0A, 0x11, 0x11}},
            {'Y', {0x11, 0x11, 0x0A, 0x04, 0x04, 0x04, 0x04}}, {'Z', {0x1F, 0x01, 0x02, 0x04, 0x08, 0x10, 0x1F}},
            {'.', {0x00, 0x00, 0x00, 0x00, 0x00, 0x0C, 0x0C}}, {':', {0x00, 0x0C, 0x0C, 0x00, 0x0C, 0x0C, 0x00}},
            {'=', {0x00, 0x00, 0x1F, 0x00, 0x1F, 0x00, 0x00}}, {'-', {0x00, 0x00, 0x00, 0x1F, 0x00, 0x00, 0x00}},
            {'+', {0x00, 0x04, 0x04, 0x1F, 0x04, 0x04, 0x00}}, {'(', {0x02, 0x04, 0x08, 0x08, 0x08, 0x04, 0x02}},
            {')', {0x08, 0x04, 0x02, 0x02, 0x02, 0x04, 0x08}}, {'/', {0x01, 0x02, 0x02, 0x04, 0x08, 0x08, 0x10}},
            {',', {0x00, 0x00, 0x00, 0x00, 0x0C, 0x04, 0x08}}, {'%', {0x18, 0x19, 0x02, 0x04, 0x08, 0x13, 0x03}},
            {'>', {0x08, 0x04, 0x02, 0x01, 0x02, 0x04, 0x08}}, {'_', {0x00, 0x00, 0x00, 0x00, 0x00, 0x00, 0x1F}},
        };
        const char up = (ch >= 'a' && ch <= 'z') ? static_cast<char>(ch - 'a' + 'A') : ch;
        for (const auto& e : font)
            if (e.c == up) return e.rows;
        return nullptr;  // space and anything unknown: blank
    }

    int width_, height_;
    std::vector<rgb> pixels_;
};

/// Writes `c` as a PNG file (png_writer.cpp, through stb_image_write). False on failure.
bool write_png(const std::string& path, const canvas& c);

}  // namespace demo
