// SPDX-License-Identifier: MIT
#pragma once
// glTF 2.0 import (.gltf and .glb) through tinygltf: every animation with per-channel keys
// and the sampler's interpolation (STEP / LINEAR / CUBICSPLINE), morph weights as float
// tracks "<path>/@AnimatedModel/Morphs/N", the node hierarchy and skins into the embedded
// scene. Needs tinygltf (Debian: libtinygltf-dev; link TinyGLTF::TinyGLTF). See docs/io.md.

#include <anim/io/detail/file_bytes.hpp>
#include <anim/io/detail/imported_animation.hpp>
#include <anim/io/detail/scene_plan.hpp>
#include <anim/io/import.hpp>

#include <tiny_gltf.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace anim::io {

namespace detail {

// Images are irrelevant to animation: accept them undecoded (no stb work, nothing to fail).
inline bool skip_gltf_image(tinygltf::Image*, const int, std::string*, std::string*, int, int, const unsigned char*,
                            int, void*) {
    return true;
}

/// Reads accessor `index` as float elements of `components` each (FLOAT, or normalised
/// integers where glTF allows them), every byte bounds-checked. Nothing is allocated before
/// the count is known to be backed by the file: by the buffer view's bytes, or, for an
/// accessor without a buffer view (zeros in glTF), by `input_bytes` (docs/io.md, "Limits").
inline status read_gltf_floats(const tinygltf::Model& m, int index, int components, std::vector<float>& out,
                               const std::string& where, std::size_t input_bytes) {
    auto fail = [&](std::string why) { return status{errc::parse_error, where + ": " + std::move(why)}; };
    out.clear();
    if (index < 0 || static_cast<std::size_t>(index) >= m.accessors.size())
        return fail("accessor #" + std::to_string(index) + " does not exist (" + std::to_string(m.accessors.size()) +
                    " accessors)");
    const tinygltf::Accessor& acc = m.accessors[static_cast<std::size_t>(index)];
    const std::string acc_name = "accessor #" + std::to_string(index);
    if (acc.sparse.isSparse) return fail(acc_name + " is sparse, which this importer does not read");
    if (tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type)) != components)
        return fail(acc_name + " has " +
                    std::to_string(tinygltf::GetNumComponentsInType(static_cast<std::uint32_t>(acc.type))) +
                    " components per element, expected " + std::to_string(components));
    const int comp_size = tinygltf::GetComponentSizeInBytes(static_cast<std::uint32_t>(acc.componentType));
    const bool is_float = acc.componentType == TINYGLTF_COMPONENT_TYPE_FLOAT;
    const bool is_normalised_int = acc.normalized && (acc.componentType == TINYGLTF_COMPONENT_TYPE_BYTE ||
                                                      acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE ||
                                                      acc.componentType == TINYGLTF_COMPONENT_TYPE_SHORT ||
                                                      acc.componentType == TINYGLTF_COMPONENT_TYPE_UNSIGNED_SHORT);
    if (!is_float && !is_normalised_int)
        return fail(acc_name + " has component type " + std::to_string(acc.componentType) +
                    " (animation data must be FLOAT or normalised integers)");
    const std::size_t count = acc.count;
    const std::size_t element = static_cast<std::size_t>(comp_size) * static_cast<std::size_t>(components);
    const std::size_t total = count * static_cast<std::size_t>(components);
    if (count > (std::size_t{1} << 28)) return fail(acc_name + " has an implausible count " + std::to_string(count));
    if (acc.bufferView < 0) {
        // glTF: all zeros. Such an array is as long as the file says, not as the file is: it
        // may not need more bytes than the whole input holds.
        if (count * element > input_bytes)
            return fail(acc_name + " has no buffer view and a count of " + std::to_string(count) + " (" +
                        std::to_string(count * element) + " bytes), more than the " + std::to_string(input_bytes) +
                        " bytes of the file and its buffers can back");
        out.assign(total, 0.0f);
        return {};
    }
    if (static_cast<std::size_t>(acc.bufferView) >= m.bufferViews.size())
        return fail(acc_name + " refers to buffer view #" + std::to_string(acc.bufferView) + " which does not exist");
    const tinygltf::BufferView& view = m.bufferViews[static_cast<std::size_t>(acc.bufferView)];
    if (view.buffer < 0 || static_cast<std::size_t>(view.buffer) >= m.buffers.size())
        return fail("buffer view #" + std::to_string(acc.bufferView) + " refers to buffer #" +
                    std::to_string(view.buffer) + " which does not exist");
    const std::vector<unsigned char>& data = m.buffers[static_cast<std::size_t>(view.buffer)].data;
    const std::size_t stride = view.byteStride ? view.byteStride : element;
    if (stride < element)
        return fail("buffer view #" + std::to_string(acc.bufferView) + " has a stride smaller than an element");
    if (count == 0) return {};
    // Every sum and product below is checked against the buffer before it could wrap.
    const std::size_t size = data.size();
    const bool view_fits = view.byteOffset <= size && view.byteLength <= size - view.byteOffset;
    const std::size_t view_end = view_fits ? view.byteOffset + view.byteLength : size;
    const bool start_fits = view_fits && acc.byteOffset <= view.byteLength;
    const std::size_t first = start_fits ? view.byteOffset + acc.byteOffset : view_end;
    const std::size_t room = view_end - first;
    const bool fits = start_fits && element <= room && (count - 1) <= (room - element) / stride;
    if (!fits)
        return fail(acc_name + " needs " + std::to_string(count) + " elements of " + std::to_string(element) +
                    " bytes (stride " + std::to_string(stride) + ") from byte " + std::to_string(view.byteOffset) +
                    " + " + std::to_string(acc.byteOffset) + " but its buffer view holds " +
                    std::to_string(view.byteLength) + " bytes and the buffer " + std::to_string(size));
    out.assign(total, 0.0f);
    for (std::size_t e = 0; e < count; ++e) {
        const unsigned char* p = data.data() + first + e * stride;
        for (int c = 0; c < components; ++c) {
            const unsigned char* q = p + c * comp_size;
            float v = 0.0f;
            switch (acc.componentType) {
            case TINYGLTF_COMPONENT_TYPE_FLOAT: std::memcpy(&v, q, 4); break;
            case TINYGLTF_COMPONENT_TYPE_BYTE: {
                std::int8_t i;
                std::memcpy(&i, q, 1);
                v = std::max(static_cast<float>(i) / 127.0f, -1.0f);
                break;
            }
            case TINYGLTF_COMPONENT_TYPE_UNSIGNED_BYTE: v = static_cast<float>(*q) / 255.0f; break;
            case TINYGLTF_COMPONENT_TYPE_SHORT: {
                std::int16_t i;
                std::memcpy(&i, q, 2);
                v = std::max(static_cast<float>(i) / 32767.0f, -1.0f);
                break;
            }
            default: {
                std::uint16_t i;
                std::memcpy(&i, q, 2);
                v = static_cast<float>(i) / 65535.0f;
                break;
            }
            }
            out[e * static_cast<std::size_t>(components) + static_cast<std::size_t>(c)] = v;
        }
    }
    return {};
}

