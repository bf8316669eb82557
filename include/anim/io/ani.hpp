// SPDX-License-Identifier: MIT
#pragma once
// Urho3D / Rebel Fork (rbfx) binary animations (.ani): read and write. No dependency beyond
// the core. Versions, the optional anim extension block and every limit are in docs/io.md.

#include <anim/core/config.hpp>
#include <anim/io/detail/byte_reader.hpp>
#include <anim/io/detail/byte_writer.hpp>
#include <anim/io/detail/file_bytes.hpp>
#include <anim/io/detail/urho_variant.hpp>
#include <anim/resource/animation.hpp>

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace anim::io {

/// The layouts of the binary format. `urho3d` is the original "UANI" file; the others start
/// with "UAN2" and a version number.
enum class ani_version : std::uint32_t {
    urho3d = 1,               ///< transform tracks only
    rbfx_variant_tracks = 2,  ///< + variant tracks
    rbfx_track_weights = 3,   ///< + a weight per transform and per variant track (rbfx's current)
};

namespace detail {

/// Builds the animation in a local object; the caller only ever sees a complete one.
template <class ValueTypes = default_value_types>
result<std::shared_ptr<basic_animation<ValueTypes>>> parse_ani(std::span<const std::byte> bytes,
                                                               std::string_view source);

}  // namespace detail

/// Reads a .ani file image. `source_name` (usually the path) starts every error message.
template <class ValueTypes = default_value_types>
result<std::shared_ptr<basic_animation<ValueTypes>>> read_ani(std::span<const std::byte> bytes,
                                                              std::string_view source_name) {
    return detail::parse_ani<ValueTypes>(bytes, source_name);
}

/// Reads the whole file at `path`, then read_ani.
template <class ValueTypes = default_value_types>
result<std::shared_ptr<basic_animation<ValueTypes>>> load_ani(const std::string& path) {
    const auto bytes = detail::read_file_bytes(path);
    if (!bytes) return bytes.error();
    return read_ani<ValueTypes>(std::as_bytes(std::span<const char>(*bytes)), path);
}

/// Writes `a` in the given layout. Anything the layout cannot hold is an error naming the
/// track (nothing is dropped silently): variant tracks before rbfx_variant_tracks, weights
/// that need the extension block are written there (docs/io.md).
template <class ValueTypes>
result<std::vector<std::byte>> write_ani(const basic_animation<ValueTypes>& a,
                                         ani_version version = ani_version::rbfx_track_weights);

/// write_ani, then the bytes to `path`.
template <class ValueTypes>
status save_ani(const basic_animation<ValueTypes>& a, const std::string& path,
                ani_version version = ani_version::rbfx_track_weights) {
    auto bytes = write_ani(a, version);
    if (!bytes) return bytes.error();
    return detail::write_file_bytes(path, bytes->data(), bytes->size());
}

}  // namespace anim::io

// The reader and the writer, with their helpers: defined once per program in separate mode,
// instantiated there for the only value types the format has (docs/build_modes.md, "What is
// compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io {

