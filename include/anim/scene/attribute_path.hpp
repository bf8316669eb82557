// SPDX-License-Identifier: MIT
#pragma once
// Parses variant track names of the form
//   [path/to/node/]@[Component[#Index]]/Attribute[/sub...]
// once, when bindings are resolved; nothing here runs per frame.

#include <anim/core/status.hpp>

#include <charconv>
#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace anim {

struct attribute_path {
    std::vector<std::string_view> nodes;  ///< child names from the controller's node, in order
    std::string_view component;           ///< empty: the node itself
    std::size_t component_index = 0;      ///< 0-based among components of that type
    std::string_view attribute;           ///< may contain spaces
    std::string_view sub;                 ///< rest after the attribute ("NAME" of Variables/NAME, "3" of Morphs/3)
};

/// Views in the result point into `name`, which must outlive it.
inline result<attribute_path> parse_attribute_path(std::string_view name) {
    auto fail = [&](std::string why) {
        return status{errc::parse_error, "variant track '" + std::string(name) + "': " + std::move(why)};
    };
    const std::size_t at = name.find('@');
    if (at == std::string_view::npos) return fail("no '@' separating node path and attribute");
    attribute_path path;
    std::string_view nodes = name.substr(0, at);
    if (!nodes.empty()) {
        if (nodes.back() != '/') return fail("node path must end with '/' before '@'");
        nodes.remove_suffix(1);
        while (true) {
            const std::size_t slash = nodes.find('/');
            const std::string_view part = nodes.substr(0, slash);
            if (part.empty()) return fail("empty node name in path");
            path.nodes.push_back(part);
            if (slash == std::string_view::npos) break;
            nodes.remove_prefix(slash + 1);
        }
    }
    std::string_view rest = name.substr(at + 1);
    const std::size_t slash = rest.find('/');
    if (slash == std::string_view::npos) return fail("no '/' before the attribute name");
    std::string_view component = rest.substr(0, slash);
    rest.remove_prefix(slash + 1);
    if (const std::size_t hash = component.find('#'); hash != std::string_view::npos) {
        const std::string_view index = component.substr(hash + 1);
        const auto [end, ec] = std::from_chars(index.data(), index.data() + index.size(), path.component_index);
        if (index.empty() || ec != std::errc{} || end != index.data() + index.size())
            return fail("component index '" + std::string(index) + "' is not a non-negative integer");
        component = component.substr(0, hash);
        if (component.empty()) return fail("component index without a component name");
    }
    path.component = component;
    const std::size_t sub = rest.find('/');
    path.attribute = rest.substr(0, sub);
    if (sub != std::string_view::npos) path.sub = rest.substr(sub + 1);
    if (path.attribute.empty()) return fail("empty attribute name");
    return path;
}

}  // namespace anim