/// Why a node's transform or weight `v` cannot be stored (the rule of key values,
/// docs/resource.md "Limits"), or nullptr.
inline const char* gltf_bad_number(double v) noexcept {
    if (!std::isfinite(v) || !is_finite(static_cast<float>(v))) return "is not a finite float";
    if (std::fabs(v) > static_cast<double>(max_key_magnitude)) return "lies beyond +-1e18";
    return nullptr;
}

/// The node's local transform, every number checked as key values are: `label` names the
/// node in the error.
inline status gltf_local_transform(const tinygltf::Node& n, const std::string& label, transform& t) {
    const auto check = [&](const std::vector<double>& values, const char* field) -> status {
        for (std::size_t i = 0; i < values.size(); ++i)
            if (const char* why = gltf_bad_number(values[i]))
                return {errc::parse_error, label + ": " + field + "[" + std::to_string(i) +
                                               "] = " + std::to_string(values[i]) + " " + why};
        return {};
    };
    t = transform{};
    if (n.matrix.size() == 16) {
        if (auto s = check(n.matrix, "matrix"); !s) return s;
        // Column-major 4x4 without shear: translation, then per-axis scale, then rotation.
        glm::mat4 m;
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) m[c][r] = static_cast<float>(n.matrix[static_cast<std::size_t>(c * 4 + r)]);
        t.position = glm::vec3(m[3]);
        glm::mat3 rs(m);
        t.scale = {glm::length(rs[0]), glm::length(rs[1]), glm::length(rs[2])};
        if (glm::determinant(rs) < 0.0f) t.scale.x = -t.scale.x;
        bool flat = false;  // an axis of scale 0 leaves the rotation undetermined
        for (int c = 0; c < 3; ++c) {
            if (t.scale[c] != 0.0f)
                rs[c] /= t.scale[c];
            else
                flat = true;
        }
        const glm::quat q = glm::quat_cast(rs);
        if (is_finite(q) && q != glm::quat(0.0f, 0.0f, 0.0f, 0.0f))
            t.rotation = anim::detail::normalize_rotation(q);
        else if (flat)
            t.rotation = glm::quat(1.0f, 0.0f, 0.0f, 0.0f);
        else
            return {errc::parse_error, label + ": matrix does not decompose into a rotation"};
        if (!is_finite(t.scale) || !anim::detail::within_key_bound(t.scale))
            return {errc::parse_error, label + ": matrix has an axis longer than 1e18"};
        return {};
    }
    if (auto s = check(n.translation, "translation"); !s) return s;
    if (auto s = check(n.rotation, "rotation"); !s) return s;
    if (auto s = check(n.scale, "scale"); !s) return s;
    if (n.translation.size() == 3)
        t.position = {static_cast<float>(n.translation[0]), static_cast<float>(n.translation[1]),
                      static_cast<float>(n.translation[2])};
    if (n.rotation.size() == 4) {  // glTF stores x, y, z, w
        const glm::quat q(static_cast<float>(n.rotation[3]), static_cast<float>(n.rotation[0]),
                          static_cast<float>(n.rotation[1]), static_cast<float>(n.rotation[2]));
        if (q == glm::quat(0.0f, 0.0f, 0.0f, 0.0f))
            return {errc::parse_error, label + ": rotation is the zero quaternion"};
        t.rotation = anim::detail::normalize_rotation(q);
    }
    if (n.scale.size() == 3)
        t.scale = {static_cast<float>(n.scale[0]), static_cast<float>(n.scale[1]), static_cast<float>(n.scale[2])};
    return {};
}

