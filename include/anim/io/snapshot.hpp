// SPDX-License-Identifier: MIT
#pragma once
// Snapshots of a controller's whole state: every instance with every parameter field, in a
// compact binary form and a readable text form, both restoring bit for bit. Animations are
// stored by name and found again through a resolver the caller supplies. Layouts, versioning
// and error rules: docs/controller.md, "Snapshots".
//
//   auto bytes = anim::save_snapshot(controller, anim::snapshot_format::binary);
//   anim::status s = anim::load_snapshot(other, *bytes, [&](const std::string& name) { return library.find(name); });

#include <anim/core/config.hpp>
#include <anim/controller/replace_animations.hpp>
#include <anim/core/status.hpp>
#include <anim/parameters/animation_parameters.hpp>
#include <anim/parameters/blend_mode.hpp>
#include <anim/parameters/bone_mask.hpp>
#include <anim/policies/root_motion.hpp>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

namespace anim {

enum class snapshot_format : std::uint8_t {
    binary,  ///< little-endian fixed-width fields, floats as IEEE-754 bits
    text,    ///< one instance per line, key=value, shortest round-trip decimal numbers
};

/// The format version written (docs/controller.md, "Versioning"). Readers also read versions
/// 1 (its text form has no end line), 2 (without bone masks and synchronised playback) and 3
/// (without the controller's own state).
inline constexpr std::uint16_t snapshot_version = 4;
/// The first version whose records carry a bone mask (docs/masks.md, "Snapshots") and the
/// synchronised-playback fields (docs/sync.md).
inline constexpr std::uint16_t snapshot_mask_version = 3;
/// The first version that can carry the controller's own state (snapshot_controller_state).
inline constexpr std::uint16_t snapshot_controller_state_version = 4;
/// The oldest version the readers read.
inline constexpr std::uint16_t snapshot_oldest_version = 1;
/// First bytes of a binary snapshot.
inline constexpr std::string_view snapshot_binary_magic{"ANIMSNAP", 8};
/// First word of a text snapshot.
inline constexpr std::string_view snapshot_text_magic{"anim-snapshot"};
/// The line that ends a text snapshot from version 2 on: a cut file misses it.
inline constexpr std::string_view snapshot_text_end{"end"};

/// What a snapshot keeps of the controller besides its instances (version 4 on;
/// docs/controller.md, "Controller state"): the layer masks, the root-motion settings and the
/// pinned sync leaders. save_snapshot stores it and load_snapshot restores it; the writers
/// and readers of instance lists alone leave it out.
struct snapshot_controller_state {
    struct layer_mask_entry {
        unsigned layer = 0;
        bone_mask mask;
        friend bool operator==(const layer_mask_entry&, const layer_mask_entry&) = default;
    };
    struct sync_leader_entry {
        std::string group;
        std::size_t instance = 0;  ///< the leader's position in the instance list
        friend bool operator==(const sync_leader_entry&, const sync_leader_entry&) = default;
    };
    std::vector<layer_mask_entry> layer_masks;  ///< ascending layers, each once
    bool has_root_motion = false;
    root_motion_settings root_motion;             ///< meaningful when has_root_motion
    std::vector<sync_leader_entry> sync_leaders;  ///< ascending group names, each once