namespace detail {

inline constexpr std::string_view ani_extension_id = "AEXT";
inline constexpr std::uint32_t ani_extension_version = 1;

inline interpolation interpolation_from_urho(std::uint8_t v) noexcept {
    switch (v) {
    case 0: return interpolation::step;
    case 2: return interpolation::tension_spline;
    case 3: return interpolation::cubic;
    default: return interpolation::linear;
    }
}
inline std::uint8_t interpolation_to_urho(interpolation m) noexcept {
    switch (m) {
    case interpolation::step: return 0;
    case interpolation::linear: return 1;
    case interpolation::linear_exact: return 1;  // the format has one linear mode
    case interpolation::tension_spline: return 2;
    case interpolation::cubic: return 3;
    }
    return 1;
}

inline std::size_t transform_key_bytes(std::uint8_t mask) noexcept {
    return 4 + ((mask & 1) ? 12u : 0u) + ((mask & 2) ? 16u : 0u) + ((mask & 4) ? 12u : 0u);
}

/// Builds the animation in a local object; the caller only ever sees a complete one.
template <class ValueTypes>
result<std::shared_ptr<basic_animation<ValueTypes>>> parse_ani(std::span<const std::byte> bytes,
                                                               std::string_view source) {
    // The format's value types are the default list's (docs/io.md, ".ani"); a template only
    // so that nothing is instantiated until used (docs/benchmarks.md, "Compile time").
    static_assert(std::is_same_v<ValueTypes, default_value_types>,
                  ".ani files are read and written with default_value_types");
    byte_reader in(bytes, source);
    char id[4] = {};
    in.read_bytes(id, 4, "file id");
    if (in.failed()) return in.error();
    const std::string_view file_id(id, 4);
    std::uint32_t version = 1;
    if (file_id == "UAN2") {
        version = in.u32("version");
        if (in.failed()) return in.error();
        if (version < 2 || version > 3) {
            in.fail("unknown version " + std::to_string(version) +
                    " (this reader knows UANI and UAN2 versions 2 and 3)");
            return in.error();
        }
    } else if (file_id != "UANI") {
        in.fail("not an animation file: the file id is not UANI or UAN2");
        return in.error();
    }

    auto anim_ptr = std::make_shared<basic_animation<ValueTypes>>(in.cstring("animation name"));
    basic_animation<ValueTypes>& a = *anim_ptr;
    const float length = in.finite_f32("animation length");
    if (in.failed()) return in.error();
    if (auto s = a.set_length(length); !s) {
        in.fail(s.message());
        return in.error();
    }

    const auto fail_at = [&](std::string where, const status& s) -> status {
        in.fail(where + ": " + s.message());
        return in.error();
    };

    // Smallest possible track: empty name, mask, (weight), zero key count.
    const std::uint32_t track_count = in.count("transform track count", version >= 3 ? 10 : 6);
    std::vector<transform_track*> tracks_by_index;
    tracks_by_index.reserve(track_count);
    for (std::uint32_t i = 0; i < track_count && !in.failed(); ++i) {
        const std::string where = "transform track #" + std::to_string(i);
        std::string name = in.cstring(where + " name");
        const std::uint8_t mask = in.u8(where + " channel mask");
        if (in.failed()) break;
        const std::string named = where + " '" + name + "'";
        if (mask & ~7u) {
            in.fail(named + ": channel mask " + std::to_string(mask) +
                    " has bits other than position (1), rotation (2), scale (4)");
            break;
        }
        float weight = 1.0f;
        if (version >= 3) weight = in.finite_f32(named + " weight");
        const std::uint32_t keys = in.count(named + " key count", transform_key_bytes(mask));
        if (in.failed()) break;
        if (a.find_transform_track(name)) {
            in.fail(named + ": a transform track of that name already exists");
            break;
        }
        transform_track& t = a.add_transform_track(name, static_cast<channel>(mask));
        tracks_by_index.push_back(&t);
        if (auto s = t.set_weight(channel::all, weight); !s) return fail_at(named, s);
        // Read whole, then stored through the bulk path: sorted once, so keys in any order
        // cost O(n log n) (docs/io.md). `keys` fits in the rest of the file (in.count).
        std::vector<float> times;
        std::vector<glm::vec3> positions, scales;
        std::vector<glm::quat> rotations;
        times.reserve(keys);
        if (mask & 1) positions.reserve(keys);
        if (mask & 2) rotations.reserve(keys);
        if (mask & 4) scales.reserve(keys);
        for (std::uint32_t k = 0; k < keys; ++k) {
            times.push_back(in.finite_f32("time"));
            if (mask & 1) positions.push_back(read_vec3(in, "position"));
            if (mask & 2) rotations.push_back(read_quat(in, "rotation"));
            if (mask & 4) scales.push_back(read_vec3(in, "scale"));
            if (in.failed()) {
                in.add_context(named + " key #" + std::to_string(k));
                break;
            }
        }
        if (in.failed()) break;
        if (mask & 1)
            if (auto s = t.set_position_keys(times, positions); !s) return fail_at(named, s);
        if (mask & 2)
            if (auto s = t.set_rotation_keys(times, rotations); !s) return fail_at(named, s);
        if (mask & 4)
            if (auto s = t.set_scale_keys(times, scales); !s) return fail_at(named, s);
    }
    if (in.failed()) return in.error();

    if (version >= 2) {
        // Smallest variant track: name, type, interpolation, tension, (weight), key count.
        const std::uint32_t variant_count = in.count("variant track count", version >= 3 ? 15 : 11);
        for (std::uint32_t i = 0; i < variant_count && !in.failed(); ++i) {
            const std::string where = "variant track #" + std::to_string(i);
            std::string name = in.cstring(where + " name");
            const std::string named = where + " '" + name + "'";
            const std::uint8_t type_id = in.u8(named + " value type");
            const std::uint8_t interp = in.u8(named + " interpolation");
            const float tension = in.finite_f32(named + " spline tension");
            float weight = 1.0f;
            if (version >= 3) weight = in.finite_f32(named + " weight");
            if (in.failed()) break;
            const std::size_t type_index = value_index_of(type_id);
            if (type_index == npos) {
                in.fail(named + ": value type " + std::to_string(type_id) + " (" + urho_type_name(type_id) +
                        ") has no anim equivalent");
                break;
            }
            if (interp > 3) {
                in.fail(named + ": unknown interpolation " + std::to_string(interp) + " (0..3 are defined)");
                break;
            }
            const interpolation mode = interpolation_from_urho(interp);
            const bool tangents = mode == interpolation::cubic;
            const std::size_t value_bytes = min_value_bytes(type_index);
            const std::uint32_t keys = in.count(named + " key count", 4 + value_bytes * (tangents ? 3 : 1));
            if (in.failed()) break;
            if (a.find_variant_track(name)) {
                in.fail(named + ": a variant track of that name already exists");
                break;
            }
            auto added = a.add_variant_track(name, type_index, mode);
            if (!added) return fail_at(named, added.error());
            auto& track = **added;
            if (auto s = track.set_tension(tension); !s) return fail_at(named, s);
            if (auto s = track.set_weight(weight); !s) return fail_at(named, s);
            std::vector<float> times(keys);
            std::vector<typename ValueTypes::variant> values(keys);
            for (std::uint32_t k = 0; k < keys; ++k) {
                times[k] = in.finite_f32("time");
                values[k] = read_value<typename ValueTypes::variant>(in, type_index, "value");
                if (in.failed()) {
                    in.add_context(named + " key #" + std::to_string(k));
                    break;
                }
            }
            if (in.failed()) break;
            std::vector<typename ValueTypes::variant> in_tangents, out_tangents;
            if (tangents) {
                // The tangents follow all keys, in and out per key.
                in_tangents.resize(keys);
                out_tangents.resize(keys);
                for (std::uint32_t k = 0; k < keys; ++k) {
                    in_tangents[k] = read_value<typename ValueTypes::variant>(in, type_index, "in-tangent");
                    out_tangents[k] = read_value<typename ValueTypes::variant>(in, type_index, "out-tangent");
                    if (in.failed()) {
                        in.add_context(named + " key #" + std::to_string(k));
                        break;
                    }
                }
                if (in.failed()) break;
            }
            // The bulk path sorts once: keys in any order cost O(n log n) (docs/io.md).
            if (auto s = track.set_keys(times, values, in_tangents, out_tangents); !s) return fail_at(named, s);
        }
        if (in.failed()) return in.error();
    }

    // anim's own extension (docs/io.md): per-channel weights and triggers. Engines that
    // read only the rbfx layout stop before it.
    if (in.remaining() == 0) return anim_ptr;
    char ext[4] = {};
    in.read_bytes(ext, 4, "extension id");
    if (std::string_view(ext, 4) != ani_extension_id) {
        in.fail("unexpected " + std::to_string(in.remaining() + 4) + " bytes after the last track");
        return in.error();
    }
    const std::uint32_t ext_version = in.u32("extension version");
    if (!in.failed() && ext_version != ani_extension_version) {
        in.fail("unknown extension version " + std::to_string(ext_version) + " (this reader knows 1)");
        return in.error();
    }
    const std::uint32_t weight_count = in.count("channel weight record count", 16);
    for (std::uint32_t i = 0; i < weight_count && !in.failed(); ++i) {
        const std::string where = "channel weight record #" + std::to_string(i);
        const std::uint32_t track_index = in.u32(where + " track index");
        const float wp = in.finite_f32(where + " position weight");
        const float wr = in.finite_f32(where + " rotation weight");
        const float ws = in.finite_f32(where + " scale weight");
        if (in.failed()) break;
        if (track_index >= tracks_by_index.size()) {
            in.fail(where + ": track index " + std::to_string(track_index) + " but the file has " +
                    std::to_string(tracks_by_index.size()) + " transform tracks");
            break;
        }
        transform_track& t = *tracks_by_index[track_index];
        for (auto [c, w] :
             {std::pair{channel::position, wp}, std::pair{channel::rotation, wr}, std::pair{channel::scale, ws}})
            if (auto s = t.set_weight(c, w); !s) return fail_at(where, s);
    }
    const std::uint32_t trigger_count = in.count("trigger count", 6);
    std::vector<typename basic_animation<ValueTypes>::trigger_type> triggers;
    triggers.reserve(trigger_count);  // fits in the rest of the file (in.count)
    for (std::uint32_t i = 0; i < trigger_count && !in.failed(); ++i) {
        const std::string where = "trigger #" + std::to_string(i);
        const float time = in.finite_f32(where + " time");
        const std::uint8_t type_id = in.u8(where + " value type");
        if (in.failed()) break;
        const std::size_t type_index = value_index_of(type_id);
        if (type_index == npos) {
            in.fail(where + ": value type " + std::to_string(type_id) + " (" + urho_type_name(type_id) +
                    ") has no anim equivalent");
            break;
        }
        auto payload = read_value<typename ValueTypes::variant>(in, type_index, where + " payload");
        if (in.failed()) break;
        triggers.push_back({time, std::move(payload)});
    }
    if (in.failed()) return in.error();
    // Sorted once however the file orders them (docs/io.md).
    if (auto s = a.add_triggers(std::move(triggers)); !s) return fail_at("triggers", s);
    if (in.remaining() != 0) {
        in.fail("unexpected " + std::to_string(in.remaining()) + " bytes after the extension block");
        return in.error();
    }
    return anim_ptr;
}

}  // namespace detail

