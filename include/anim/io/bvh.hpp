// SPDX-License-Identifier: MIT
#pragma once
// Biovision BVH motion capture (text): the joint hierarchy into the embedded scene and one
// animation with per-channel keys. No dependency beyond the core. The grammar accepted, the
// naming (the same as the assimp path) and every limit are in docs/io.md.

#include <anim/core/config.hpp>
#include <anim/io/detail/file_bytes.hpp>
#include <anim/io/detail/imported_animation.hpp>
#include <anim/io/detail/scene_plan.hpp>
#include <anim/io/import.hpp>

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace anim::io {

namespace detail {

/// Cursor over the text that counts lines; errors read "<source>: line <n>: <what>".
class bvh_cursor {
public:
    bvh_cursor(std::string_view text, std::string_view source) noexcept
        : p_(text.data()), end_(text.data() + text.size()), source_(source) {}

    std::size_t line() const noexcept { return line_; }
    std::size_t remaining() const noexcept { return static_cast<std::size_t>(end_ - p_); }
    bool at_end() noexcept {
        skip_space();
        return p_ == end_;
    }

    status fail(std::string_view what) const { return fail_at(line_, what); }
    status fail_at(std::size_t line, std::string_view what) const {
        return {errc::parse_error, std::string(source_) + ": line " + std::to_string(line) + ": " + std::string(what)};
    }

    /// The next whitespace-separated word, or "" at the end of the text.
    std::string_view word() noexcept {
        skip_space();
        const char* start = p_;
        while (p_ != end_ && !is_space(*p_)) ++p_;
        return {start, static_cast<std::size_t>(p_ - start)};
    }

    /// The rest of the current line without surrounding blanks (joint names may hold spaces).
    std::string_view rest_of_line() noexcept {
        skip_blanks();
        const char* start = p_;
        while (p_ != end_ && *p_ != '\n') ++p_;
        const char* stop = p_;
        while (stop != start && is_space(stop[-1])) --stop;
        return {start, static_cast<std::size_t>(stop - start)};
    }

    /// Reads a finite number that ends at whitespace; on failure `why` says what was found.
    template <class T>
    bool number(T& out, std::string& why, bool same_line = false) {
        if (same_line)
            skip_blanks();
        else
            skip_space();
        if (p_ == end_ || *p_ == '\n') {
            why = "a number is missing";
            return false;
        }
        const char* start = p_;
        if (*p_ == '+') ++p_;  // from_chars does not take a leading '+'
        const auto [stop, ec] = std::from_chars(p_, end_, out);
        if (ec != std::errc{} || (stop != end_ && !is_space(*stop)) || !number_is_finite(out)) {
            p_ = start;
            // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "literal" + string here.
            why.assign(1, '\'').append(token_at(start));
            why.append(std::is_floating_point_v<T> ? "' is not a finite number"
                                                   : "' is not a count (a whole number >= 0)");
            return false;
        }
        p_ = stop;
        return true;
    }

    /// Skips blanks; true when the line ends here (the newline is consumed).
    bool end_of_line() noexcept {
        skip_blanks();
        if (p_ == end_) return true;
        if (*p_ != '\n') return false;
        ++p_;
        ++line_;
        return true;
    }

    /// At the start of something that looks like a number (after skipping whitespace).
    bool at_number() noexcept {
        skip_space();
        return p_ != end_ && ((*p_ >= '0' && *p_ <= '9') || *p_ == '-' || *p_ == '+' || *p_ == '.');
    }

    std::string_view token_here() noexcept {
        skip_blanks();
        return token_at(p_);
    }

private:
    static bool is_space(char c) noexcept {
        return c == ' ' || c == '\t' || c == '\r' || c == '\n' || c == '\v' || c == '\f';
    }
    template <class T>
    static bool number_is_finite(T v) noexcept {
        if constexpr (std::is_floating_point_v<T>)
            return std::isfinite(v);
        else
            return true;
    }
    std::string_view token_at(const char* start) const noexcept {
        const char* stop = start;
        while (stop != end_ && !is_space(*stop) && stop - start < 40) ++stop;
        return {start, static_cast<std::size_t>(stop - start)};
    }
    void skip_space() noexcept {
        for (; p_ != end_ && is_space(*p_); ++p_)
            if (*p_ == '\n') ++line_;
    }
    void skip_blanks() noexcept {
        while (p_ != end_ && *p_ != '\n' && is_space(*p_)) ++p_;
    }

    const char* p_;
    const char* end_;
    std::string_view source_;
    std::size_t line_ = 1;
};

/// Deepest nesting of joints and End Sites accepted: the bound of every reader (docs/io.md).
inline constexpr std::size_t bvh_max_depth = max_node_depth;

/// One joint's channels in file order: 0..2 position x/y/z, 3..5 rotation about x/y/z.
struct bvh_joint {
    std::size_t node = 0;   // index in the scene plan
    std::size_t track = 0;  // index in imported_animation::transforms
    std::array<std::uint8_t, 6> kinds{};
    std::uint8_t count = 0;
    bool has_position = false;
    bool has_rotation = false;
};

inline int bvh_channel_kind(std::string_view name) noexcept {
    constexpr std::string_view names[] = {"Xposition", "Yposition", "Zposition", "Xrotation", "Yrotation", "Zrotation"};
    for (int i = 0; i < 6; ++i)
        if (name == names[i]) return i;
    return -1;
}

struct bvh_file {
    scene_plan plan;
    std::vector<bvh_joint> joints;  // depth-first, file order
    imported_animation motion;
};

ANIM_COMPILED_INLINE status parse_bvh_hierarchy(bvh_cursor& in, bvh_file& out);

ANIM_COMPILED_INLINE status parse_bvh_motion(bvh_cursor& in, bvh_file& out, bool keep);

}  // namespace detail

/// Reads BVH text held in memory, no scene involved: the animation "Motion" (tracks carry
/// the joints' unique names) and the joint tree (docs/io.md, "Scene-free reads"). `source`
/// (usually the path) starts every error message.
template <class ValueTypes = default_value_types>
result<basic_read_result<ValueTypes>> read_bvh_text(std::string_view text, const std::string& source,
                                                    const import_options& options = {}) {
    detail::bvh_cursor in(text, source);
    detail::bvh_file file;
    if (auto s = detail::parse_bvh_hierarchy(in, file); !s) return s;
    const std::vector<std::string> file_names = file.plan.names();
    // Joint names are unique for binding; tracks are named after the unique names.
    file.plan.make_names_unique();
    if (auto s = detail::parse_bvh_motion(in, file, options.import_animations); !s) return s;

    basic_read_result<ValueTypes> out;
    if (options.import_animations) {
        auto built = detail::build_animation<ValueTypes>(file.motion, source, out.warnings);
        if (!built) return built.error();
        out.animations.push_back(std::move(*built));
    }
    out.skeleton = file.plan.to_skeleton(file_names);
    return out;
}

/// Reads the whole file at `path`, then read_bvh_text.
template <class ValueTypes = default_value_types>
result<basic_read_result<ValueTypes>> read_bvh(const std::string& path, const import_options& options = {}) {
    const auto text = detail::read_file_bytes(path);
    if (!text) return text.error();
    return read_bvh_text<ValueTypes>(*text, path, options);
}

/// read_bvh_text, then the joint tree created under `parent`, which must be a node of
/// `scene`. On error nothing is created.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_bvh_text(std::string_view text, const std::string& source,
                                                        basic_scene<ValueTypes>& scene,
                                                        basic_scene_node<ValueTypes>& parent,
                                                        const import_options& options = {}) {
    if (auto s = detail::check_parent(scene, parent, source); !s) return s;
    return detail::import_into(read_bvh_text<ValueTypes>(text, source, options), parent, options);
}