inline std::size_t gltf_morph_count(const tinygltf::Model& m, const tinygltf::Node& n) {
    if (n.mesh < 0 || static_cast<std::size_t>(n.mesh) >= m.meshes.size()) return 0;
    const tinygltf::Mesh& mesh = m.meshes[static_cast<std::size_t>(n.mesh)];
    std::size_t count = mesh.weights.size();
    for (const auto& p : mesh.primitives) count = std::max(count, p.targets.size());
    return count;
}

template <class T>
void split_cubic(const std::vector<T>& raw, imported_channel<T>& out) {
    // CUBICSPLINE output: per key in-tangent, value, out-tangent.
    const std::size_t n = raw.size() / 3;
    out.in_tangents.resize(n), out.values.resize(n), out.out_tangents.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        out.in_tangents[k] = raw[3 * k];
        out.values[k] = raw[3 * k + 1];
        out.out_tangents[k] = raw[3 * k + 2];
    }
}

/// Skin `skin`'s inverse bind matrices, one per joint: identity without an accessor (glTF
/// 2.0), else a FLOAT MAT4 accessor of exactly as many elements, all finite (docs/io.md).
inline status gltf_inverse_binds(const tinygltf::Model& m, int skin_index, const std::string& source,
                                 std::size_t input_bytes, std::vector<glm::mat4>& out) {
    const tinygltf::Skin& skin = m.skins[static_cast<std::size_t>(skin_index)];
    const std::string where =
        source + ": skin #" + std::to_string(skin_index) + (skin.name.empty() ? "" : " '" + skin.name + "'");
    out.assign(skin.joints.size(), glm::mat4(1.0f));
    if (skin.inverseBindMatrices < 0) return {};
    std::vector<float> raw;
    if (auto st = read_gltf_floats(m, skin.inverseBindMatrices, 16, raw, where + " inverseBindMatrices", input_bytes);
        !st)
        return st;
    if (m.accessors[static_cast<std::size_t>(skin.inverseBindMatrices)].componentType != TINYGLTF_COMPONENT_TYPE_FLOAT)
        return {errc::parse_error, where + ": inverseBindMatrices must be FLOAT"};
    if (raw.size() != 16 * skin.joints.size())
        return {errc::parse_error, where + ": " + std::to_string(raw.size() / 16) + " inverse bind matrices for " +
                                       std::to_string(skin.joints.size()) + " joints"};
    for (std::size_t j = 0; j < out.size(); ++j)
        for (int c = 0; c < 4; ++c)
            for (int r = 0; r < 4; ++r) {
                const float v = raw[16 * j + static_cast<std::size_t>(c * 4 + r)];  // column-major
                if (!is_finite(v))
                    return {errc::non_finite, where + ": inverse bind matrix #" + std::to_string(j) + " (joint node #" +
                                                  std::to_string(skin.joints[j]) + ") is not finite"};
                out[j][c][r] = v;
            }
    return {};
}

