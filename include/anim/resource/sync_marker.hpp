// SPDX-License-Identifier: MIT
#pragma once
// Sync markers: named points of an animation's cycle ("left foot down") by which the followers
// of a sync group line up with their leader (docs/sync.md, "Sync markers").

#include <anim/core/hash.hpp>
#include <anim/core/math.hpp>
#include <anim/core/status.hpp>

#include <algorithm>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim {

struct sync_marker {
    std::string name;
    name_hash hash = hash_name("");  ///< of name, computed when added so that nothing hashes per frame
    float time = 0.0f;
};

namespace detail {

/// Markers kept sorted by time; at equal times in the order added.
class sync_marker_list {
public:
    /// `owner` names the animation in errors; `length` is its current length.
    status add(std::string_view owner, std::string_view name, float time, float length) {
        const auto who = [&] {
            return std::string("animation '").append(owner).append("': sync marker '").append(name).append("'");
        };
        if (name.empty())
            return {errc::invalid_argument,
                    std::string("animation '").append(owner).append("': a sync marker needs a name")};
        if (!is_finite(time)) return {errc::non_finite, who().append(" has a non-finite time")};
        if (time < 0.0f || time > length)
            return {errc::out_of_range, who()
                                            .append(" at time ")
                                            .append(std::to_string(time))
                                            .append(" lies outside [0, ")
                                            .append(std::to_string(length))
                                            .append("]")};
        const auto at = std::upper_bound(markers_.begin(), markers_.end(), time,
                                         [](float t, const sync_marker& m) { return t < m.time; });
        markers_.insert(at, sync_marker{std::string(name), hash_name(name), time});
        return {};
    }
    /// For animation::validate(): every marker still inside [0, length].
    status check(std::string_view owner, float length) const {
        for (const auto& m : markers_)
            if (m.time < 0.0f || m.time > length)
                return {errc::out_of_range, std::string("animation '")
                                                .append(owner)
                                                .append("': sync marker '")
                                                .append(m.name)
                                                .append("' at time ")
                                                .append(std::to_string(m.time))
                                                .append(" lies outside [0, ")
                                                .append(std::to_string(length))
                                                .append("]")};
        return {};
    }
    std::span<const sync_marker> view() const noexcept { return markers_; }

private:
    std::vector<sync_marker> markers_;
};

}  // namespace detail
}  // namespace anim
