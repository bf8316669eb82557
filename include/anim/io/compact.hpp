// SPDX-License-Identifier: MIT
#pragma once
// The versioned binary form of compact clips (docs/compact_clips.md, "Binary form"): every
// size is checked against the input before anything is allocated, every index and value is
// checked before the clip is built, and writing what was read gives the same bytes.

#include <anim/core/config.hpp>
#include <anim/core/status.hpp>
#include <anim/io/detail/byte_reader.hpp>
#include <anim/io/detail/byte_writer.hpp>
#include <anim/resource/compact/compact_animation.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim::io {

inline constexpr std::string_view compact_magic = "ANIMCOMP";
/// Version 2 stores frame groups (docs/compact_clips.md, "Binary form"); version 1, written
/// before them, is refused with a message saying so.
inline constexpr std::uint32_t compact_version = 2;

namespace detail {

ANIM_COMPILED_INLINE void write_compact_channel(byte_writer& out, const compact_channel& c);
ANIM_COMPILED_INLINE void write_compact_range(byte_writer& out, const compact_channel& c);
ANIM_COMPILED_INLINE void write_words(byte_writer& out, const std::vector<std::uint16_t>& words);

ANIM_COMPILED_INLINE void read_compact_channel(byte_reader& in, compact_channel& c);
ANIM_COMPILED_INLINE void read_compact_range(byte_reader& in, compact_channel& c);
/// `n` words; the caller has checked that they fit in the input.
ANIM_COMPILED_INLINE void read_words(byte_reader& in, std::vector<std::uint16_t>& words, std::size_t n);

}  // namespace detail

/// The binary form of `clip`; its size is clip.bytes().
ANIM_COMPILED_INLINE result<std::string> write_compact_binary(const compact_animation& clip);

/// Reads what write_compact_binary wrote. An error names the byte offset and what was wrong.
ANIM_COMPILED_INLINE result<compact_animation> read_compact_binary(std::string_view input);

}  // namespace anim::io

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

ANIM_COMPILED_INLINE void write_compact_channel(byte_writer& out, const compact_channel& c) {
    out.u32(c.group);
    out.u32(c.first);
    out.u8(c.step ? 1 : 0);
}

ANIM_COMPILED_INLINE void write_compact_range(byte_writer& out, const compact_channel& c) {
    for (int i = 0; i < 3; ++i) out.f32(c.min[i]);
    for (int i = 0; i < 3; ++i) out.f32(c.extent[i]);
}

ANIM_COMPILED_INLINE void write_words(byte_writer& out, const std::vector<std::uint16_t>& words) {
    for (std::uint16_t w : words) {
        out.u8(static_cast<std::uint8_t>(w & 0xffu));
        out.u8(static_cast<std::uint8_t>(w >> 8));
    }
}

ANIM_COMPILED_INLINE void read_compact_channel(byte_reader& in, compact_channel& c) {
    c.group = in.u32("frame group");
    c.first = in.u32("first key");
    const std::uint8_t step = in.u8("step flag");
    if (!in.failed() && step > 1) in.fail("step flag is " + std::to_string(step) + ", not 0 or 1");
    c.step = step == 1;
}

ANIM_COMPILED_INLINE void read_compact_range(byte_reader& in, compact_channel& c) {
    for (int i = 0; i < 3; ++i) c.min[i] = in.finite_f32("range minimum");
    for (int i = 0; i < 3; ++i) c.extent[i] = in.finite_f32("range extent");
}