/// Everything after tinygltf has parsed the file: checked and planned, then committed.
/// `file_bytes`: the size of the file image tinygltf parsed (with its buffers, what the file
/// can back: see read_gltf_floats).
template <class ValueTypes>
result<basic_read_result<ValueTypes>> read_gltf_model(const tinygltf::Model& m, const std::string& source,
                                                      const import_options& options, std::size_t file_bytes) {
    auto fail = [&](std::string why) { return status{errc::parse_error, source + ": " + std::move(why)}; };
    const std::size_t node_count = m.nodes.size();
    std::size_t input_bytes = file_bytes;
    for (const auto& b : m.buffers) input_bytes += b.data.size();
    auto node_label = [&](std::size_t i) {
        return "node #" + std::to_string(i) + (m.nodes[i].name.empty() ? std::string() : " '" + m.nodes[i].name + "'");
    };

    // Scene roots: the default scene, else the first, else every node without a parent.
    std::vector<int> roots;
    const int scene_index = m.defaultScene >= 0 ? m.defaultScene : (m.scenes.empty() ? -1 : 0);
    if (scene_index >= 0) {
        if (static_cast<std::size_t>(scene_index) >= m.scenes.size())
            return fail("the default scene #" + std::to_string(scene_index) + " does not exist");
        roots = m.scenes[static_cast<std::size_t>(scene_index)].nodes;
    }
    std::vector<int> parent_of(node_count, -1);
    for (std::size_t i = 0; i < node_count; ++i)
        for (int c : m.nodes[i].children) {
            if (c < 0 || static_cast<std::size_t>(c) >= node_count)
                return fail(node_label(i) + " has child #" + std::to_string(c) + " which does not exist");
            if (parent_of[static_cast<std::size_t>(c)] != -1 || static_cast<std::size_t>(c) == i)
                return fail(node_label(static_cast<std::size_t>(c)) + " has more than one parent");
            parent_of[static_cast<std::size_t>(c)] = static_cast<int>(i);
        }
    if (scene_index < 0)
        for (std::size_t i = 0; i < node_count; ++i)
            if (parent_of[i] < 0) roots.push_back(static_cast<int>(i));

    // Plan: the scene's nodes depth-first; one root (docs/io.md, "Root and names"): the
    // scene's only root node, else an added node "ROOT" over the several roots.
    scene_plan plan;
    const std::size_t top = roots.size() > 1 ? 0 : npos;
    if (roots.size() > 1) {
        plan.add("ROOT", transform{}, npos);
        plan.nodes.back().file_index = npos;
    }
    std::vector<std::size_t> plan_of(node_count, npos);
    struct pending {
        int node;
        std::size_t parent_plan;
        std::size_t level;  // 1 for a root of the scene
    };
    std::vector<pending> stack;
    for (auto it = roots.rbegin(); it != roots.rend(); ++it) stack.push_back({*it, top, 1});
    while (!stack.empty()) {
        const auto [gi, parent_plan, level] = stack.back();
        stack.pop_back();
        if (gi < 0 || static_cast<std::size_t>(gi) >= node_count)
            return fail("the scene refers to node #" + std::to_string(gi) + " which does not exist");
        const auto g = static_cast<std::size_t>(gi);
        if (plan_of[g] != npos) return fail(node_label(g) + " appears twice in the scene (a cycle or a shared node)");
        // The same bound as every reader's (docs/io.md, "Limits").
        if (level > max_node_depth)
            return fail(node_label(g) + " is nested deeper than " + std::to_string(max_node_depth) + " levels");
        const tinygltf::Node& n = m.nodes[g];
        transform local;
        if (auto st = gltf_local_transform(n, source + ": " + node_label(g), local); !st) return st;
        // Unnamed: "node<g>", made unique with the other names (scene_plan::make_names_unique).
        plan_of[g] = plan.add(n.name, local, parent_plan, g, g);
        for (auto c = n.children.rbegin(); c != n.children.rend(); ++c) stack.push_back({*c, plan_of[g], level + 1});
    }
    const std::vector<std::string> file_names = plan.names();
    plan.make_names_unique();
    auto track_name = [&](std::size_t g) {
        return plan_of[g] != npos ? plan.nodes[plan_of[g]].name
                                  : (m.nodes[g].name.empty() ? "node" + std::to_string(g) : m.nodes[g].name);
    };

    // Models: skins (joints become bones) and morph targets on the node carrying the mesh.
    for (std::size_t g = 0; g < node_count; ++g) {
        if (plan_of[g] == npos) continue;
        const tinygltf::Node& n = m.nodes[g];
        if (n.mesh >= 0 && static_cast<std::size_t>(n.mesh) >= m.meshes.size())
            return fail(node_label(g) + " refers to mesh #" + std::to_string(n.mesh) + " which does not exist");
        planned_node& p = plan.nodes[plan_of[g]];
        const std::size_t morphs = gltf_morph_count(m, n);
        if (morphs > 0) {
            p.has_model = true;
            p.morph_weights.assign(morphs, 0.0f);
            const auto& initial = n.weights.empty() ? m.meshes[static_cast<std::size_t>(n.mesh)].weights : n.weights;
            for (std::size_t k = 0; k < std::min(morphs, initial.size()); ++k) {
                if (const char* why = gltf_bad_number(initial[k]))
                    return fail(node_label(g) + ": morph weight #" + std::to_string(k) + " = " +
                                std::to_string(initial[k]) + " " + why +
                                (n.weights.empty() ? " (the weights of its mesh)" : ""));
                p.morph_weights[k] = static_cast<float>(initial[k]);
            }
        }
        if (n.skin >= 0) {
            if (static_cast<std::size_t>(n.skin) >= m.skins.size())
                return fail(node_label(g) + " refers to skin #" + std::to_string(n.skin) + " which does not exist");
            p.has_model = true;
            const tinygltf::Skin& skin = m.skins[static_cast<std::size_t>(n.skin)];
            for (int j : skin.joints) {
                if (j < 0 || static_cast<std::size_t>(j) >= node_count || plan_of[static_cast<std::size_t>(j)] == npos)
                    return fail("skin #" + std::to_string(n.skin) + " has joint #" + std::to_string(j) +
                                " which is not a node of the scene");
                p.bones.push_back(plan_of[static_cast<std::size_t>(j)]);
            }
            if (auto st = gltf_inverse_binds(m, n.skin, source, input_bytes, p.inverse_binds); !st) return st;
        }
    }

    basic_read_result<ValueTypes> result_out;
    if (options.import_animations) {
        // Track of each node in the current animation; made once and reset per animation
        // where it was set, so many animations over many nodes stay linear in the file.
        std::vector<std::size_t> track_of(node_count, npos);
        std::vector<std::size_t> tracked;
        for (std::size_t ai = 0; ai < m.animations.size(); ++ai) {
            const tinygltf::Animation& src = m.animations[ai];
            imported_animation out;
            out.name = src.name.empty() ? "animation" + std::to_string(ai) : src.name;
            for (const std::size_t g : tracked) track_of[g] = npos;
            tracked.clear();
            for (std::size_t ci = 0; ci < src.channels.size(); ++ci) {
                const tinygltf::AnimationChannel& ch = src.channels[ci];
                const std::string where = "animation '" + out.name + "' channel #" + std::to_string(ci);
                if (ch.target_node < 0 || static_cast<std::size_t>(ch.target_node) >= node_count)
                    return fail(where + " targets node #" + std::to_string(ch.target_node) + " which does not exist");
                if (ch.sampler < 0 || static_cast<std::size_t>(ch.sampler) >= src.samplers.size())
                    return fail(where + " uses sampler #" + std::to_string(ch.sampler) + " which does not exist");
                const auto g = static_cast<std::size_t>(ch.target_node);
                const tinygltf::AnimationSampler& s = src.samplers[static_cast<std::size_t>(ch.sampler)];
                interpolation mode;
                if (s.interpolation == "LINEAR" || s.interpolation.empty())
                    mode = interpolation::linear;
                else if (s.interpolation == "STEP")
                    mode = interpolation::step;
                else if (s.interpolation == "CUBICSPLINE")
                    mode = interpolation::cubic;
                else
                    return fail(where + ": unknown interpolation '" + s.interpolation + "'");
                const std::size_t per_key = mode == interpolation::cubic ? 3 : 1;

                std::vector<float> times;
                if (auto st = read_gltf_floats(m, s.input, 1, times, source + ": " + where + " input", input_bytes);
                    !st)
                    return st;
                // Negative times are shifted by the rule of every reader (build_animation).
                for (std::size_t k = 0; k < times.size(); ++k)
                    if (!is_finite(times[k]))
                        return status{errc::non_finite, source + ": " + where + " input key #" + std::to_string(k) +
                                                            " has a non-finite time"};
                const std::string& path = ch.target_path;
                if (path == "weights") {
                    const std::size_t morphs = gltf_morph_count(m, m.nodes[g]);
                    if (morphs == 0)
                        return fail(where + " animates the weights of " + node_label(g) +
                                    " which has no morph targets");
                    std::vector<float> raw;
                    if (auto st = read_gltf_floats(m, s.output, 1, raw, source + ": " + where + " output", input_bytes);
                        !st)
                        return st;
                    if (raw.size() != times.size() * per_key * morphs)
                        return fail(where + " output has " + std::to_string(raw.size()) + " values, expected " +
                                    std::to_string(times.size() * per_key * morphs) + " (" +
                                    std::to_string(times.size()) + " keys x " + std::to_string(morphs) +
                                    " morph targets" + (per_key == 3 ? " x 3)" : ")"));
                    if (plan_of[g] == npos) continue;  // not in the scene: no model to drive
                    const std::string prefix = plan.path_from_root(plan_of[g]) + "@AnimatedModel/Morphs/";
                    for (std::size_t t = 0; t < morphs; ++t) {
                        imported_float_track track;
                        track.name = prefix + std::to_string(t);
                        track.keys.mode = mode;
                        track.keys.times = times;
                        std::vector<float> column(times.size() * per_key);
                        // Layout: per key (per element of the cubic triple) all targets.
                        for (std::size_t k = 0; k < times.size() * per_key; ++k) column[k] = raw[k * morphs + t];
                        if (mode == interpolation::cubic)
                            split_cubic(column, track.keys);
                        else
                            track.keys.values = std::move(column);
                        out.floats.push_back(std::move(track));
                    }
                    continue;
                }
                const bool is_rotation = path == "rotation";
                if (!is_rotation && path != "translation" && path != "scale")
                    return fail(where + ": unknown target path '" + path + "'");
                std::vector<float> raw;
                const int comps = is_rotation ? 4 : 3;
                if (auto st = read_gltf_floats(m, s.output, comps, raw, source + ": " + where + " output", input_bytes);
                    !st)
                    return st;
                if (raw.size() != times.size() * per_key * static_cast<std::size_t>(comps))
                    return fail(where + " output has " + std::to_string(raw.size() / static_cast<std::size_t>(comps)) +
                                " elements for " + std::to_string(times.size()) + " keys" +
                                (per_key == 3 ? " (CUBICSPLINE needs 3 per key)" : ""));
                if (track_of[g] == npos) {
                    track_of[g] = out.transforms.size();
                    tracked.push_back(g);
                    out.transforms.emplace_back();
                    out.transforms.back().name = track_name(g);
                }
                imported_transform_track& track = out.transforms[track_of[g]];
                auto fill = [&](auto& channel, auto convert) -> status {
                    if (channel.present())
                        return fail(where + ": a second channel animates " + path + " of " + node_label(g));
                    using T = typename std::decay_t<decltype(channel.values)>::value_type;
                    std::vector<T> values(raw.size() / static_cast<std::size_t>(comps));
                    for (std::size_t e = 0; e < values.size(); ++e)
                        values[e] = convert(&raw[e * static_cast<std::size_t>(comps)]);
                    channel.mode = mode;
                    channel.times = times;
                    if (mode == interpolation::cubic)
                        split_cubic(values, channel);
                    else
                        channel.values = std::move(values);
                    return {};
                };
                auto vec3 = [](const float* p) { return glm::vec3(p[0], p[1], p[2]); };
                status st;
                if (is_rotation)
                    st = fill(track.rotation, [](const float* p) { return glm::quat(p[3], p[0], p[1], p[2]); });
                else if (path == "translation")
                    st = fill(track.position, vec3);
                else
                    st = fill(track.scale, vec3);
                if (!st) return st;
            }
            out.length = 0.0f;  // the last key (build_animation)
            auto built = build_animation<ValueTypes>(out, source, result_out.warnings);
            if (!built) return built.error();
            result_out.animations.push_back(std::move(*built));
        }
    }
    result_out.skeleton = plan.to_skeleton(file_names);
    return result_out;
}