/// import_bvh_text under the scene's root.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_bvh_text(std::string_view text, const std::string& source,
                                                        basic_scene<ValueTypes>& scene,
                                                        const import_options& options = {}) {
    return import_bvh_text(text, source, scene, scene.root(), options);
}

/// Reads the whole file at `path`, then import_bvh_text.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_bvh(const std::string& path, basic_scene<ValueTypes>& scene,
                                                   basic_scene_node<ValueTypes>& parent,
                                                   const import_options& options = {}) {
    if (auto s = detail::check_parent(scene, parent, path); !s) return s;
    return detail::import_into(read_bvh<ValueTypes>(path, options), parent, options);
}

/// import_bvh under the scene's root.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_bvh(const std::string& path, basic_scene<ValueTypes>& scene,
                                                   const import_options& options = {}) {
    return import_bvh(path, scene, scene.root(), options);
}

}  // namespace anim::io

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

ANIM_COMPILED_INLINE status parse_bvh_hierarchy(bvh_cursor& in, bvh_file& out) {
    if (in.word() != "HIERARCHY") return in.fail("the file does not start with HIERARCHY (not a BVH file)");
    if (const auto root = in.word(); root != "ROOT")
        return in.fail("expected ROOT after HIERARCHY, found '" + std::string(root) + "'");

    struct open_node {
        std::size_t node;
        std::size_t joint;  // npos for an End Site
        std::size_t line;
        bool has_offset;
    };
    std::vector<open_node> open;
    // Opens a joint or End Site: its name has been read; the brace may end the name's line.
    const auto open_joint = [&](std::string_view name, bool end_site, bool brace_read) -> status {
        const std::size_t line = in.line();
        // A bound on the nesting, as in every reader (scene_plan.hpp, max_node_depth).
        if (open.size() >= bvh_max_depth)
            return in.fail("joints nested deeper than " + std::to_string(bvh_max_depth) + " levels");
        if (!brace_read) {
            if (const auto brace = in.word(); brace != "{")
                return in.fail("expected '{' after " + std::string(end_site ? "End Site" : name) + ", found '" +
                               std::string(brace) + "'");
        }
        const std::size_t parent = open.empty() ? npos : open.back().node;
        std::string node_name = end_site ? "EndSite_" + out.plan.nodes[parent].name : std::string(name);
        const std::size_t node = out.plan.add(std::move(node_name), transform{}, parent);
        std::size_t joint = npos;
        if (!end_site) {
            joint = out.joints.size();
            out.joints.push_back({});
            out.joints.back().node = node;
        }
        open.push_back({node, joint, line, false});
        return {};
    };
    const auto read_name = [&](std::string_view keyword, std::string_view& name, bool& brace) -> status {
        name = in.rest_of_line();
        brace = false;
        if (!name.empty() && name.back() == '{') {
            brace = true;
            name.remove_suffix(1);
            while (!name.empty() && (name.back() == ' ' || name.back() == '\t')) name.remove_suffix(1);
        }
        if (name.empty()) return in.fail(std::string(keyword) + " without a name");
        return {};
    };

    std::string_view name;
    bool brace = false;
    if (auto s = read_name("ROOT", name, brace); !s) return s;
    if (auto s = open_joint(name, false, brace); !s) return s;
    std::string why;
    while (!open.empty()) {
        open_node& top = open.back();
        const std::string what = top.joint == npos
                                     ? "End Site of '" + out.plan.nodes[out.plan.nodes[top.node].parent].name + "'"
                                     : "joint '" + out.plan.nodes[top.node].name + "'";
        const std::string_view keyword = in.word();
        if (keyword == "OFFSET") {
            if (top.has_offset) return in.fail(what + " has a second OFFSET");
            glm::vec3& offset = out.plan.nodes[top.node].local.position;
            for (int axis = 0; axis < 3; ++axis)
                if (!in.number(offset[axis], why, true))
                    return in.fail("OFFSET of " + what + ": " + why + " (3 expected)");
            if (!in.end_of_line()) return in.fail("OFFSET of " + what + " has more than 3 numbers");
            top.has_offset = true;
        } else if (keyword == "CHANNELS") {
            if (top.joint == npos) return in.fail("an End Site has no CHANNELS");
            bvh_joint& j = out.joints[top.joint];
            if (j.count != 0) return in.fail(what + " has a second CHANNELS line");
            unsigned count = 0;
            if (!in.number(count, why, true)) return in.fail("CHANNELS of " + what + ": " + why);
            if (count > 6)
                return in.fail("CHANNELS of " + what + " says " + std::to_string(count) +
                               "; at most 6 exist (X/Y/Z position and rotation)");
            for (unsigned c = 0; c < count; ++c) {
                const std::string_view channel_name = in.token_here();
                if (channel_name.empty())
                    return in.fail("CHANNELS of " + what + " says " + std::to_string(count) + " but lists " +
                                   std::to_string(c));
                const int kind = bvh_channel_kind(channel_name);
                if (kind < 0)
                    return in.fail("CHANNELS of " + what + " says " + std::to_string(count) + " but channel #" +
                                   std::to_string(c) + " is '" + std::string(channel_name) +
                                   "' (expected Xposition, Yposition, Zposition, Xrotation, Yrotation or Zrotation)");
                (void)in.word();
                for (unsigned k = 0; k < c; ++k)
                    if (j.kinds[k] == kind)
                        return in.fail(what + " lists channel " + std::string(channel_name) + " twice");
                j.kinds[c] = static_cast<std::uint8_t>(kind);
                (kind < 3 ? j.has_position : j.has_rotation) = true;
            }
            j.count = static_cast<std::uint8_t>(count);
            if (!in.end_of_line())
                return in.fail("CHANNELS of " + what + " says " + std::to_string(count) + " but lists more ('" +
                               std::string(in.token_here()) + "')");
        } else if (keyword == "JOINT") {
            if (top.joint == npos) return in.fail("an End Site cannot have joints");
            if (auto s = read_name("JOINT", name, brace); !s) return s;
            if (auto s = open_joint(name, false, brace); !s) return s;
        } else if (keyword == "End") {
            if (top.joint == npos) return in.fail("an End Site cannot have an End Site");
            if (const auto site = in.word(); site != "Site" && site != "Site{")
                return in.fail("expected 'End Site', found 'End " + std::string(site) + "'");
            else if (auto s = open_joint({}, true, site == "Site{"); !s)
                return s;
        } else if (keyword == "}") {
            open.pop_back();
        } else if (keyword.empty()) {
            return in.fail_at(top.line, "the file ends inside " + what + " (a '}' is missing)");
        } else {
            return in.fail("unexpected '" + std::string(keyword) + "' in " + what +
                           " (expected OFFSET, CHANNELS, JOINT, End Site or '}')");
        }
    }
    return {};
}

