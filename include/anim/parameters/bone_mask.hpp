// SPDX-License-Identifier: MIT
#pragma once
// A per-bone weight mask: which part of a skeleton (or node tree) an instance or a layer
// animates, and how strongly (docs/masks.md). Plain data with chainable builders; names are
// resolved to targets when the controller binds, never per frame.

#include <anim/core/status.hpp>

#include <cmath>
#include <iosfwd>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace anim {

class bone_mask {
public:
    /// One rule: `weight` for the bone named `bone`, and with `subtree` also for every node
    /// below it.
    struct entry {
        std::string bone;
        float weight = 1.0f;
        bool subtree = false;
        friend bool operator==(const entry&, const entry&) = default;
    };

    /// A mask whose bones not named by any entry get `default_weight` (1: a mask without
    /// entries changes nothing; docs/masks.md, "Rules").
    explicit bone_mask(float default_weight = 1.0f) noexcept : default_weight_(default_weight) {}

    /// `weight` for the bone (or node) `name` alone.
    bone_mask& set(std::string name, float weight) {
        entries_.push_back({std::move(name), weight, false});
        return *this;
    }
    /// `weight` for the bone `name` and everything below it.
    bone_mask& set_subtree(std::string name, float weight) {
        entries_.push_back({std::move(name), weight, true});
        return *this;
    }
    bone_mask& set_default(float weight) noexcept { return default_weight_ = weight, *this; }

    float default_weight() const noexcept { return default_weight_; }
    /// The rules in the order they were added: a later one overrides an earlier one for the
    /// bones both cover (docs/masks.md, "Rules").
    const std::vector<entry>& entries() const noexcept { return entries_; }

    /// Every weight finite and in [0, 1], every name non-empty. Builders cannot fail, so the
    /// calls that receive a mask check it (docs/masks.md, "Validation").
    status validate() const {
        const auto bad = [](float w) { return !std::isfinite(w) || w < 0.0f || w > 1.0f; };
        if (bad(default_weight_))
            return {std::isfinite(default_weight_) ? errc::out_of_range : errc::non_finite,
                    "bone mask: default weight " + std::to_string(default_weight_) + " is not a number in [0, 1]"};
        for (std::size_t i = 0; i < entries_.size(); ++i) {
            const entry& e = entries_[i];
            if (e.bone.empty())
                return {errc::invalid_argument,
                        detail::join_text({"bone mask: entry #", std::to_string(i), " has an empty bone name"})};
            if (bad(e.weight))
                return {std::isfinite(e.weight) ? errc::out_of_range : errc::non_finite,
                        detail::join_text({"bone mask: entry #", std::to_string(i), " ('", e.bone, "'): weight ",
                                           std::to_string(e.weight), " is not a number in [0, 1]"})};
        }
        return {};
    }

    friend bool operator==(const bone_mask&, const bone_mask&) = default;

    template <class Char, class Traits>
    friend std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, const bone_mask& m) {
        os << "{default=" << m.default_weight_;
        for (const entry& e : m.entries_) os << (e.subtree ? " subtree '" : " bone '") << e.bone << "'=" << e.weight;
        return os << "}";
    }

private:
    float default_weight_ = 1.0f;
    std::vector<entry> entries_;
};

/// A shared, immutable mask as parameters hold it: cheap to copy with the parameters, and
/// compared by content (a snapshot round trip makes a new mask equal to the old one).
class bone_mask_ref {
public:
    bone_mask_ref() = default;
    bone_mask_ref(std::shared_ptr<const bone_mask> mask) noexcept : mask_(std::move(mask)) {}     // NOLINT: implicit
    bone_mask_ref(bone_mask mask) : mask_(std::make_shared<const bone_mask>(std::move(mask))) {}  // NOLINT

    const bone_mask* get() const noexcept { return mask_.get(); }
    const std::shared_ptr<const bone_mask>& shared() const noexcept { return mask_; }
    explicit operator bool() const noexcept { return mask_ != nullptr; }
    const bone_mask& operator*() const noexcept { return *mask_; }
    const bone_mask* operator->() const noexcept { return mask_.get(); }

    friend bool operator==(const bone_mask_ref& a, const bone_mask_ref& b) noexcept {
        return a.mask_ == b.mask_ || (a.mask_ && b.mask_ && *a.mask_ == *b.mask_);
    }

    template <class Char, class Traits>
    friend std::basic_ostream<Char, Traits>& operator<<(std::basic_ostream<Char, Traits>& os, const bone_mask_ref& m) {
        if (!m.mask_) return os << "none";
        return os << *m.mask_;
    }

private:
    std::shared_ptr<const bone_mask> mask_;
};

}  // namespace anim