    friend bool operator==(const snapshot_controller_state& a, const snapshot_controller_state& b) {
        const bool same_root_motion =
            a.has_root_motion == b.has_root_motion &&
            (!a.has_root_motion ||
             (a.root_motion.bone == b.root_motion.bone && a.root_motion.mode == b.root_motion.mode &&
              a.root_motion.keep_root_in_place == b.root_motion.keep_root_in_place &&
              a.root_motion.up == b.root_motion.up));
        return same_root_motion && a.layer_masks == b.layer_masks && a.sync_leaders == b.sync_leaders;
    }
};

namespace detail {

/// Fields of one record after decoding, before the animation is resolved.
struct snapshot_record {
    std::string animation;
    std::uint64_t instance_index = 0;
    std::uint64_t layer = 0;
    std::uint8_t blend = 0;
    bool looped = false, remove_on_completion = true, remove_on_zero_weight = true;
    std::string start_bone;
    double time = 0.0;
    float time_min = 0.0f, time_max = 0.0f, speed = 1.0f, weight = 1.0f, target_weight = 1.0f,
          target_weight_delay = 0.0f, auto_fade_out_time = 0.0f;
    // --- version 3: the instance's bone mask (docs/masks.md, "Snapshots") ------------------
    bool has_mask = false;
    bone_mask mask;
    // --- end of version 3 ------------------------------------------------------------------
    // --- version 3: synchronised playback (docs/sync.md) -------------------------------------
    bool ping_pong = false, ping_pong_reversed = false;
    std::string sync_group;
    // --- end of version 3 ----------------------------------------------------------------
};

template <class Parameters>
snapshot_record to_record(const Parameters& p) {
    snapshot_record r;
    r.animation = p.animation()->name();
    r.instance_index = p.instance_index;
    r.layer = p.layer;
    r.blend = static_cast<std::uint8_t>(p.blend_mode);
    r.looped = p.looped;
    r.remove_on_completion = p.remove_on_completion;
    r.remove_on_zero_weight = p.remove_on_zero_weight;
    r.start_bone = p.start_bone;
    r.time = p.get_time_precise();
    r.time_min = p.time_min();
    r.time_max = p.time_max();
    r.speed = p.speed;
    r.weight = p.weight;
    r.target_weight = p.target_weight;
    r.target_weight_delay = p.target_weight_delay;
    r.auto_fade_out_time = p.auto_fade_out_time;
    // version 3
    r.has_mask = static_cast<bool>(p.mask);
    if (r.has_mask) r.mask = *p.mask;
    r.ping_pong = p.ping_pong;  // version 3
    r.ping_pong_reversed = p.ping_pong_reversed;
    r.sync_group = p.sync_group;
    return r;
}

/// The value checks both readers apply; the message says which field and why.
ANIM_COMPILED_INLINE status check_record(const snapshot_record& r);

/// The checks both readers and both writers apply to the controller state, against the
/// instance list it comes with: `groups[i]` is instance i's sync group.
template <class GroupOf>
status check_controller_state(const snapshot_controller_state& st, std::size_t instance_count, GroupOf group_of) {
    for (std::size_t i = 0; i < st.layer_masks.size(); ++i) {
        const auto& e = st.layer_masks[i];
        const std::string who = "layer mask of layer " + std::to_string(e.layer) + ": ";
        if (i > 0 && st.layer_masks[i - 1].layer >= e.layer)
            return {errc::invalid_argument, who + "layers must ascend, each once"};
        if (auto s = e.mask.validate(); !s) return {s.code(), who + s.message()};
    }
    if (st.has_root_motion) {
        const auto bits = static_cast<unsigned>(st.root_motion.mode);
        constexpr auto known = static_cast<unsigned>(root_motion_mode::full_translation | root_motion_mode::yaw |
                                                     root_motion_mode::full_rotation);
        if (bits == 0 || (bits & ~known) != 0)
            return {errc::invalid_argument,
                    "root motion: mode " + std::to_string(bits) + " extracts nothing or has unknown bits"};
        const glm::vec3 up = st.root_motion.up;
        if (!std::isfinite(up.x) || !std::isfinite(up.y) || !std::isfinite(up.z))
            return {errc::non_finite, "root motion: the up axis is not finite"};
        if (up == glm::vec3(0.0f)) return {errc::invalid_argument, "root motion: the up axis is zero"};
        // As a controller holds it (set_root_motion normalises): what is restored is what is stored.
        const float length = std::sqrt(up.x * up.x + up.y * up.y + up.z * up.z);
        if (!(std::fabs(length - 1.0f) <= 1e-6f))
            return {errc::invalid_argument,
                    "root motion: the up axis has length " + std::to_string(length) + ", not 1 (within 1e-6)"};
    }
    for (std::size_t i = 0; i < st.sync_leaders.size(); ++i) {
        const auto& e = st.sync_leaders[i];
        const std::string who = "sync leader of group '" + e.group + "': ";
        if (e.group.empty()) return {errc::invalid_argument, "sync leader: the group name is empty"};
        if (i > 0 && !(st.sync_leaders[i - 1].group < e.group))
            return {errc::invalid_argument, who + "groups must ascend by name, each once"};
        if (e.instance >= instance_count)
            return {errc::out_of_range, who + "instance " + std::to_string(e.instance) + " is not in the list of " +
                                            std::to_string(instance_count) + " instances"};
        if (group_of(e.instance) != e.group)
            return {errc::invalid_argument, who + "instance " + std::to_string(e.instance) + " is in sync group '" +
                                                std::string(group_of(e.instance)) + "'"};
    }
    return {};
}

template <class Resolver>
using resolved_animation_t =
    typename std::remove_cvref_t<std::invoke_result_t<Resolver&, const std::string&>>::element_type;

/// Turns checked records into parameters: resolves every name and rejects repeated
/// (animation, instance index) pairs. `where(i)` names record i's position in the input.
template <class Animation, class Resolver, class Where>
result<std::vector<basic_animation_parameters<Animation>>> build_parameters(const std::vector<snapshot_record>& records,
                                                                            Resolver& resolve, Where where) {
    using parameters = basic_animation_parameters<Animation>;
    std::vector<parameters> out;
    out.reserve(records.size());
    for (std::size_t i = 0; i < records.size(); ++i) {
        const snapshot_record& r = records[i];
        std::shared_ptr<const Animation> animation = resolve(r.animation);
        if (!animation) return status{errc::invalid_argument, where(i) + "unknown animation '" + r.animation + "'"};
        parameters p(std::move(animation));
        p.instance_index = static_cast<std::size_t>(r.instance_index);
        p.layer = static_cast<unsigned>(r.layer);
        p.blend_mode = static_cast<anim::blend_mode>(r.blend);
        p.looped = r.looped;
        p.remove_on_completion = r.remove_on_completion;
        p.remove_on_zero_weight = r.remove_on_zero_weight;
        p.start_bone = r.start_bone;
        p.set_time_range(r.time_min, r.time_max);
        p.set_time_precise(r.time);
        p.speed = r.speed;
        p.weight = r.weight;
        p.target_weight = r.target_weight;
        p.target_weight_delay = r.target_weight_delay;
        p.auto_fade_out_time = r.auto_fade_out_time;
        if (r.has_mask) p.set_mask(r.mask);  // version 3; validate() checks its weights
        p.ping_pong = r.ping_pong;           // version 3
        p.ping_pong_reversed = r.ping_pong_reversed;
        p.sync_group = r.sync_group;
        if (auto s = p.validate(); !s) return status{s.code(), where(i) + s.message()};
        out.push_back(std::move(p));
    }
    std::vector<instance_key<Animation>> keys;
    keys.reserve(out.size());
    for (std::size_t i = 0; i < out.size(); ++i) keys.push_back({out[i].animation().get(), out[i].instance_index, i});
    std::sort(keys.begin(), keys.end());
    std::size_t repeat = out.size();
    for (std::size_t k = 1; k < keys.size(); ++k)
        if (keys[k].same_instance(keys[k - 1])) repeat = std::min(repeat, keys[k].position);
    if (repeat != out.size())
        return status{errc::invalid_argument, where(repeat) + "animation '" + records[repeat].animation +
                                                  "' instance_index " + std::to_string(out[repeat].instance_index) +
                                                  " appears twice"};
    return out;
}

/// What a reader would reject, refused before anything is written: invalid fields, and two
/// different animations under one name (a snapshot names animations, so the reader would
/// resolve both to one and find its instance twice, or restore another state).
template <class Parameters>
status check_writable(std::span<const Parameters> instances, const char* who) {
    const auto prefix = [who](std::size_t i) { return std::string(who) + ": instance " + std::to_string(i) + ": "; };
    for (std::size_t i = 0; i < instances.size(); ++i) {
        if (auto s = instances[i].validate(); !s) return {s.code(), prefix(i) + s.message()};
        if (auto s = check_record(to_record(instances[i])); !s) return {s.code(), prefix(i) + s.message()};
    }
    // Sorted by name, then position: a name's instances are neighbours, the first one first.
    std::vector<std::size_t> by_name(instances.size());
    for (std::size_t i = 0; i < by_name.size(); ++i) by_name[i] = i;
    const auto name = [&](std::size_t i) -> const std::string& { return instances[i].animation()->name(); };
    std::sort(by_name.begin(), by_name.end(), [&](std::size_t a, std::size_t b) {
        const int c = name(a).compare(name(b));
        return c != 0 ? c < 0 : a < b;
    });
    std::size_t clash = instances.size(), first = 0;
    for (std::size_t k = 1, run = 0; k < by_name.size(); ++k) {
        if (name(by_name[k]) != name(by_name[run])) {
            run = k;
            continue;
        }
        if (instances[by_name[k]].animation() != instances[by_name[run]].animation() && by_name[k] < clash) {
            clash = by_name[k];
            first = by_name[run];
        }
    }
    if (clash != instances.size())
        return {errc::invalid_argument, prefix(clash) + "animation '" + name(clash) +
                                            "' is not the animation of that name at instance " + std::to_string(first) +
                                            "; a snapshot stores animations by name, so different animations "
                                            "need different names"};
    return {};
}

ANIM_COMPILED_INLINE status unknown_snapshot_format();

inline bool known_version(std::uint64_t version) noexcept {
    return version >= snapshot_oldest_version && version <= snapshot_version;
}
ANIM_COMPILED_INLINE std::string unsupported_version(std::uint64_t version);

// --- binary -------------------------------------------------------------------------------

/// Bytes of one record without its two strings.
inline constexpr std::size_t binary_record_fixed_size = 4 + 8 + 4 + 1 + 1 + 4 + 8 + 7 * 4;
inline constexpr std::size_t binary_header_size = 8 + 2 + 4;

class binary_writer {
public:
    void bytes(std::string_view s) { out_.append(s); }
    void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
    void u16(std::uint16_t v) { little_endian(v, 2); }
    void u32(std::uint32_t v) { little_endian(v, 4); }
    void u64(std::uint64_t v) { little_endian(v, 8); }
    void f32(float v) { u32(std::bit_cast<std::uint32_t>(v)); }
    void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
    void str(std::string_view s) {
        u32(static_cast<std::uint32_t>(s.size()));
        bytes(s);
    }
    std::string take() { return std::move(out_); }

private:
    void little_endian(std::uint64_t v, int count) {
        for (int i = 0; i < count; ++i) out_.push_back(static_cast<char>(static_cast<std::uint8_t>(v >> (8 * i))));
    }
    std::string out_;
};

/// Bounds-checked little-endian reads; the first failure sticks and keeps its byte offset.
class binary_reader {
public:
    explicit binary_reader(std::string_view data) : data_(data) {}

    std::size_t offset() const noexcept { return at_; }
    std::size_t remaining() const noexcept { return data_.size() - at_; }
    bool ok() const noexcept { return error_.ok(); }
    const status& error() const noexcept { return error_; }