template <class ValueTypes>
result<std::vector<std::byte>> write_ani(const basic_animation<ValueTypes>& a, ani_version version) {
    // The format's value types are the default list's (docs/io.md, ".ani"); a template only
    // so that nothing is instantiated until used (docs/benchmarks.md, "Compile time").
    static_assert(std::is_same_v<ValueTypes, default_value_types>,
                  ".ani files are read and written with default_value_types");
    const auto v = static_cast<std::uint32_t>(version);
    if (v < 1 || v > 3) return status{errc::invalid_argument, "write_ani: unknown version " + std::to_string(v)};
    const std::string who = "write_ani('" + a.name() + "')";
    detail::byte_writer out;
    if (version == ani_version::urho3d) {
        out.raw("UANI");
    } else {
        out.raw("UAN2");
        out.u32(v);
    }
    out.cstring(a.name());
    out.f32(a.length());

    struct weight_record {
        std::uint32_t index;
        float p, r, s;
    };
    std::vector<weight_record> weight_records;
    out.u32(static_cast<std::uint32_t>(a.transform_tracks().size()));
    std::uint32_t index = 0;
    for (const transform_track& t : a.transform_tracks()) {
        const std::string where = who + ": transform track '" + t.name() + "'";
        const auto mask = static_cast<std::uint8_t>(t.channels());
        // One time per key for all channels: the channels in the mask must share their times.
        std::span<const float> times;
        bool first = true;
        for (channel c : {channel::position, channel::rotation, channel::scale}) {
            if (!has_channel(t.channels(), c)) continue;
            if (t.mode(c) != interpolation::linear)
                return status{errc::invalid_argument, where + " uses " + std::string(to_string(t.mode(c))) +
                                                          " interpolation; .ani transform tracks are always linear"};
            if (first)
                times = t.times(c), first = false;
            else if (!std::equal(times.begin(), times.end(), t.times(c).begin(), t.times(c).end()))
                return status{errc::invalid_argument,
                              where + ": its channels have different key times; .ani stores one time per key"};
        }
        out.cstring(t.name());
        out.u8(mask);
        const float wp = t.weight(channel::position), wr = t.weight(channel::rotation), ws = t.weight(channel::scale);
        const bool uniform = wp == wr && wr == ws;
        if (version == ani_version::rbfx_track_weights) out.f32(uniform ? wp : 1.0f);
        if (!(uniform && (version == ani_version::rbfx_track_weights || wp == 1.0f)))
            weight_records.push_back({index, wp, wr, ws});
        out.u32(static_cast<std::uint32_t>(times.size()));
        for (std::size_t k = 0; k < times.size(); ++k) {
            out.f32(times[k]);
            if (mask & 1) detail::write_vec3(out, t.positions()[k]);
            if (mask & 2) detail::write_quat(out, t.rotations()[k]);
            if (mask & 4) detail::write_vec3(out, t.scales()[k]);
        }
        ++index;
    }

    if (version == ani_version::urho3d) {
        if (!a.variant_tracks().empty())
            return status{errc::invalid_argument, who + ": variant track '" + a.variant_tracks().front().name() +
                                                      "' needs version rbfx_variant_tracks or later"};
    } else {
        out.u32(static_cast<std::uint32_t>(a.variant_tracks().size()));
        for (const auto& t : a.variant_tracks()) {
            const std::string where = who + ": variant track '" + t.name() + "'";
            if (t.weight() != 1.0f && version != ani_version::rbfx_track_weights)
                return status{errc::invalid_argument, where + " has weight " + std::to_string(t.weight()) +
                                                          "; weights need version rbfx_track_weights"};
            const auto first = t.size() ? t.value(0) : typename basic_animation<ValueTypes>::value_type{};
            const std::uint8_t type_id =
                detail::urho_type_of_value(t.size() ? first : typename basic_animation<ValueTypes>::value_type{});
            if (t.size() && type_id == 0)
                return status{errc::invalid_argument, where + ": type " + t.type_name() + " has no .ani equivalent"};
            // An empty track has no value to take the type from; the type index decides.
            std::uint8_t stored_type = type_id;
            if (!t.size()) {
                typename basic_animation<ValueTypes>::value_type probe;
                [&]<std::size_t... I>(std::index_sequence<I...>) {
                    ((I == t.type_index() ? (void)probe.template emplace<I>() : (void)0), ...);
                }
                (std::make_index_sequence<default_value_types::size>{});
                stored_type = detail::urho_type_of_value(probe);
            }
            out.cstring(t.name());
            out.u8(stored_type);
            out.u8(detail::interpolation_to_urho(t.mode()));
            out.f32(t.tension());
            if (version == ani_version::rbfx_track_weights) out.f32(t.weight());
            out.u32(static_cast<std::uint32_t>(t.size()));
            for (std::size_t k = 0; k < t.size(); ++k) {
                out.f32(t.times()[k]);
                detail::write_value(out, t.value(k));
            }
            // Cubic tracks: the tangents follow all keys, in and out per key (zero when the
            // keys were added without tangents, as sampling treats them).
            if (t.mode() == interpolation::cubic)
                for (std::size_t k = 0; k < t.size(); ++k) {
                    detail::write_value(out, t.in_tangent(k));
                    detail::write_value(out, t.out_tangent(k));
                }
        }
    }

    if (!weight_records.empty() || !a.triggers().empty()) {
        out.raw(detail::ani_extension_id);
        out.u32(detail::ani_extension_version);
        out.u32(static_cast<std::uint32_t>(weight_records.size()));
        for (const auto& r : weight_records) out.u32(r.index), out.f32(r.p), out.f32(r.r), out.f32(r.s);
        out.u32(static_cast<std::uint32_t>(a.triggers().size()));
        for (const auto& tr : a.triggers()) {
            const std::uint8_t type_id = detail::urho_type_of_value(tr.payload);
            if (type_id == 0)
                return status{errc::invalid_argument, who + ": a trigger at time " + std::to_string(tr.time) +
                                                          " has a payload type with no .ani equivalent"};
            out.f32(tr.time);
            out.u8(type_id);
            detail::write_value(out, tr.payload);
        }
    }
    return std::move(out.bytes());
}

}  // namespace anim::io
#endif

#ifdef ANIM_DEFAULT_INSTANTIATION
namespace anim::io {
namespace detail {
ANIM_DEFAULT_INSTANTIATION result<std::shared_ptr<animation>> parse_ani<default_value_types>(std::span<const std::byte>,
                                                                                             std::string_view);
}  // namespace detail
ANIM_DEFAULT_INSTANTIATION result<std::vector<std::byte>> write_ani<default_value_types>(const animation&, ani_version);
}  // namespace anim::io
#endif