ANIM_COMPILED_INLINE void read_words(byte_reader& in, std::vector<std::uint16_t>& words, std::size_t n) {
    words.resize(n);
    for (std::uint16_t& w : words) {
        const std::uint8_t lo = in.u8("key word");
        const std::uint8_t hi = in.u8("key word");
        w = static_cast<std::uint16_t>(lo | (hi << 8));
    }
}

}  // namespace anim::io::detail
#endif

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io {

ANIM_COMPILED_INLINE result<std::string> write_compact_binary(const compact_animation& clip) {
    const compact_parts& p = clip.parts();
    detail::byte_writer out;
    out.raw(compact_magic);
    out.u32(compact_version);
    out.f32(p.length);
    out.f32(p.frame_rate);
    out.f32(p.error_bound);
    out.f32(p.quantisation_error);
    out.u32(static_cast<std::uint32_t>(p.name.size()));
    out.raw(p.name);
    out.u32(static_cast<std::uint32_t>(p.tracks.size()));
    out.u32(static_cast<std::uint32_t>(p.groups.size()));
    out.u32(static_cast<std::uint32_t>(p.frames.size()));
    out.u32(static_cast<std::uint32_t>(p.positions.size() / 3));
    out.u32(static_cast<std::uint32_t>(p.rotations.size() / 3));
    out.u32(static_cast<std::uint32_t>(p.scales.size() / 3));
    for (const compact_group& g : p.groups) {
        out.u32(g.first);
        out.u32(g.count);
    }
    for (const compact_track& t : p.tracks) {
        out.u32(static_cast<std::uint32_t>(t.name.size()));
        out.raw(t.name);
        detail::write_compact_channel(out, t.position);
        detail::write_compact_channel(out, t.rotation);
        detail::write_compact_channel(out, t.scale);
        detail::write_compact_range(out, t.position);
        detail::write_compact_range(out, t.scale);
    }
    detail::write_words(out, p.frames);
    detail::write_words(out, p.positions);
    detail::write_words(out, p.rotations);
    detail::write_words(out, p.scales);
    const auto& bytes = out.bytes();
    return std::string(reinterpret_cast<const char*>(bytes.data()), bytes.size());
}

ANIM_COMPILED_INLINE result<compact_animation> read_compact_binary(std::string_view input) {
    detail::byte_reader in(std::as_bytes(std::span<const char>(input.data(), input.size())), "compact clip");
    char magic[8] = {};
    if (!in.read_bytes(magic, sizeof magic, "magic") || std::string_view(magic, sizeof magic) != compact_magic) {
        in.fail("does not start with \"ANIMCOMP\"");
        return in.error();
    }
    const std::uint32_t version = in.u32("version");
    if (!in.failed() && version == 1)
        in.fail("version 1 (before frame groups) is no longer read: build the clip again from its source");
    else if (!in.failed() && version != compact_version)
        in.fail("version " + std::to_string(version) + " is not 2 (the only version this reader knows)");
    compact_parts p;
    const auto at_least = [&in](float v, float lo, bool strict, std::string_view what) {
        if (!in.failed() && !(strict ? v > lo : v >= lo))
            in.fail(std::string(what).append(strict ? " is not positive" : " is negative"));
        return v;
    };
    p.length = at_least(in.finite_f32("length"), 0.0f, false, "length");
    p.frame_rate = at_least(in.finite_f32("frame rate"), 0.0f, true, "frame rate");
    if (!in.failed() && !(p.length * p.frame_rate <= 65535.0f))
        in.fail("length of " + std::to_string(p.length * p.frame_rate) + " frames exceeds frame index 65535");
    p.error_bound = at_least(in.finite_f32("error bound"), 0.0f, false, "error bound");
    p.quantisation_error = at_least(in.finite_f32("quantisation error"), 0.0f, false, "quantisation error");
    const auto text = [&in](std::string& s, std::string_view what) {
        const std::uint32_t n = in.count(what, 1);
        if (in.failed()) return;
        s.resize(n);
        in.read_bytes(s.data(), n, what);
    };
    text(p.name, "name length");
    const std::uint32_t tracks = in.count("track count", compact_animation::track_bytes);
    const std::uint32_t groups = in.count("frame group count", compact_animation::group_bytes);
    const std::uint64_t frames = in.u32("frame count");
    std::uint64_t keys[3] = {};
    for (std::uint64_t& k : keys) k = in.u32("key count");
    if (in.failed()) return in.error();
    p.groups.resize(groups);
    for (compact_group& g : p.groups) {
        g.first = in.u32("group's first frame");
        g.count = in.u32("group's frame count");
    }
    if (in.failed()) return in.error();
    p.tracks.resize(tracks);
    for (std::uint32_t t = 0; t < tracks && !in.failed(); ++t) {
        compact_track& track = p.tracks[t];
        text(track.name, "track name length");
        detail::read_compact_channel(in, track.position);
        detail::read_compact_channel(in, track.rotation);
        detail::read_compact_channel(in, track.scale);
        detail::read_compact_range(in, track.position);
        detail::read_compact_range(in, track.scale);
        in.add_context("track " + std::to_string(t));
    }
    if (in.failed()) return in.error();
    // Two bytes per frame, six per key: refused before the arrays are allocated when they
    // cannot fit.
    const std::uint64_t needed =
        compact_animation::frame_bytes * frames + compact_animation::value_bytes * (keys[0] + keys[1] + keys[2]);
    if (needed != in.remaining()) {
        in.fail(std::to_string(frames) + " frames and " + std::to_string(keys[0] + keys[1] + keys[2]) + " keys need " +
                    std::to_string(needed) + " bytes, " + std::to_string(in.remaining()) + " follow",
                "bad count: ");
        return in.error();
    }
    detail::read_words(in, p.frames, frames);
    detail::read_words(in, p.positions, 3 * keys[0]);
    detail::read_words(in, p.rotations, 3 * keys[1]);
    detail::read_words(in, p.scales, 3 * keys[2]);
    if (in.failed()) return in.error();
    auto clip = compact_animation::from_parts(std::move(p));
    if (!clip) return status{errc::parse_error, clip.error().message()};
    return clip;
}

}  // namespace anim::io
#endif