    void fail(std::size_t offset, errc code, const std::string& what) {
        if (error_.ok()) error_ = {code, "binary snapshot: byte " + std::to_string(offset) + ": " + what};
    }
    bool need(std::size_t n, const char* what) {
        if (!ok()) return false;
        if (remaining() >= n) return true;
        fail(at_, errc::parse_error,
             std::string("truncated: ") + what + " needs " + std::to_string(n) + " bytes, " +
                 std::to_string(remaining()) + " left");
        return false;
    }
    std::uint64_t uint(int count, const char* what) {
        if (!need(static_cast<std::size_t>(count), what)) return 0;
        std::uint64_t v = 0;
        for (int i = 0; i < count; ++i)
            v |= static_cast<std::uint64_t>(static_cast<std::uint8_t>(data_[at_ + static_cast<std::size_t>(i)]))
                 << (8 * i);
        at_ += static_cast<std::size_t>(count);
        return v;
    }
    /// A u8 that must be 0 or 1; a non-empty `who` starts the message ("instance 3").
    bool flag(const char* what, const std::string& who = {}) {
        const std::size_t at = at_;
        const std::uint64_t v = uint(1, what);
        if (ok() && v > 1)
            fail(at, errc::invalid_argument,
                 (who.empty() ? std::string() : who + ": ") + what + " " + std::to_string(v) + " is not 0 or 1");
        return v == 1;
    }
    float f32(const char* what) { return std::bit_cast<float>(static_cast<std::uint32_t>(uint(4, what))); }
    double f64(const char* what) { return std::bit_cast<double>(uint(8, what)); }
    std::string str(const char* what) {
        const std::size_t at = at_;
        const std::uint64_t size = uint(4, what);
        if (!ok()) return {};
        if (size > remaining()) {
            fail(at, errc::parse_error,
                 std::string("truncated: ") + what + " of " + std::to_string(size) + " bytes, " +
                     std::to_string(remaining()) + " left");
            return {};
        }
        std::string s(data_.substr(at_, static_cast<std::size_t>(size)));
        at_ += static_cast<std::size_t>(size);
        return s;
    }

private:
    std::string_view data_;
    std::size_t at_ = 0;
    status error_;
};

/// A bone mask: f32 default weight, u32 entry count, per entry str bone, f32 weight, u8
/// subtree (docs/controller.md, "Binary form").
ANIM_COMPILED_INLINE status write_binary_mask(binary_writer& w, const bone_mask& mask, const char* who);
/// Reads what write_binary_mask wrote; `who` starts the messages ("instance 3").
ANIM_COMPILED_INLINE void read_binary_mask(binary_reader& in, bone_mask& out, const std::string& who);

// --- version 4: the controller state block (docs/controller.md, "Controller state") --------
// u8 flag (0: none stored, 1: stored); then u32 layer mask count and per mask u32 layer and the
// mask; u8 root motion flag and for 1: str bone, u8 mode, u8 keep_root_in_place, f32 up x y z;
// u32 sync leader count and per leader str group, u32 instance position.
ANIM_COMPILED_INLINE status write_binary_state(binary_writer& w, const snapshot_controller_state* st, const char* who);
/// Reads the block; `stored` says whether the writer stored a state.
ANIM_COMPILED_INLINE void read_binary_state(binary_reader& in, snapshot_controller_state& st, bool& stored);
// --- end of version 4 ------------------------------------------------------------------------

// --- text ---------------------------------------------------------------------------------

ANIM_COMPILED_INLINE void append_quoted(std::string& out, std::string_view s);

/// Shortest decimal that reads back to the same bits (std::to_chars: locale-independent).
template <class Float>
void append_number(std::string& out, Float v) {
    char buffer[64];
    const auto r = std::to_chars(buffer, buffer + sizeof buffer, v);
    out.append(buffer, r.ptr);
}

/// A mask value: the default weight, then `;S"bone"=w` / `;B"bone"=w` per entry.
ANIM_COMPILED_INLINE void append_mask(std::string& out, const bone_mask& mask);

// --- version 4: the controller state lines (docs/controller.md, "Controller state") --------
inline constexpr std::pair<root_motion_mode, const char*> root_motion_mode_names[] = {
    {root_motion_mode::ground_translation, "ground_translation"},
    {root_motion_mode::vertical_translation, "vertical_translation"},
    {root_motion_mode::yaw, "yaw"},
    {root_motion_mode::full_rotation, "full_rotation"}};

/// `controller layer_masks=M root_motion=B sync_leaders=S`, then the M + (B ? 1 : 0) + S lines.
ANIM_COMPILED_INLINE void append_text_state(std::string& out, const snapshot_controller_state& st);
// --- end of version 4 ------------------------------------------------------------------------

inline constexpr const char* text_keys[] = {"animation", "instance_index", "layer", "blend_mode", "start_bone",
                                            "looped", "remove_on_completion", "remove_on_zero_weight", "time",
                                            "time_min", "time_max", "speed", "weight", "target_weight",
                                            "target_weight_delay", "auto_fade_out_time",
                                            // version 3 on (docs/masks.md, docs/sync.md)
                                            "mask", "ping_pong", "ping_pong_reversed", "sync_group"};
/// Keys of versions 1 and 2: the first sixteen.
inline constexpr std::size_t text_key_count_v2 = 16;
inline constexpr std::size_t text_key_count = sizeof text_keys / sizeof text_keys[0];

/// Reads one line of the text form; errors name the line and column (both from 1).
class text_line_reader {
public:
    text_line_reader(std::string_view line, std::size_t line_number) : line_(line), number_(line_number) {}

    bool ok() const noexcept { return error_.ok(); }
    const status& error() const noexcept { return error_; }
    bool at_end() const noexcept { return at_ == line_.size(); }
    std::size_t column() const noexcept { return at_ + 1; }

    void fail(std::size_t column, errc code, const std::string& what) {
        if (error_.ok())
            error_ = {code, "text snapshot: line " + std::to_string(number_) + ", column " + std::to_string(column) +
                                ": " + what};
    }
    void fail(errc code, const std::string& what) { fail(column(), code, what); }

    /// Skips at least one blank unless the line ends here.
    bool separator() {
        if (at_end()) return true;
        if (line_[at_] != ' ' && line_[at_] != '\t') return fail(errc::parse_error, "expected a space"), false;
        while (!at_end() && (line_[at_] == ' ' || line_[at_] == '\t')) ++at_;
        return true;
    }
    std::string_view word() {
        const std::size_t from = at_;
        while (!at_end() && line_[at_] != ' ' && line_[at_] != '\t' && line_[at_] != '=') ++at_;
        return line_.substr(from, at_ - from);
    }
    bool expect(char c) {
        if (!at_end() && line_[at_] == c) return ++at_, true;
        fail(errc::parse_error, std::string("expected '") + c + "'");
        return false;
    }
    bool quoted(std::string& out) {
        if (!expect('"')) return false;
        out.clear();
        while (!at_end()) {
            const char c = line_[at_++];
            if (c == '"') return true;
            if (c != '\\') {
                out.push_back(c);
                continue;
            }
            if (at_end()) break;
            const char e = line_[at_++];
            if (e == '"' || e == '\\')
                out.push_back(e);
            else if (e == 'n')
                out.push_back('\n');
            else if (e == 't')
                out.push_back('\t');
            else if (e == 'x') {
                unsigned value = 0;
                for (int k = 0; k < 2; ++k) {
                    const int digit = at_end() ? -1 : hex_digit(line_[at_]);
                    if (digit < 0) return fail(errc::parse_error, "\\x needs two hex digits"), false;
                    value = value * 16 + static_cast<unsigned>(digit);
                    ++at_;
                }
                out.push_back(static_cast<char>(value));
            } else {
                return fail(at_ - 1, errc::parse_error, std::string("unknown escape '\\") + e + "'"), false;
            }
        }
        fail(errc::parse_error, "unterminated string");
        return false;
    }
    bool unsigned_number(std::uint64_t& out) {
        const std::string_view w = value_word();
        const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
        if (w.empty() || r.ec != std::errc{} || r.ptr != w.data() + w.size())
            return fail(column() - w.size(), errc::parse_error,
                        "expected an unsigned integer, found '" + std::string(w) + "'"),
                   false;
        return true;
    }
    template <class Float>
    bool number(Float& out) {
        const std::string_view w = value_word();
        const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
        if (!w.empty() && r.ec == std::errc::result_out_of_range && r.ptr == w.data() + w.size())
            return fail(column() - w.size(), errc::out_of_range, "'" + std::string(w) + "' is out of range"), false;
        if (w.empty() || r.ec != std::errc{} || r.ptr != w.data() + w.size())
            return fail(column() - w.size(), errc::parse_error, "expected a number, found '" + std::string(w) + "'"),
                   false;
        return true;
    }
    bool boolean(bool& out) {
        const std::string_view w = value_word();
        if (w == "true") return out = true, true;
        if (w == "false") return out = false, true;
        return fail(column() - w.size(), errc::parse_error, "expected true or false, found '" + std::string(w) + "'"),
               false;
    }
    bool blend(std::uint8_t& out) {
        const std::string_view w = value_word();
        if (w == "lerp") return out = 0, true;
        if (w == "additive") return out = 1, true;
        return fail(column() - w.size(), errc::invalid_argument,
                    "blend_mode must be lerp or additive, found '" + std::string(w) + "'"),
               false;
    }

    // --- version 3: the mask value, `none` or D;S"bone"=W;B"bone"=W... (docs/masks.md) ----
    bool mask(bool& has, bone_mask& out) {
        if (!at_end() && line_[at_] == 'n') {
            const std::string_view w = value_word();
            if (w != "none") return fail(column() - w.size(), errc::parse_error, "expected none or a mask"), false;
            return has = false, true;
        }
        has = true;
        float default_weight = 0.0f;
        if (!mask_number(default_weight)) return false;
        out = bone_mask(default_weight);
        while (!at_end() && line_[at_] == ';') {
            ++at_;
            const char kind = at_end() ? '\0' : line_[at_];
            if (kind != 'S' && kind != 'B')
                return fail(errc::parse_error, "expected S (subtree) or B (bone) in a mask entry"), false;
            ++at_;
            std::string bone;
            float weight = 0.0f;
            if (!quoted(bone) || !expect('=') || !mask_number(weight)) return false;
            if (kind == 'S')
                out.set_subtree(std::move(bone), weight);
            else
                out.set(std::move(bone), weight);
        }
        return true;
    }

