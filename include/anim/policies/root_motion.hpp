// SPDX-License-Identifier: MIT
#pragma once
// Root-motion policy: which part of the root bone's local transform becomes the character's
// motion, and what stays in the pose when the root is kept in place (docs/root_motion.md).
// The settings, the per-update delta and its composition live here too, so that a policy
// replacement sees the whole vocabulary in one header.

#include <anim/core/math.hpp>

#include <cmath>
#include <cstdint>
#include <string>

namespace anim {

/// Which components of the root's motion are extracted; combine with `|`.
enum class root_motion_mode : std::uint8_t {
    none = 0,
    ground_translation = 1,    ///< translation in the plane perpendicular to the up axis
    vertical_translation = 2,  ///< translation along the up axis
    full_translation = 3,      ///< both
    yaw = 4,                   ///< rotation about the up axis (the heading)
    full_rotation = 8,         ///< the whole rotation (includes the yaw)
};

constexpr root_motion_mode operator|(root_motion_mode a, root_motion_mode b) noexcept {
    return static_cast<root_motion_mode>(static_cast<std::uint8_t>(a) | static_cast<std::uint8_t>(b));
}
constexpr root_motion_mode operator&(root_motion_mode a, root_motion_mode b) noexcept {
    return static_cast<root_motion_mode>(static_cast<std::uint8_t>(a) & static_cast<std::uint8_t>(b));
}
constexpr bool has_mode(root_motion_mode set, root_motion_mode m) noexcept {
    return (set & m) != root_motion_mode::none;
}

/// What controller.set_root_motion() takes (docs/root_motion.md, "Settings").
struct root_motion_settings {
    /// The transform track (and so the node or bone) whose motion is extracted; "" is the
    /// controller's own node, as for any transform track.
    std::string bone;
    root_motion_mode mode = root_motion_mode::ground_translation | root_motion_mode::yaw;
    /// Remove the extracted components from the root's pose, so the character does not move
    /// twice (once by the pose, once by the user applying the delta).
    bool keep_root_in_place = true;
    /// The scene's up axis, in the root's parent space; normalised by set_root_motion().
    glm::vec3 up{0.0f, 1.0f, 0.0f};
};

/// A rigid motion: first translate by `translation`, then turn by `rotation`, both expressed
/// in the frame the motion starts from (docs/root_motion.md, "The delta").
struct root_motion_delta {
    glm::vec3 translation{0.0f};
    glm::quat rotation{1.0f, 0.0f, 0.0f, 0.0f};

    /// This motion followed by `next` (whose frame is where this one ends).
    root_motion_delta then(const root_motion_delta& next) const noexcept {
        return {translation + rotation * next.translation, glm::normalize(rotation * next.rotation)};
    }
    /// The motion that undoes this one.
    root_motion_delta inverse() const noexcept {
        const glm::quat back = glm::conjugate(rotation);
        return {back * -translation, back};
    }
    friend bool operator==(const root_motion_delta&, const root_motion_delta&) = default;
};

/// Moves a character's transform (in its parent's space) by one delta: what a character
/// controller does with controller.root_motion() each frame.
inline void apply_root_motion(transform& character, const root_motion_delta& d) noexcept {
    character.position += character.rotation * (character.scale * d.translation);
    character.rotation = glm::normalize(character.rotation * d.rotation);
}

/// The stock policy. A replacement provides the same two static functions:
///   `root_motion_delta extract(const transform& local, const root_motion_settings&)` — the
///   extracted part of one sample of the root, as a pose relative to the parent's origin;
///   `void keep_in_place(transform& local, const root_motion_settings&)` — removes that part.
struct default_root_motion {
    /// The rotation about `up` contained in q (its "twist"); identity when q turns `up`
    /// upside down (no heading is defined then).
    static glm::quat yaw_of(const glm::quat& q, const glm::vec3& up) noexcept {
        const float along = q.x * up.x + q.y * up.y + q.z * up.z;
        glm::quat twist(q.w, up.x * along, up.y * along, up.z * along);
        const float length2 = glm::dot(twist, twist);
        if (!(length2 > 1e-12f)) return glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
        return twist * (1.0f / std::sqrt(length2));
    }

    static root_motion_delta extract(const transform& local, const root_motion_settings& s) noexcept {
        root_motion_delta d;
        const glm::vec3 vertical = s.up * glm::dot(local.position, s.up);
        if (has_mode(s.mode, root_motion_mode::ground_translation)) d.translation += local.position - vertical;
        if (has_mode(s.mode, root_motion_mode::vertical_translation)) d.translation += vertical;
        if (has_mode(s.mode, root_motion_mode::full_rotation))
            d.rotation = local.rotation;
        else if (has_mode(s.mode, root_motion_mode::yaw))
            d.rotation = yaw_of(local.rotation, s.up);
        return d;
    }

    /// Extracted translation components become 0 (the vertical bob stays in ground-plane
    /// mode); an extracted yaw is taken off the rotation (tilt and roll stay), a full rotation
    /// becomes identity (docs/root_motion.md, "Keeping the root in place").
    static void keep_in_place(transform& local, const root_motion_settings& s) noexcept {
        const glm::vec3 vertical = s.up * glm::dot(local.position, s.up);
        if (has_mode(s.mode, root_motion_mode::ground_translation)) local.position = vertical;
        if (has_mode(s.mode, root_motion_mode::vertical_translation)) local.position -= vertical;
        if (has_mode(s.mode, root_motion_mode::full_rotation))
            local.rotation = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
        else if (has_mode(s.mode, root_motion_mode::yaw))
            local.rotation = glm::normalize(glm::conjugate(yaw_of(local.rotation, s.up)) * local.rotation);
    }
};

}  // namespace anim