// The GLB container checked before tinygltf sees it: header, version 2, declared length
// within the data, and a first chunk that is JSON and fits.
inline status check_glb_container(std::span<const std::byte> bytes, const std::string& source) {
    auto fail = [&](std::string why) { return status{errc::parse_error, source + ": " + std::move(why)}; };
    auto u32 = [&](std::size_t at) {
        std::uint32_t v = 0;
        for (int i = 3; i >= 0; --i) v = (v << 8) | static_cast<std::uint32_t>(bytes[at + static_cast<std::size_t>(i)]);
        return v;
    };
    if (bytes.size() < 20)
        return fail("truncated: a GLB file needs at least 20 bytes, it has " + std::to_string(bytes.size()));
    if (std::memcmp(bytes.data(), "glTF", 4) != 0) return fail("not a GLB file (no 'glTF' magic)");
    if (u32(4) != 2) return fail("GLB version " + std::to_string(u32(4)) + " (only 2 is glTF 2.0)");
    const std::uint32_t length = u32(8);
    if (length < 20)
        return fail("the header declares " + std::to_string(length) + " bytes, less than a header and a chunk");
    if (length > bytes.size())
        return fail("truncated: the header declares " + std::to_string(length) + " bytes, the file has " +
                    std::to_string(bytes.size()));
    const std::uint32_t json_length = u32(12);
    if (u32(16) != 0x4E4F534Au) return fail("the first GLB chunk is not JSON");
    if (json_length > length - 20)
        return fail("the JSON chunk declares " + std::to_string(json_length) + " bytes, more than the file holds");
    return {};
}

}  // namespace detail