    // --- version 4: the root motion mode (names joined by '|') and the up axis (x,y,z) -------
    bool mode(root_motion_mode& out) {
        const std::size_t from = at_;
        const std::string_view w = value_word();
        unsigned bits = 0;
        for (std::size_t start = 0; start <= w.size();) {
            const std::size_t bar = std::min(w.find('|', start), w.size());
            const std::string_view name = w.substr(start, bar - start);
            unsigned bit = 0;
            for (const auto& [m, known] : root_motion_mode_names)
                if (name == known) bit = static_cast<unsigned>(m);
            if (name == "full_translation") bit = static_cast<unsigned>(root_motion_mode::full_translation);
            if (bit == 0)
                return fail(from + start + 1, errc::invalid_argument,
                            "unknown root motion mode '" + std::string(name) + "'"),
                       false;
            bits |= bit;
            start = bar + 1;
        }
        out = static_cast<root_motion_mode>(bits);
        return true;
    }
    bool vec3(glm::vec3& out) {
        for (int c = 0; c < 3; ++c) {
            const std::size_t from = at_;
            while (!at_end() && line_[at_] != ' ' && line_[at_] != '\t' && line_[at_] != ',') ++at_;
            const std::string_view w = line_.substr(from, at_ - from);
            const auto r = std::from_chars(w.data(), w.data() + w.size(), out[c]);
            if (w.empty() || r.ec != std::errc{} || r.ptr != w.data() + w.size())
                return fail(from + 1, errc::parse_error, "expected a number, found '" + std::string(w) + "'"), false;
            if (c < 2 && !expect(',')) return false;
        }
        return true;
    }
    // --- end of version 4 --------------------------------------------------------------------

private:
    /// A number of a mask: up to the next ';' or blank.
    bool mask_number(float& out) {
        const std::size_t from = at_;
        while (!at_end() && line_[at_] != ' ' && line_[at_] != '\t' && line_[at_] != ';') ++at_;
        const std::string_view w = line_.substr(from, at_ - from);
        const auto r = std::from_chars(w.data(), w.data() + w.size(), out);
        if (w.empty() || r.ec != std::errc{} || r.ptr != w.data() + w.size())
            return fail(from + 1, errc::parse_error, "expected a mask weight, found '" + std::string(w) + "'"), false;
        return true;
    }
    // --- end of version 3 ------------------------------------------------------------------

    static int hex_digit(char c) noexcept {
        if (c >= '0' && c <= '9') return c - '0';
        if (c >= 'a' && c <= 'f') return c - 'a' + 10;
        if (c >= 'A' && c <= 'F') return c - 'A' + 10;
        return -1;
    }
    std::string_view value_word() {
        const std::size_t from = at_;
        while (!at_end() && line_[at_] != ' ' && line_[at_] != '\t') ++at_;
        return line_.substr(from, at_ - from);
    }

    std::string_view line_;
    std::size_t number_;
    std::size_t at_ = 0;
    status error_;
};

ANIM_COMPILED_INLINE bool parse_text_record(text_line_reader& in, snapshot_record& r, std::uint64_t version);

// --- version 4: the controller state lines -------------------------------------------------
/// `word key=value ...`: the line's first word must be `word`; every key of `names` once, in
/// any order; `value(k)` reads key k's value.
template <std::size_t N, class Value>
bool parse_text_line(text_line_reader& in, std::string_view word, const char* const (&names)[N], Value value) {
    if (in.word() != word) return in.fail(1, errc::parse_error, "expected a '" + std::string(word) + "' line"), false;
    if (!in.separator()) return false;
    bool seen[N] = {};
    while (in.ok() && !in.at_end()) {
        const std::size_t key_column = in.column();
        const std::string_view key = in.word();
        std::size_t k = 0;
        while (k < N && key != names[k]) ++k;
        if (k == N) return in.fail(key_column, errc::parse_error, "unknown key '" + std::string(key) + "'"), false;
        if (seen[k]) return in.fail(key_column, errc::parse_error, "key '" + std::string(key) + "' given twice"), false;
        seen[k] = true;
        if (!in.expect('=') || !value(k) || !in.separator()) return false;
    }
    for (std::size_t k = 0; k < N; ++k)
        if (!seen[k]) return in.fail(errc::parse_error, std::string("missing key '") + names[k] + "'"), false;
    return in.ok();
}

/// Reads the state lines after the instances: `next_line(line)` gives the next line and
/// `line_number()` its number. The first line was read already and starts with "controller".
template <class NextLine, class LineNumber>
status parse_text_state(std::string_view line, NextLine next_line, LineNumber line_number,
                        snapshot_controller_state& st) {
    std::uint64_t masks = 0, leaders = 0;
    bool root = false;
    {
        text_line_reader in(line, line_number());
        static constexpr const char* names[] = {"layer_masks", "root_motion", "sync_leaders"};
        if (!parse_text_line(in, "controller", names, [&](std::size_t k) {
                return k == 0 ? in.unsigned_number(masks) : k == 1 ? in.boolean(root) : in.unsigned_number(leaders);
            }))
            return in.error();
    }
    const auto missing = [&](const char* what) {
        return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number() + 1) +
                                             ": truncated: the " + what + " line is missing"};
    };
    for (std::uint64_t i = 0; i < masks; ++i) {
        if (!next_line(line)) return missing("layer_mask");
        text_line_reader in(line, line_number());
        static constexpr const char* names[] = {"layer", "mask"};
        std::uint64_t layer = 0;
        bool has = false;
        snapshot_controller_state::layer_mask_entry e;
        if (!parse_text_line(in, "layer_mask", names,
                             [&](std::size_t k) { return k == 0 ? in.unsigned_number(layer) : in.mask(has, e.mask); }))
            return in.error();
        if (!has || layer > std::numeric_limits<unsigned>::max())
            return status{errc::invalid_argument,
                          "text snapshot: line " + std::to_string(line_number()) +
                              ": a layer mask needs a layer that fits an unsigned int and a mask"};
        e.layer = static_cast<unsigned>(layer);
        st.layer_masks.push_back(std::move(e));
    }
    st.has_root_motion = root;
    if (root) {
        if (!next_line(line)) return missing("root_motion");
        text_line_reader in(line, line_number());
        static constexpr const char* names[] = {"bone", "mode", "keep_root_in_place", "up"};
        if (!parse_text_line(in, "root_motion", names, [&](std::size_t k) {
                switch (k) {
                case 0: return in.quoted(st.root_motion.bone);
                case 1: return in.mode(st.root_motion.mode);
                case 2: return in.boolean(st.root_motion.keep_root_in_place);
                default: return in.vec3(st.root_motion.up);
                }
            }))
            return in.error();
    }
    for (std::uint64_t i = 0; i < leaders; ++i) {
        if (!next_line(line)) return missing("sync_leader");
        text_line_reader in(line, line_number());
        static constexpr const char* names[] = {"group", "instance"};
        snapshot_controller_state::sync_leader_entry e;
        std::uint64_t instance = 0;
        if (!parse_text_line(in, "sync_leader", names,
                             [&](std::size_t k) { return k == 0 ? in.quoted(e.group) : in.unsigned_number(instance); }))
            return in.error();
        e.instance =
            static_cast<std::size_t>(std::min<std::uint64_t>(instance, std::numeric_limits<std::size_t>::max()));
        st.sync_leaders.push_back(std::move(e));
    }
    return {};
}
// --- end of version 4 ------------------------------------------------------------------------

}  // namespace detail

// --- writing ------------------------------------------------------------------------------

