// SPDX-License-Identifier: MIT
#pragma once
// The value types of Urho3D / rbfx variant tracks and triggers in the binary .ani format: a
// one-byte type id followed by the value's data. Maps those ids onto anim's value types.

#include <anim/core/config.hpp>
#include <anim/core/math.hpp>
#include <anim/io/detail/byte_reader.hpp>
#include <anim/io/detail/byte_writer.hpp>
#include <anim/resource/animation.hpp>

#include <cstdint>
#include <string>
#include <variant>

// Only the .ani reader and writer use these, and they are defined only where
// ANIM_COMPILED_DEFINITIONS is 1 (docs/build_modes.md, "What is compiled where").
#if ANIM_COMPILED_DEFINITIONS
namespace anim::io::detail {

// Urho3D's VariantType numbering (the ids stored in the file).
enum class urho_type : std::uint8_t {
    none = 0,
    int32 = 1,
    boolean = 2,
    float32 = 3,
    vector2 = 4,
    vector3 = 5,
    vector4 = 6,
    quaternion = 7,
    colour = 8,
    string = 9,
    int_vector2 = 17,
    float64 = 22,
    int_vector3 = 25,
    int64 = 26,
};

inline const char* urho_type_name(std::uint8_t id) noexcept {
    switch (id) {
    case 0: return "None";
    case 1: return "Int";
    case 2: return "Bool";
    case 3: return "Float";
    case 4: return "Vector2";
    case 5: return "Vector3";
    case 6: return "Vector4";
    case 7: return "Quaternion";
    case 8: return "Color";
    case 9: return "String";
    case 10: return "Buffer";
    case 12: return "ResourceRef";
    case 13: return "ResourceRefList";
    case 14: return "VariantVector";
    case 15: return "VariantMap";
    case 16: return "IntRect";
    case 17: return "IntVector2";
    case 19: return "Matrix3";
    case 20: return "Matrix3x4";
    case 21: return "Matrix4";
    case 22: return "Double";
    case 23: return "StringVector";
    case 24: return "Rect";
    case 25: return "IntVector3";
    case 26: return "Int64";
    default: return "unknown";
    }
}

/// Index in anim::default_value_types of the type stored as `id`, or npos when anim has no
/// equivalent.
inline std::size_t value_index_of(std::uint8_t id) noexcept {
    using L = default_value_types;
    switch (static_cast<urho_type>(id)) {
    case urho_type::int32: return L::index_of<int>;
    case urho_type::boolean: return L::index_of<bool>;
    case urho_type::float32: return L::index_of<float>;
    case urho_type::vector2: return L::index_of<glm::vec2>;
    case urho_type::vector3: return L::index_of<glm::vec3>;
    case urho_type::vector4: return L::index_of<glm::vec4>;
    case urho_type::quaternion: return L::index_of<glm::quat>;
    case urho_type::colour: return L::index_of<colour>;
    case urho_type::string: return L::index_of<std::string>;
    case urho_type::int_vector2: return L::index_of<glm::ivec2>;
    case urho_type::float64: return L::index_of<double>;
    case urho_type::int_vector3: return L::index_of<glm::ivec3>;
    case urho_type::int64: return L::index_of<std::int64_t>;
    default: return npos;
    }
}

template <class T>
constexpr urho_type urho_type_of() noexcept {
    if constexpr (std::is_same_v<T, int>)
        return urho_type::int32;
    else if constexpr (std::is_same_v<T, bool>)
        return urho_type::boolean;
    else if constexpr (std::is_same_v<T, float>)
        return urho_type::float32;
    else if constexpr (std::is_same_v<T, glm::vec2>)
        return urho_type::vector2;
    else if constexpr (std::is_same_v<T, glm::vec3>)
        return urho_type::vector3;
    else if constexpr (std::is_same_v<T, glm::vec4>)
        return urho_type::vector4;
    else if constexpr (std::is_same_v<T, glm::quat>)
        return urho_type::quaternion;
    else if constexpr (std::is_same_v<T, colour>)
        return urho_type::colour;
    else if constexpr (std::is_same_v<T, std::string>)
        return urho_type::string;
    else if constexpr (std::is_same_v<T, glm::ivec2>)
        return urho_type::int_vector2;
    else if constexpr (std::is_same_v<T, double>)
        return urho_type::float64;
    else if constexpr (std::is_same_v<T, glm::ivec3>)
        return urho_type::int_vector3;
    else if constexpr (std::is_same_v<T, std::int64_t>)
        return urho_type::int64;
    else
        return urho_type::none;
}

inline glm::vec3 read_vec3(byte_reader& in, std::string_view what) {
    glm::vec3 v;
    for (int i = 0; i < 3; ++i) v[i] = in.f32(what);
    return v;
}
/// Quaternions are stored w, x, y, z.
inline glm::quat read_quat(byte_reader& in, std::string_view what) {
    const float w = in.f32(what), x = in.f32(what), y = in.f32(what), z = in.f32(what);
    return {w, x, y, z};
}
inline void write_vec3(byte_writer& out, const glm::vec3& v) {
    for (int i = 0; i < 3; ++i) out.f32(v[i]);
}
inline void write_quat(byte_writer& out, const glm::quat& q) { out.f32(q.w), out.f32(q.x), out.f32(q.y), out.f32(q.z); }

/// Reads one value of the anim type at `type_index` (from value_index_of). `V` is
/// default_value_types::variant; a template parameter so that the variant's constructors are
/// instantiated only in units that read files (docs/benchmarks.md, "Compile time (2026-12-25)").
template <class V>
V read_value(byte_reader& in, std::size_t type_index, std::string_view what) {
    using L = default_value_types;
    switch (type_index) {
    case L::index_of<int>: return V(in.i32(what));
    case L::index_of<bool>: return V(in.u8(what) != 0);
    case L::index_of<float>: return V(in.f32(what));
    case L::index_of<glm::vec2>: {
        const float x = in.f32(what), y = in.f32(what);
        return V(glm::vec2(x, y));
    }
    case L::index_of<glm::vec3>: return V(read_vec3(in, what));
    case L::index_of<glm::vec4>: {
        glm::vec4 v;
        for (int i = 0; i < 4; ++i) v[i] = in.f32(what);
        return V(v);
    }
    case L::index_of<glm::quat>: return V(read_quat(in, what));
    case L::index_of<colour>: {
        colour c;
        c.r = in.f32(what), c.g = in.f32(what), c.b = in.f32(what), c.a = in.f32(what);
        return V(c);
    }
    case L::index_of<std::string>: return V(in.cstring(what));
    case L::index_of<glm::ivec2>: {
        const int x = in.i32(what), y = in.i32(what);
        return V(glm::ivec2(x, y));
    }
    case L::index_of<double>: return V(in.f64(what));
    case L::index_of<glm::ivec3>: {
        const int x = in.i32(what), y = in.i32(what), z = in.i32(what);
        return V(glm::ivec3(x, y, z));
    }
    case L::index_of<std::int64_t>: return V(static_cast<std::int64_t>(in.u64(what)));
    default: in.fail(std::string(what) + ": unsupported value type"); return V{};
    }
}

/// Smallest number of bytes a value of the type takes (strings: the terminator).
inline std::size_t min_value_bytes(std::size_t type_index) noexcept {
    using L = default_value_types;
    switch (type_index) {
    case L::index_of<bool>:
    case L::index_of<std::string>: return 1;
    case L::index_of<int>:
    case L::index_of<float>: return 4;
    case L::index_of<glm::vec2>:
    case L::index_of<glm::ivec2>:
    case L::index_of<double>:
    case L::index_of<std::int64_t>: return 8;
    case L::index_of<glm::vec3>:
    case L::index_of<glm::ivec3>: return 12;
    default: return 16;
    }
}

/// Writes a value; returns false for a type the format cannot hold (a user-extended list).
template <class Variant>
bool write_value(byte_writer& out, const Variant& value) {
    return std::visit(
        [&]<class T>(const T& v) {
            if constexpr (std::is_same_v<T, int>)
                out.i32(v);
            else if constexpr (std::is_same_v<T, bool>)
                out.u8(v ? 1 : 0);
            else if constexpr (std::is_same_v<T, float>)
                out.f32(v);
            else if constexpr (std::is_same_v<T, glm::vec2>)
                out.f32(v.x), out.f32(v.y);
            else if constexpr (std::is_same_v<T, glm::vec3>)
                write_vec3(out, v);
            else if constexpr (std::is_same_v<T, glm::vec4>)
                out.f32(v.x), out.f32(v.y), out.f32(v.z), out.f32(v.w);
            else if constexpr (std::is_same_v<T, glm::quat>)
                write_quat(out, v);
            else if constexpr (std::is_same_v<T, colour>)
                out.f32(v.r), out.f32(v.g), out.f32(v.b), out.f32(v.a);
            else if constexpr (std::is_same_v<T, std::string>)
                out.cstring(v);
            else if constexpr (std::is_same_v<T, glm::ivec2>)
                out.i32(v.x), out.i32(v.y);
            else if constexpr (std::is_same_v<T, double>)
                out.f64(v);
            else if constexpr (std::is_same_v<T, glm::ivec3>)
                out.i32(v.x), out.i32(v.y), out.i32(v.z);
            else if constexpr (std::is_same_v<T, std::int64_t>)
                out.u64(static_cast<std::uint64_t>(v));
            else
                return false;
            return true;
        },
        value);
}

template <class Variant>
std::uint8_t urho_type_of_value(const Variant& value) {
    return std::visit([]<class T>(const T&) { return static_cast<std::uint8_t>(urho_type_of<T>()); }, value);
}

}  // namespace anim::io::detail
#endif