/// Reads a glTF 2.0 file image held in memory, no scene involved (docs/io.md, "Scene-free
/// reads"); `source_name` prefixes errors, `base_dir` resolves external buffer URIs (.gltf).
/// Binary (GLB) when it starts with "glTF".
template <class ValueTypes = default_value_types>
result<basic_read_result<ValueTypes>> read_gltf_memory(std::span<const std::byte> bytes, const std::string& source_name,
                                                       const std::string& base_dir,
                                                       const import_options& options = {}) {
    tinygltf::TinyGLTF loader;
    loader.SetImageLoader(&detail::skip_gltf_image, nullptr);
    tinygltf::Model model;
    std::string err, warn;
    bool ok;
    const bool binary = bytes.size() >= 4 && std::memcmp(bytes.data(), "glTF", 4) == 0;
    if (binary) {
        if (auto s = detail::check_glb_container(bytes, source_name); !s) return s;
        ok = loader.LoadBinaryFromMemory(&model, &err, &warn, reinterpret_cast<const unsigned char*>(bytes.data()),
                                         static_cast<unsigned int>(bytes.size()), base_dir);
    } else {
        const std::string text(reinterpret_cast<const char*>(bytes.data()), bytes.size());
        ok = loader.LoadASCIIFromString(&model, &err, &warn, text.c_str(), static_cast<unsigned int>(text.size()),
                                        base_dir);
    }
    if (!ok) {
        while (!err.empty() && (err.back() == '\n' || err.back() == '\r')) err.pop_back();
        return status{errc::parse_error,
                      source_name + ": tinygltf: " + (err.empty() ? std::string("cannot parse the file") : err)};
    }
    return detail::read_gltf_model<ValueTypes>(model, source_name, options, bytes.size());
}