namespace detail {
template <class Parameters>
status check_writable_state(std::span<const Parameters> instances, const snapshot_controller_state* state,
                            const char* who) {
    if (!state) return {};
    const auto s = check_controller_state(*state, instances.size(),
                                          [&](std::size_t i) -> std::string_view { return instances[i].sync_group; });
    return s ? s : status{s.code(), std::string(who) + ": controller state: " + s.message()};
}

template <class Parameters>
result<std::string> write_binary(std::span<const Parameters> instances, const snapshot_controller_state* state) {
    if (auto s = detail::check_writable(instances, "write_snapshot_binary"); !s) return s;
    if (auto s = check_writable_state(instances, state, "write_snapshot_binary"); !s) return s;
    if (instances.size() > std::numeric_limits<std::uint32_t>::max())
        return status{errc::out_of_range, "write_snapshot_binary: too many instances"};
    detail::binary_writer w;
    w.bytes(snapshot_binary_magic);
    w.u16(snapshot_version);
    w.u32(static_cast<std::uint32_t>(instances.size()));
    for (const Parameters& p : instances) {
        const detail::snapshot_record r = detail::to_record(p);
        if (r.animation.size() > std::numeric_limits<std::uint32_t>::max() ||
            r.start_bone.size() > std::numeric_limits<std::uint32_t>::max() ||
            r.sync_group.size() > std::numeric_limits<std::uint32_t>::max())
            return status{errc::out_of_range, "write_snapshot_binary: a name is longer than 4 GiB"};
        w.str(r.animation);
        w.u64(r.instance_index);
        w.u32(static_cast<std::uint32_t>(r.layer));
        w.u8(static_cast<std::uint8_t>((r.looped ? 1u : 0u) | (r.remove_on_completion ? 2u : 0u) |
                                       (r.remove_on_zero_weight ? 4u : 0u) | (r.ping_pong ? 8u : 0u) |
                                       (r.ping_pong_reversed ? 16u : 0u)));
        w.u8(r.blend);
        w.str(r.start_bone);
        w.str(r.sync_group);  // version 3
        w.f64(r.time);
        for (float v :
             {r.time_min, r.time_max, r.speed, r.weight, r.target_weight, r.target_weight_delay, r.auto_fade_out_time})
            w.f32(v);
        // --- version 3: u8 has mask, then the mask (docs/masks.md, "Snapshots") -------------
        w.u8(r.has_mask ? 1 : 0);
        if (r.has_mask)
            if (auto s = detail::write_binary_mask(w, r.mask, "write_snapshot_binary"); !s) return s;
    }
    if (auto s = detail::write_binary_state(w, state, "write_snapshot_binary"); !s) return s;  // version 4
    return w.take();
}
}  // namespace detail

/// The binary form of `instances` (for example controller.get_all_animation_parameters()),
/// without the controller's own state.
/// Fails, naming the instance, on parameters a reader would reject (null animation,
/// non-finite fields, time outside its range).
template <class Parameters>
result<std::string> write_snapshot_binary(std::span<const Parameters> instances) {
    return detail::write_binary(instances, nullptr);
}
template <class Parameters>
result<std::string> write_snapshot_binary(const std::vector<Parameters>& instances) {
    return write_snapshot_binary(std::span<const Parameters>(instances));
}
/// The same with the controller's own state (what save_snapshot writes); the state is checked
/// against the instances (a sync leader's position and group) first.
template <class Parameters>
result<std::string> write_snapshot_binary(const std::vector<Parameters>& instances,
                                          const snapshot_controller_state& state) {
    return detail::write_binary(std::span<const Parameters>(instances), &state);
}

namespace detail {
template <class Parameters>
result<std::string> write_text(std::span<const Parameters> instances, const snapshot_controller_state* state) {
    if (auto s = detail::check_writable(instances, "write_snapshot_text"); !s) return s;
    if (auto s = check_writable_state(instances, state, "write_snapshot_text"); !s) return s;
    std::string out(snapshot_text_magic);
    out += " " + std::to_string(snapshot_version) + " instances=" + std::to_string(instances.size()) + "\n";
    for (const Parameters& p : instances) {
        const detail::snapshot_record r = detail::to_record(p);
        const auto key = [&](const char* name) {
            out.append(out.back() == '\n' ? "" : " ").append(name).push_back('=');
        };
        key("animation"), detail::append_quoted(out, r.animation);
        key("instance_index"), out += std::to_string(r.instance_index);
        key("layer"), out += std::to_string(r.layer);
        key("blend_mode"), out += to_string(static_cast<blend_mode>(r.blend));
        key("start_bone"), detail::append_quoted(out, r.start_bone);
        key("looped"), out += r.looped ? "true" : "false";
        key("remove_on_completion"), out += r.remove_on_completion ? "true" : "false";
        key("remove_on_zero_weight"), out += r.remove_on_zero_weight ? "true" : "false";
        key("time"), detail::append_number(out, r.time);
        key("time_min"), detail::append_number(out, r.time_min);
        key("time_max"), detail::append_number(out, r.time_max);
        key("speed"), detail::append_number(out, r.speed);
        key("weight"), detail::append_number(out, r.weight);
        key("target_weight"), detail::append_number(out, r.target_weight);
        key("target_weight_delay"), detail::append_number(out, r.target_weight_delay);
        key("auto_fade_out_time"), detail::append_number(out, r.auto_fade_out_time);
        // version 3: none, or the default weight then ;S"bone"=weight (subtree) / ;B"bone"=weight
        key("mask");
        if (!r.has_mask)
            out += "none";
        else
            detail::append_mask(out, r.mask);
        key("ping_pong"), out += r.ping_pong ? "true" : "false";  // version 3
        key("ping_pong_reversed"), out += r.ping_pong_reversed ? "true" : "false";
        key("sync_group"), detail::append_quoted(out, r.sync_group);
        out.push_back('\n');
    }
    if (state) detail::append_text_state(out, *state);  // version 4
    out.append(snapshot_text_end).push_back('\n');
    return out;
}
}  // namespace detail

/// The text form of `instances`: a header line, one line per instance, then the line `end`;
/// without the controller's own state.
template <class Parameters>
result<std::string> write_snapshot_text(std::span<const Parameters> instances) {
    return detail::write_text(instances, nullptr);
}
template <class Parameters>
result<std::string> write_snapshot_text(const std::vector<Parameters>& instances) {
    return write_snapshot_text(std::span<const Parameters>(instances));
}
/// The same with the controller's own state (what save_snapshot writes): its lines come
/// between the last instance and `end`.
template <class Parameters>
result<std::string> write_snapshot_text(const std::vector<Parameters>& instances,
                                        const snapshot_controller_state& state) {
    return detail::write_text(std::span<const Parameters>(instances), &state);
}

// --- reading ------------------------------------------------------------------------------
// `resolve` is called as resolve(const std::string& name) and returns a shared_ptr to the
// animation of that name, or null when there is none (the snapshot is then rejected).

namespace detail {
template <class Animation, class Resolver>
result<std::vector<basic_animation_parameters<Animation>>> read_binary(std::string_view data, Resolver& resolve,
                                                                       snapshot_controller_state* state, bool* stored) {
    using animation_type = Animation;
    detail::binary_reader in(data);
    if (in.need(snapshot_binary_magic.size(), "magic") &&
        data.substr(0, snapshot_binary_magic.size()) != snapshot_binary_magic)
        in.fail(0, errc::parse_error, "bad magic: not an anim binary snapshot");
    if (!in.ok()) return in.error();
    in.uint(static_cast<int>(snapshot_binary_magic.size()), "magic");
    const std::uint64_t version = in.uint(2, "version");
    // Versions 1 and 2 share the binary layout; version 3 adds two flag bits, the sync group
    // and the mask block to each record.
    if (in.ok() && !detail::known_version(version)) in.fail(8, errc::parse_error, detail::unsupported_version(version));
    const std::uint64_t count = in.uint(4, "instance count");
    if (in.ok() && count > in.remaining() / detail::binary_record_fixed_size)
        in.fail(10, errc::parse_error,
                "instance count " + std::to_string(count) + " needs at least " +
                    std::to_string(count * detail::binary_record_fixed_size) + " bytes, " +
                    std::to_string(in.remaining()) + " left");
    if (!in.ok()) return in.error();

    std::vector<detail::snapshot_record> records(static_cast<std::size_t>(count));
    std::vector<std::size_t> offsets(records.size());
    for (std::size_t i = 0; i < records.size() && in.ok(); ++i) {
        detail::snapshot_record& r = records[i];
        offsets[i] = in.offset();
        r.animation = in.str("animation name");
        r.instance_index = in.uint(8, "instance_index");
        r.layer = in.uint(4, "layer");
        const std::size_t flags_at = in.offset();
        const std::uint64_t flags = in.uint(1, "flags");
        const std::uint64_t known_flags = version >= 3 ? 31u : 7u;
        if (in.ok() && (flags & ~known_flags) != 0)
            in.fail(flags_at, errc::invalid_argument,
                    "instance " + std::to_string(i) + ": unknown flag bits " + std::to_string(flags));
        r.looped = (flags & 1u) != 0;
        r.remove_on_completion = (flags & 2u) != 0;
        r.remove_on_zero_weight = (flags & 4u) != 0;
        r.ping_pong = (flags & 8u) != 0;
        r.ping_pong_reversed = (flags & 16u) != 0;
        r.blend = static_cast<std::uint8_t>(in.uint(1, "blend mode"));
        r.start_bone = in.str("start bone");
        if (version >= 3) r.sync_group = in.str("sync group");
        r.time = in.f64("time");
        for (float* v : {&r.time_min, &r.time_max, &r.speed, &r.weight, &r.target_weight, &r.target_weight_delay,
                         &r.auto_fade_out_time})
            *v = in.f32("float field");
        // --- version 3: the mask block --------------------------------------------------------
        if (version >= snapshot_mask_version) {
            const std::string who = "instance " + std::to_string(i);
            r.has_mask = in.flag("mask flag", who);
            if (in.ok() && r.has_mask) detail::read_binary_mask(in, r.mask, who);
        }
        // --- end of version 3 ---------------------------------------------------------------
        if (!in.ok()) break;
        if (auto s = detail::check_record(r); !s)
            in.fail(offsets[i], s.code(), "instance " + std::to_string(i) + ": " + s.message());
    }
    // --- version 4: the controller state block ---------------------------------------------
    snapshot_controller_state st;
    bool has_state = false;
    const std::size_t state_at = in.offset();
    if (in.ok() && version >= snapshot_controller_state_version) {
        read_binary_state(in, st, has_state);
        if (in.ok() && has_state)
            if (auto s = check_controller_state(
                    st, records.size(), [&](std::size_t i) -> std::string_view { return records[i].sync_group; });
                !s)
                in.fail(state_at, s.code(), "controller state: " + s.message());
    }
    // --- end of version 4 ---------------------------------------------------------------------
    if (in.ok() && in.remaining() != 0)
        in.fail(in.offset(), errc::parse_error,
                std::to_string(in.remaining()) + " bytes of trailing garbage after the " +
                    (has_state ? "controller state" : "last instance"));
    if (!in.ok()) return in.error();
    auto built = detail::build_parameters<animation_type>(records, resolve, [&](std::size_t i) {
        return "binary snapshot: byte " + std::to_string(offsets[i]) + ": instance " + std::to_string(i) + ": ";
    });
    if (built && state) *state = std::move(st);
    if (built && stored) *stored = has_state;
    return built;
}
}  // namespace detail