ANIM_COMPILED_INLINE status parse_bvh_motion(bvh_cursor& in, bvh_file& out, bool keep) {
    const std::string_view motion = in.word();
    if (motion.empty()) return in.fail("the MOTION section is missing (the file ends after the hierarchy)");
    if (motion == "ROOT") return in.fail("a second ROOT: only one hierarchy per file is supported");
    if (motion != "MOTION") return in.fail("expected MOTION after the hierarchy, found '" + std::string(motion) + "'");
    std::string why;
    if (in.word() != "Frames:") return in.fail("expected 'Frames: <count>' after MOTION");
    std::uint64_t frames = 0;
    if (!in.number(frames, why, true)) return in.fail("Frames: " + why);
    // Key indices are 32-bit in anim's tracks.
    if (frames > 0xFFFFFFFEull) return in.fail("Frames: " + std::to_string(frames) + " is more than a track can hold");
    if (in.word() != "Frame" || in.word() != "Time:") return in.fail("expected 'Frame Time: <seconds>' after Frames");
    double frame_time = 0.0;
    if (!in.number(frame_time, why, true)) return in.fail("Frame Time: " + why);
    if (!(frame_time > 0.0)) return in.fail("Frame Time must be positive");
    if (!in.end_of_line()) return in.fail("unexpected '" + std::string(in.token_here()) + "' after Frame Time");

    std::size_t per_frame = 0;
    for (const auto& j : out.joints) per_frame += j.count;
    out.motion.name = "Motion";  // BVH has no clip name; assimp uses this one too
    out.motion.length = static_cast<float>(static_cast<double>(frames == 0 ? 0 : frames - 1) * frame_time);

    // One track per joint with channels, named after its (unique) node.
    auto& tracks = out.motion.transforms;
    for (auto& j : out.joints) {
        if (j.count == 0) continue;
        j.track = tracks.size();
        tracks.emplace_back();
        tracks.back().name = out.plan.nodes[j.node].name;
    }
    // Reserve no more than the rest of the text can hold (each value takes two bytes at
    // least), so a huge Frames count in a short file allocates nothing big.
    if (keep && per_frame > 0) {
        const std::size_t reserve =
            static_cast<std::size_t>(std::min<std::uint64_t>(frames, in.remaining() / (2 * per_frame) + 1));
        for (const auto& j : out.joints) {
            if (j.count == 0) continue;
            auto& t = tracks[j.track];
            if (j.has_position) t.position.times.reserve(reserve), t.position.values.reserve(reserve);
            if (j.has_rotation) t.rotation.times.reserve(reserve), t.rotation.values.reserve(reserve);
        }
    }

    constexpr float half_degree = 3.14159265358979323846f / 360.0f;
    const glm::vec3 axes[3] = {{1, 0, 0}, {0, 1, 0}, {0, 0, 1}};
    // One line of values; `store` false checks the line without keeping it.
    const auto read_frame = [&](std::uint64_t f, bool store) -> status {
        const std::size_t frame_line = in.line();
        const float time = static_cast<float>(static_cast<double>(f) * frame_time);
        std::size_t read = 0;
        for (const auto& j : out.joints) {
            if (j.count == 0) continue;
            float v[6];
            for (std::uint8_t c = 0; c < j.count; ++c, ++read)
                if (!in.number(v[c], why, true)) {
                    if (why == "a number is missing")
                        return in.fail_at(frame_line, "frame #" + std::to_string(f) + " has " + std::to_string(read) +
                                                          " values, expected " + std::to_string(per_frame));
                    return in.fail_at(frame_line, "frame #" + std::to_string(f) + " value #" + std::to_string(read) +
                                                      " (" + out.plan.nodes[j.node].name + "): " + why);
                }
            if (!store) continue;
            auto& t = tracks[j.track];
            if (j.has_position) {
                // Position channels replace the OFFSET's components; the others keep it.
                glm::vec3 p = out.plan.nodes[j.node].local.position;
                for (std::uint8_t c = 0; c < j.count; ++c)
                    if (j.kinds[c] < 3) p[j.kinds[c]] = v[c];
                t.position.times.push_back(time);
                t.position.values.push_back(p);
            }
            if (j.has_rotation) {
                // Rotations compose in the order the channels are listed: R = R1 * R2 * R3.
                glm::quat q(1.0f, 0.0f, 0.0f, 0.0f);
                for (std::uint8_t c = 0; c < j.count; ++c) {
                    if (j.kinds[c] < 3) continue;
                    const float half = v[c] * half_degree;
                    q = q * glm::quat(std::cos(half), std::sin(half) * axes[j.kinds[c] - 3]);
                }
                t.rotation.times.push_back(time);
                t.rotation.values.push_back(q);
            }
        }
        if (!in.end_of_line())
            return in.fail_at(frame_line, "frame #" + std::to_string(f) + " has more than the " +
                                              std::to_string(per_frame) + " values the channels need ('" +
                                              std::string(in.token_here()) + "')");
        return {};
    };
    if (per_frame == 0) {
        // Frames of zero values are empty lines: nothing may follow.
        if (!in.at_end())
            return in.fail("unexpected '" + std::string(in.token_here()) + "': the joints have no channels");
        return {};
    }
    for (std::uint64_t f = 0; f < frames; ++f) {
        if (in.at_end())
            return in.fail("frame #" + std::to_string(f) + " is missing: Frames says " + std::to_string(frames) +
                           " but the file ends after " + std::to_string(f));
        if (auto s = read_frame(f, keep); !s) return s;
    }
    // Real files sometimes hold more frame lines than Frames announces (assimp-testmodels'
    // Boxing_Toes.bvh: one more). Frames decides; the extra lines must still be whole frames.
    for (std::uint64_t f = frames; !in.at_end(); ++f) {
        if (!in.at_number())
            return in.fail("unexpected '" + std::string(in.token_here()) + "' after the " + std::to_string(frames) +
                           " frames (a BVH file holds one hierarchy and its motion)");
        if (auto s = read_frame(f, false); !s) return s;
    }
    return {};
}

}  // namespace anim::io::detail
#endif

#ifdef ANIM_DEFAULT_INSTANTIATION
namespace anim::io {
ANIM_DEFAULT_INSTANTIATION result<read_result> read_bvh_text<default_value_types>(std::string_view, const std::string&,
                                                                                  const import_options&);
ANIM_DEFAULT_INSTANTIATION result<read_result> read_bvh<default_value_types>(const std::string&, const import_options&);
}  // namespace anim::io
#endif