/// Reads a .gltf (with its buffers) or .glb file, no scene involved.
template <class ValueTypes = default_value_types>
result<basic_read_result<ValueTypes>> read_gltf(const std::string& path, const import_options& options = {}) {
    const auto bytes = detail::read_file_bytes(path);
    if (!bytes) return bytes.error();
    const std::size_t slash = path.find_last_of("/\\");
    const std::string base_dir = slash == std::string::npos ? std::string(".") : path.substr(0, slash);
    return read_gltf_memory<ValueTypes>(std::as_bytes(std::span<const char>(*bytes)), path, base_dir, options);
}

/// read_gltf_memory, then the node tree created under `parent`, which must be a node of
/// `scene`. On error nothing is created.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_gltf_memory(std::span<const std::byte> bytes,
                                                           const std::string& source_name, const std::string& base_dir,
                                                           basic_scene<ValueTypes>& scene,
                                                           basic_scene_node<ValueTypes>& parent,
                                                           const import_options& options = {}) {
    if (auto s = detail::check_parent(scene, parent, source_name); !s) return s;
    return detail::import_into(read_gltf_memory<ValueTypes>(bytes, source_name, base_dir, options), parent, options);
}

/// import_gltf_memory under the scene's root.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_gltf_memory(std::span<const std::byte> bytes,
                                                           const std::string& source_name, const std::string& base_dir,
                                                           basic_scene<ValueTypes>& scene,
                                                           const import_options& options = {}) {
    return import_gltf_memory(bytes, source_name, base_dir, scene, scene.root(), options);
}

/// Imports a .gltf (with its buffers) or .glb file under `parent`, a node of `scene`.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_gltf(const std::string& path, basic_scene<ValueTypes>& scene,
                                                    basic_scene_node<ValueTypes>& parent,
                                                    const import_options& options = {}) {
    if (auto s = detail::check_parent(scene, parent, path); !s) return s;
    return detail::import_into(read_gltf<ValueTypes>(path, options), parent, options);
}

/// import_gltf under the scene's root.
template <class ValueTypes>
result<basic_import_result<ValueTypes>> import_gltf(const std::string& path, basic_scene<ValueTypes>& scene,
                                                    const import_options& options = {}) {
    return import_gltf(path, scene, scene.root(), options);
}

}  // namespace anim::io