/// The instances of a binary snapshot; a controller state it carries is checked and skipped.
template <class Resolver, class Animation = detail::resolved_animation_t<Resolver>>
result<std::vector<basic_animation_parameters<std::remove_const_t<Animation>>>> read_snapshot_binary(
    std::string_view data, Resolver&& resolve) {
    return detail::read_binary<std::remove_const_t<Animation>>(data, resolve, nullptr, nullptr);
}
/// The instances and, in `state`, the controller state; `stored` (when given) says whether the
/// snapshot carries one (save_snapshot's do, from version 4 on). `state` is left alone on error.
template <class Resolver, class Animation = detail::resolved_animation_t<Resolver>>
result<std::vector<basic_animation_parameters<std::remove_const_t<Animation>>>> read_snapshot_binary(
    std::string_view data, Resolver&& resolve, snapshot_controller_state& state, bool* stored = nullptr) {
    return detail::read_binary<std::remove_const_t<Animation>>(data, resolve, &state, stored);
}

namespace detail {
template <class Animation, class Resolver>
result<std::vector<basic_animation_parameters<Animation>>> read_text(std::string_view data, Resolver& resolve,
                                                                     snapshot_controller_state* state, bool* stored) {
    using animation_type = Animation;
    std::vector<detail::snapshot_record> records;
    std::vector<std::size_t> lines;
    std::size_t at = 0, line_number = 0;
    bool has_end_line = true;
    std::uint64_t text_version = snapshot_version;
    // Next line without its '\n'; the last line may lack one.
    const auto next_line = [&](std::string_view& line) {
        if (at >= data.size()) return false;
        const std::size_t end = std::min(data.find('\n', at), data.size());
        line = data.substr(at, end - at);
        at = end + 1;
        ++line_number;
        return true;
    };
    std::string_view line;
    if (!next_line(line)) return status{errc::parse_error, "text snapshot: line 1: empty input"};
    {
        detail::text_line_reader in(line, line_number);
        const std::string_view magic = in.word();
        if (magic != snapshot_text_magic)
            return status{errc::parse_error, "text snapshot: line 1, column 1: bad magic: not an anim text snapshot"};
        std::uint64_t version = 0, count = 0;
        in.separator();
        const std::size_t version_column = in.column();
        if (in.ok() && in.unsigned_number(version) && !detail::known_version(version))
            in.fail(version_column, errc::parse_error, detail::unsupported_version(version));
        if (in.ok() && in.separator()) {
            const std::size_t column = in.column();
            if (in.word() != "instances") in.fail(column, errc::parse_error, "expected instances=N");
        }
        std::size_t count_column = 0;
        if (in.ok() && in.expect('=') && (count_column = in.column(), in.unsigned_number(count)) && !in.at_end())
            in.fail(errc::parse_error, "unexpected text after the instance count");
        // Every instance line holds at least the sixteen "key=" words (over 64 bytes).
        if (in.ok() && count > (data.size() - std::min(at, data.size())) / 64 + 1)
            in.fail(count_column, errc::parse_error,
                    "instance count " + std::to_string(count) + " exceeds what the input can hold");
        if (!in.ok()) return in.error();
        records.resize(static_cast<std::size_t>(count));
        lines.resize(records.size());
        has_end_line = version >= 2;
        text_version = version;
    }
    for (std::size_t i = 0; i < records.size(); ++i) {
        if (!next_line(line))
            return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number + 1) +
                                                 ": truncated: instance " + std::to_string(i) + " of " +
                                                 std::to_string(records.size()) + " is missing"};
        lines[i] = line_number;
        if (has_end_line && line == snapshot_text_end)
            return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number) +
                                                 ": the snapshot ends after " + std::to_string(i) + " of " +
                                                 std::to_string(records.size()) + " instances"};
        detail::text_line_reader in(line, line_number);
        if (!detail::parse_text_record(in, records[i], text_version)) return in.error();
        if (auto s = detail::check_record(records[i]); !s)
            return status{s.code(), "text snapshot: line " + std::to_string(line_number) + ": instance " +
                                        std::to_string(i) + ": " + s.message()};
    }
    // The end line tells a complete snapshot from one cut inside its last instance, whose
    // prefix may still read as a valid line (a number cut to "0.").
    snapshot_controller_state st;
    bool has_state = false;
    if (has_end_line) {
        if (!next_line(line))
            return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number + 1) +
                                                 ": truncated: the line '" + std::string(snapshot_text_end) +
                                                 "' after the last instance is missing"};
        // --- version 4: the controller state lines, before the end line ----------------------
        if (text_version >= snapshot_controller_state_version && line.substr(0, 11) == "controller ") {
            has_state = true;
            const std::size_t first = line_number;
            if (auto s = parse_text_state(
                    line, next_line, [&] { return line_number; }, st);
                !s)
                return s;
            if (auto s = check_controller_state(
                    st, records.size(), [&](std::size_t i) -> std::string_view { return records[i].sync_group; });
                !s)
                return status{s.code(),
                              "text snapshot: line " + std::to_string(first) + ": controller state: " + s.message()};
            if (!next_line(line))
                return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number + 1) +
                                                     ": truncated: the line '" + std::string(snapshot_text_end) +
                                                     "' after the controller state is missing"};
        }
        // --- end of version 4 ----------------------------------------------------------------
        if (line != snapshot_text_end)
            return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number) +
                                                 ", column 1: expected '" + std::string(snapshot_text_end) +
                                                 "' after the last instance"};
    }
    if (at < data.size())
        return status{errc::parse_error, "text snapshot: line " + std::to_string(line_number + 1) +
                                             ": trailing garbage after the " +
                                             (has_end_line ? "end line" : "last instance")};
    auto built = detail::build_parameters<animation_type>(records, resolve, [&](std::size_t i) {
        return "text snapshot: line " + std::to_string(lines[i]) + ": instance " + std::to_string(i) + ": ";
    });
    if (built && state) *state = std::move(st);
    if (built && stored) *stored = has_state;
    return built;
}
}  // namespace detail

/// The instances of a text snapshot; a controller state it carries is checked and skipped.
template <class Resolver, class Animation = detail::resolved_animation_t<Resolver>>
result<std::vector<basic_animation_parameters<std::remove_const_t<Animation>>>> read_snapshot_text(
    std::string_view data, Resolver&& resolve) {
    return detail::read_text<std::remove_const_t<Animation>>(data, resolve, nullptr, nullptr);
}
/// The instances and, in `state`, the controller state (see read_snapshot_binary).
template <class Resolver, class Animation = detail::resolved_animation_t<Resolver>>
result<std::vector<basic_animation_parameters<std::remove_const_t<Animation>>>> read_snapshot_text(
    std::string_view data, Resolver&& resolve, snapshot_controller_state& state, bool* stored = nullptr) {
    return detail::read_text<std::remove_const_t<Animation>>(data, resolve, &state, stored);
}

/// Either form, told apart by its first bytes.
template <class Resolver>
auto read_snapshot(std::string_view data, Resolver&& resolve) -> decltype(read_snapshot_binary(data, resolve)) {
    if (data.substr(0, snapshot_binary_magic.size()) == snapshot_binary_magic)
        return read_snapshot_binary(data, resolve);
    if (data.substr(0, snapshot_text_magic.size()) == snapshot_text_magic) return read_snapshot_text(data, resolve);
    return detail::unknown_snapshot_format();
}
/// Either form, with the controller state (see read_snapshot_binary).
template <class Resolver>
auto read_snapshot(std::string_view data, Resolver&& resolve, snapshot_controller_state& state, bool* stored = nullptr)
    -> decltype(read_snapshot_binary(data, resolve)) {
    if (data.substr(0, snapshot_binary_magic.size()) == snapshot_binary_magic)
        return read_snapshot_binary(data, resolve, state, stored);
    if (data.substr(0, snapshot_text_magic.size()) == snapshot_text_magic)
        return read_snapshot_text(data, resolve, state, stored);
    return detail::unknown_snapshot_format();
}

// --- controllers --------------------------------------------------------------------------

/// The controller's own state as a snapshot stores it (docs/controller.md, "Controller state").
template <class Controller>
snapshot_controller_state controller_state_of(const Controller& controller) {
    snapshot_controller_state st;
    controller.for_each_layer_mask([&](unsigned layer, const bone_mask& mask) {
        st.layer_masks.push_back({layer, mask});
    });
    std::sort(st.layer_masks.begin(), st.layer_masks.end(),
              [](const auto& a, const auto& b) { return a.layer < b.layer; });
    st.has_root_motion = controller.has_root_motion();
    if (st.has_root_motion) st.root_motion = controller.get_root_motion_settings();
    controller.for_each_sync_leader([&](std::string_view group, std::size_t position) {
        st.sync_leaders.push_back({std::string(group), position});
    });
    std::sort(st.sync_leaders.begin(), st.sync_leaders.end(),
              [](const auto& a, const auto& b) { return a.group < b.group; });
    return st;
}

/// The whole state of `controller` in `format`: its instances and its own state (layer
/// masks, root-motion settings, pinned sync leaders).
template <class Controller>
result<std::string> save_snapshot(const Controller& controller, snapshot_format format = snapshot_format::binary) {
    const auto all = controller.get_all_animation_parameters();
    const snapshot_controller_state st = controller_state_of(controller);
    return format == snapshot_format::binary ? write_snapshot_binary(all, st) : write_snapshot_text(all, st);
}

/// Replaces the whole state of `controller` with the snapshot in `data` (either form): the
/// instance list becomes exactly the stored one and, when the snapshot carries the
/// controller's own state (save_snapshot's from version 4 on), the layer masks, root motion
/// and sync leaders become the stored ones. On any error nothing changes; the error is
/// reported through the controller (last_error() and its error callback) and returned.
template <class Controller, class Resolver>
status load_snapshot(Controller& controller, std::string_view data, Resolver&& resolve) {
    snapshot_controller_state st;
    bool stored = false;
    auto decoded = read_snapshot(data, resolve, st, &stored);
    // Reported like the controller's own errors: last_error() and the error callback.
    if (!decoded) return controller.report(decoded.error());
    const std::vector<typename Controller::parameters>& list = *decoded;
    if (!stored) return controller.replace_animations(list, 0.0f, 0.0f);

    // Root motion first: it is the one part that can still fail (its bone must exist under
    // this controller's node), and it can be put back exactly if the list is refused.
    const bool had_root_motion = controller.has_root_motion();
    const root_motion_settings old_root_motion = controller.get_root_motion_settings();
    if (st.has_root_motion) {
        if (auto s = controller.set_root_motion(st.root_motion); !s) return s;  // reported by the call
    } else {
        controller.clear_root_motion();
    }
    if (auto s = controller.replace_animations(list, 0.0f, 0.0f); !s) {
        if (had_root_motion)
            controller.set_root_motion(old_root_motion).ignore();
        else
            controller.clear_root_motion();
        return s;
    }
    // Checked against the list by the reader: these cannot fail now.
    controller.clear_layer_masks();
    for (const auto& e : st.layer_masks) controller.set_layer_mask(e.layer, e.mask).ignore();
    controller.clear_sync_leaders();
    for (const auto& e : st.sync_leaders) controller.set_sync_leader(e.group, e.instance).ignore();
    return {};
}

}  // namespace anim

// Defined once per program in separate mode (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::detail {

ANIM_COMPILED_INLINE status check_record(const snapshot_record& r) {
    if (r.layer > std::numeric_limits<unsigned>::max())
        return {errc::out_of_range, "layer " + std::to_string(r.layer) + " does not fit an unsigned int"};
    if (r.instance_index > detail::max_replicated_instance_index)
        return {errc::out_of_range, "instance_index " + std::to_string(r.instance_index) + " exceeds the limit " +
                                        std::to_string(detail::max_replicated_instance_index)};
    if (r.blend > static_cast<std::uint8_t>(blend_mode::additive))
        return {errc::invalid_argument, "blend mode " + std::to_string(r.blend) + " is not 0 (lerp) or 1 (additive)"};
    if (!std::isfinite(r.time)) return {errc::non_finite, "time is not finite"};
    const std::pair<float, const char*> floats[] = {{r.time_min, "time_min"},
                                                    {r.time_max, "time_max"},
                                                    {r.speed, "speed"},
                                                    {r.weight, "weight"},
                                                    {r.target_weight, "target_weight"},
                                                    {r.target_weight_delay, "target_weight_delay"},
                                                    {r.auto_fade_out_time, "auto_fade_out_time"}};
    for (const auto& [value, field] : floats)
        if (!std::isfinite(value)) return {errc::non_finite, std::string(field) + " is not finite"};
    if (r.time_min > r.time_max) return {errc::invalid_argument, "time_min is greater than time_max"};
    if (r.time < static_cast<double>(r.time_min) || r.time > static_cast<double>(r.time_max))
        return {errc::invalid_argument, "time lies outside [time_min, time_max]"};
    if (r.target_weight_delay < 0.0f) return {errc::invalid_argument, "target_weight_delay is negative"};
    if (r.auto_fade_out_time < 0.0f) return {errc::invalid_argument, "auto_fade_out_time is negative"};
    return {};
}

ANIM_COMPILED_INLINE status unknown_snapshot_format() {
    return {errc::parse_error,
            "snapshot: byte 0: unknown format: a snapshot starts with \"ANIMSNAP\" (binary) "
            "or \"anim-snapshot\" (text)"};
}

ANIM_COMPILED_INLINE std::string unsupported_version(std::uint64_t version) {
    return "version " + std::to_string(version) + " is not supported (this reader reads versions " +
           std::to_string(snapshot_oldest_version) + " to " + std::to_string(snapshot_version) + ")";
}

ANIM_COMPILED_INLINE status write_binary_mask(binary_writer& w, const bone_mask& mask, const char* who) {
    const auto& entries = mask.entries();
    if (entries.size() > std::numeric_limits<std::uint32_t>::max())
        return {errc::out_of_range, std::string(who) + ": a mask has too many entries"};
    w.f32(mask.default_weight());
    w.u32(static_cast<std::uint32_t>(entries.size()));
    for (const bone_mask::entry& e : entries) {
        if (e.bone.size() > std::numeric_limits<std::uint32_t>::max())
            return {errc::out_of_range, std::string(who) + ": a name is longer than 4 GiB"};
        w.str(e.bone);
        w.f32(e.weight);
        w.u8(e.subtree ? 1 : 0);
    }
    return {};
}

ANIM_COMPILED_INLINE void read_binary_mask(binary_reader& in, bone_mask& out, const std::string& who) {
    out = bone_mask(in.f32("mask default weight"));
    const std::size_t count_at = in.offset();
    const std::uint64_t entries = in.uint(4, "mask entry count");
    // Each entry needs at least 4 + 4 + 1 bytes.
    if (in.ok() && entries > in.remaining() / 9)
        in.fail(count_at, errc::parse_error,
                who + ": mask entry count " + std::to_string(entries) + " exceeds what the input can hold");
    for (std::uint64_t e = 0; e < entries && in.ok(); ++e) {
        std::string bone = in.str("mask bone name");
        const float weight = in.f32("mask weight");
        if (in.flag("mask subtree flag", who))
            out.set_subtree(std::move(bone), weight);
        else
            out.set(std::move(bone), weight);
    }
}

ANIM_COMPILED_INLINE status write_binary_state(binary_writer& w, const snapshot_controller_state* st, const char* who) {
    w.u8(st ? 1 : 0);
    if (!st) return {};
    w.u32(static_cast<std::uint32_t>(st->layer_masks.size()));
    for (const auto& e : st->layer_masks) {
        w.u32(e.layer);
        if (auto s = write_binary_mask(w, e.mask, who); !s) return s;
    }
    w.u8(st->has_root_motion ? 1 : 0);
    if (st->has_root_motion) {
        if (st->root_motion.bone.size() > std::numeric_limits<std::uint32_t>::max())
            return {errc::out_of_range, std::string(who) + ": a name is longer than 4 GiB"};
        w.str(st->root_motion.bone);
        w.u8(static_cast<std::uint8_t>(st->root_motion.mode));
        w.u8(st->root_motion.keep_root_in_place ? 1 : 0);
        for (float v : {st->root_motion.up.x, st->root_motion.up.y, st->root_motion.up.z}) w.f32(v);
    }
    w.u32(static_cast<std::uint32_t>(st->sync_leaders.size()));
    for (const auto& e : st->sync_leaders) {
        if (e.group.size() > std::numeric_limits<std::uint32_t>::max())
            return {errc::out_of_range, std::string(who) + ": a name is longer than 4 GiB"};
        w.str(e.group);
        w.u32(static_cast<std::uint32_t>(e.instance));
    }
    return {};
}

ANIM_COMPILED_INLINE void read_binary_state(binary_reader& in, snapshot_controller_state& st, bool& stored) {
    stored = in.flag("controller state flag");
    if (!in.ok() || !stored) return;
    const std::size_t masks_at = in.offset();
    const std::uint64_t masks = in.uint(4, "layer mask count");
    // Each needs at least 4 + 4 + 4 bytes.
    if (in.ok() && masks > in.remaining() / 12)
        in.fail(masks_at, errc::parse_error,
                "layer mask count " + std::to_string(masks) + " exceeds what the input can hold");
    for (std::uint64_t i = 0; i < masks && in.ok(); ++i) {
        snapshot_controller_state::layer_mask_entry e;
        e.layer = static_cast<unsigned>(in.uint(4, "layer"));
        read_binary_mask(in, e.mask, "layer mask of layer " + std::to_string(e.layer));
        st.layer_masks.push_back(std::move(e));
    }
    st.has_root_motion = in.flag("root motion flag");
    if (in.ok() && st.has_root_motion) {
        st.root_motion.bone = in.str("root motion bone");
        st.root_motion.mode = static_cast<root_motion_mode>(in.uint(1, "root motion mode"));
        st.root_motion.keep_root_in_place = in.flag("keep_root_in_place");
        for (float* v : {&st.root_motion.up.x, &st.root_motion.up.y, &st.root_motion.up.z}) *v = in.f32("up axis");
    }
    const std::size_t leaders_at = in.offset();
    const std::uint64_t leaders = in.uint(4, "sync leader count");
    // Each needs at least 4 + 4 bytes.
    if (in.ok() && leaders > in.remaining() / 8)
        in.fail(leaders_at, errc::parse_error,
                "sync leader count " + std::to_string(leaders) + " exceeds what the input can hold");
    for (std::uint64_t i = 0; i < leaders && in.ok(); ++i) {
        snapshot_controller_state::sync_leader_entry e;
        e.group = in.str("sync leader group");
        e.instance = static_cast<std::size_t>(in.uint(4, "sync leader instance"));
        st.sync_leaders.push_back(std::move(e));
    }
}

ANIM_COMPILED_INLINE void append_quoted(std::string& out, std::string_view s) {
    static constexpr char hex[] = "0123456789abcdef";
    out.push_back('"');
    for (char c : s) {
        const auto u = static_cast<unsigned char>(c);
        if (c == '"' || c == '\\') {
            out.push_back('\\');
            out.push_back(c);
        } else if (c == '\n') {
            out.append("\\n");
        } else if (c == '\t') {
            out.append("\\t");
        } else if (u < 0x20 || u == 0x7f) {
            out.append("\\x");
            out.push_back(hex[u >> 4]);
            out.push_back(hex[u & 0xf]);
        } else {
            out.push_back(c);
        }
    }
    out.push_back('"');
}

ANIM_COMPILED_INLINE void append_mask(std::string& out, const bone_mask& mask) {
    append_number(out, mask.default_weight());
    for (const bone_mask::entry& e : mask.entries()) {
        out += e.subtree ? ";S" : ";B";
        append_quoted(out, e.bone);
        out.push_back('=');
        append_number(out, e.weight);
    }
}

ANIM_COMPILED_INLINE void append_text_state(std::string& out, const snapshot_controller_state& st) {
    out.append("controller layer_masks=").append(std::to_string(st.layer_masks.size()));
    out.append(" root_motion=").append(st.has_root_motion ? "true" : "false");
    out.append(" sync_leaders=").append(std::to_string(st.sync_leaders.size())).push_back('\n');
    for (const auto& e : st.layer_masks) {
        out.append("layer_mask layer=").append(std::to_string(e.layer)).append(" mask=");
        append_mask(out, e.mask);
        out.push_back('\n');
    }
    if (st.has_root_motion) {
        out.append("root_motion bone=");
        append_quoted(out, st.root_motion.bone);
        out.append(" mode=");
        bool first = true;
        for (const auto& [bit, name] : root_motion_mode_names)
            if (has_mode(st.root_motion.mode, bit)) {
                if (!first) out.push_back('|');
                out.append(name);
                first = false;
            }
        if (first) out.append(std::to_string(static_cast<unsigned>(st.root_motion.mode)));  // refused by the check
        out.append(" keep_root_in_place=").append(st.root_motion.keep_root_in_place ? "true" : "false");
        out.append(" up=");
        append_number(out, st.root_motion.up.x);
        out.push_back(',');
        append_number(out, st.root_motion.up.y);
        out.push_back(',');
        append_number(out, st.root_motion.up.z);
        out.push_back('\n');
    }
    for (const auto& e : st.sync_leaders) {
        out.append("sync_leader group=");
        append_quoted(out, e.group);
        out.append(" instance=").append(std::to_string(e.instance)).push_back('\n');
    }
}

ANIM_COMPILED_INLINE bool parse_text_record(text_line_reader& in, snapshot_record& r, std::uint64_t version) {
    bool seen[text_key_count] = {};
    const std::size_t keys = version >= 3 ? text_key_count : text_key_count_v2;
    while (in.ok() && !in.at_end()) {
        const std::size_t key_column = in.column();
        const std::string_view key = in.word();
        std::size_t k = 0;
        while (k < keys && key != text_keys[k]) ++k;
        if (k == keys) return in.fail(key_column, errc::parse_error, "unknown key '" + std::string(key) + "'"), false;
        if (seen[k]) return in.fail(key_column, errc::parse_error, "key '" + std::string(key) + "' given twice"), false;
        seen[k] = true;
        if (!in.expect('=')) return false;
        bool good = false;
        switch (k) {
        case 0: good = in.quoted(r.animation); break;
        case 1: good = in.unsigned_number(r.instance_index); break;
        case 2: good = in.unsigned_number(r.layer); break;
        case 3: good = in.blend(r.blend); break;
        case 4: good = in.quoted(r.start_bone); break;
        case 5: good = in.boolean(r.looped); break;
        case 6: good = in.boolean(r.remove_on_completion); break;
        case 7: good = in.boolean(r.remove_on_zero_weight); break;
        case 8: good = in.number(r.time); break;
        case 9: good = in.number(r.time_min); break;
        case 10: good = in.number(r.time_max); break;
        case 11: good = in.number(r.speed); break;
        case 12: good = in.number(r.weight); break;
        case 13: good = in.number(r.target_weight); break;
        case 14: good = in.number(r.target_weight_delay); break;
        case 15: good = in.number(r.auto_fade_out_time); break;
        case 16: good = in.mask(r.has_mask, r.mask); break;  // version 3
        case 17: good = in.boolean(r.ping_pong); break;
        case 18: good = in.boolean(r.ping_pong_reversed); break;
        default: good = in.quoted(r.sync_group); break;
        }
        if (!good || !in.separator()) return false;
    }
    for (std::size_t k = 0; k < keys; ++k)
        if (!seen[k]) return in.fail(errc::parse_error, std::string("missing key '") + text_keys[k] + "'"), false;
    return in.ok();
}

}  // namespace anim::detail
#endif
