// Track bookkeeping: key order, track lookup and iteration, compile-time type safety of
// variant tracks, and which triggers a step of playback crosses.

#include <anim/resource/animation.hpp>

#include <doctest/doctest.h>

#include <algorithm>
#include <string>
#include <vector>

namespace {

using anim::interpolation;

const glm::quat identity(1.0f, 0.0f, 0.0f, 0.0f);

struct not_in_list {
    float v = 0.0f;
};

using float_track = anim::typed_variant_track<float, anim::animation::variant_track>;
using runtime_track = anim::animation::variant_track;

/// Whether `track.add_key(0.0f, args...)` compiles. A concept, so that the call is checked in
/// an immediate context (a plain non-dependent requires-expression would be a hard error).
template <class Track, class... Args>
concept can_add_key = requires(Track& track, Args&&... args) {
    track.add_key(0.0f, static_cast<Args&&>(args)...);
};

// A typed float track accepts exactly float...
static_assert(can_add_key<float_track, float>);
static_assert(can_add_key<float_track, const float&>);
static_assert(can_add_key<float_track, float, float, float>);
// ...and nothing that merely converts to it or is another list type.
static_assert(!can_add_key<float_track, std::string>);
static_assert(!can_add_key<float_track, const char*>);
static_assert(!can_add_key<float_track, const char (&)[2]>);
static_assert(!can_add_key<float_track, int>);
static_assert(!can_add_key<float_track, double>);
static_assert(!can_add_key<float_track, bool>);
static_assert(!can_add_key<float_track, glm::vec3>);
static_assert(!can_add_key<float_track, std::string, std::string, std::string>);
static_assert(!can_add_key<float_track, int, float, float>);
// A type outside the value type list cannot be used at all, on typed or run-time tracks.
static_assert(!can_add_key<float_track, not_in_list>);
static_assert(!can_add_key<runtime_track, not_in_list>);
static_assert(!can_add_key<runtime_track, not_in_list, not_in_list, not_in_list>);
static_assert(!runtime_track::holds_type<not_in_list>);
static_assert(runtime_track::holds_type<float> && runtime_track::holds_type<std::string>);
static_assert(!anim::animation::value_types::contains<not_in_list>);
// The run-time track accepts every list type (checked against the track's type when called).
static_assert(can_add_key<runtime_track, int>);
static_assert(can_add_key<runtime_track, std::string>);
static_assert(can_add_key<runtime_track, const char*>);
static_assert(can_add_key<runtime_track, anim::animation::value_type>);
// With a user list, types outside it are rejected, and the string convenience overload goes.
using small_list = anim::type_list<float, int>;
using small_track = anim::basic_animation<small_list>::variant_track;
static_assert(can_add_key<small_track, float>);
static_assert(!can_add_key<small_track, std::string>);
static_assert(!can_add_key<small_track, const char*>);
static_assert(!can_add_key<small_track, glm::quat>);
// Duplicate types cannot make a value type list.
static_assert(anim::value_type_list<anim::default_value_types>);
static_assert(!anim::value_type_list<anim::type_list<float, int, float>>);

/// Triggers crossed by one step, as a sorted list of their times.
std::vector<float> crossed(const std::vector<anim::trigger<int>>& triggers, float from, float to, bool forward,
                           bool wrapped, bool full_cycle, float min = 0.0f, float max = 1.0f) {
    std::vector<float> hit;
    anim::detail::for_each_crossed(std::span<const anim::trigger<int>>(triggers), from, to, forward, wrapped,
                                   full_cycle, min, max, [&](const anim::trigger<int>& t) { hit.push_back(t.time); });
    std::sort(hit.begin(), hit.end());
    return hit;
}

}  // namespace

TEST_CASE("transform keys added out of order end sorted; equal times keep insertion order") {
    anim::transform_track tr("node");
    // Insert times 2, 0, 1 (a), 1 (b), 0.5; position.x identifies each key.
    REQUIRE(tr.add_key({2.0f, {20, 0, 0}, identity}).ok());
    REQUIRE(tr.add_key({0.0f, {0, 0, 0}, identity}).ok());
    REQUIRE(tr.add_key({1.0f, {10, 0, 0}, identity}).ok());
    REQUIRE(tr.add_key({1.0f, {11, 0, 0}, identity}).ok());
    REQUIRE(tr.add_key({0.5f, {5, 0, 0}, identity}).ok());
    // add_key keys every channel in the mask (all three here).
    for (auto c : {anim::channel::position, anim::channel::rotation, anim::channel::scale}) {
        CHECK(tr.size(c) == 5);
        const std::vector<float> times(tr.times(c).begin(), tr.times(c).end());
        CHECK(times == std::vector<float>{0.0f, 0.5f, 1.0f, 1.0f, 2.0f});
    }
    std::vector<float> xs;
    for (const auto& p : tr.positions()) xs.push_back(p.x);
    CHECK(xs == std::vector<float>{0, 5, 10, 11, 20});
    // Step at t=1: the last key at or before t is the later-inserted one.
    tr.set_interpolation(interpolation::step);
    anim::transform_hint hint;
    CHECK(tr.sample(1.0f, 2.0f, false, hint).position.x == 11.0f);
    // Linear just before 1: between (0.5,5) and the first key at 1 (10): 5 + 5*0.5 at t=0.75.
    tr.set_interpolation(interpolation::linear);
    CHECK(tr.sample(0.75f, 2.0f, false, hint).position.x == doctest::Approx(7.5f));
    // Just after 1: from the second key at 1 (11) towards (2,20): 11 + 9*0.5 at t=1.5.
    CHECK(tr.sample(1.5f, 2.0f, false, hint).position.x == doctest::Approx(15.5f));
    CHECK(tr.reference().position.x == 0.0f);  // the first key by time, not by insertion
}

TEST_CASE("add_key keys only the channels in the track's mask") {
    anim::transform_track tr("node", anim::channel::position | anim::channel::scale);
    REQUIRE(tr.add_key({0.0f, {1, 0, 0}, identity, {2, 2, 2}}).ok());
    CHECK(tr.size(anim::channel::position) == 1);
    CHECK(tr.size(anim::channel::rotation) == 0);
    CHECK(tr.size(anim::channel::scale) == 1);
    CHECK(tr.keyed_channels() == (anim::channel::position | anim::channel::scale));
    // A per-channel adder keys a channel outside the mask but does not widen the mask.
    REQUIRE(tr.add_rotation_key(0.0f, identity).ok());
    CHECK(tr.size(anim::channel::rotation) == 1);
    CHECK(tr.channels() == (anim::channel::position | anim::channel::scale));
    CHECK(tr.keyed_channels() == (anim::channel::position | anim::channel::scale));
}

TEST_CASE("tangents move with their keys when inserted out of order") {
    anim::transform_track tr("node");
    anim::transform_tangents a, b, c;
    a.out_position = {1, 0, 0};
    b.out_position = {2, 0, 0};
    c.out_position = {3, 0, 0};
    REQUIRE(tr.add_key({2.0f, {}, identity}, c).ok());
    REQUIRE(tr.add_key({0.0f, {}, identity}, a).ok());
    REQUIRE(tr.add_key({1.0f, {}, identity}, b).ok());
    const auto out_x = [&](std::size_t i) { return tr.position_keys().out_tangents[i].x; };
    CHECK(out_x(0) == 1.0f);
    CHECK(out_x(1) == 2.0f);
    CHECK(out_x(2) == 3.0f);
    // A key without tangents after keys with them gets zero tangents.
    REQUIRE(tr.add_key({0.5f, {}, identity}).ok());
    CHECK(out_x(1) == 0.0f);
    CHECK(out_x(2) == 2.0f);
    CHECK(tr.rotation_keys().out_tangents.size() == 4);
    // Keys without tangents before the first key with tangents also get zeros.
    anim::transform_track late("late");
    REQUIRE(late.add_key({0.0f, {}, identity}).ok());
    CHECK_FALSE(late.has_tangents());
    REQUIRE(late.add_key({1.0f, {}, identity}, b).ok());
    REQUIRE(late.has_tangents());
    CHECK(late.position_keys().out_tangents[0] == glm::vec3(0));
    CHECK(late.rotation_keys().in_tangents[0] == glm::quat(0, 0, 0, 0));
    CHECK(late.position_keys().out_tangents[1].x == 2.0f);
    late.clear();
    CHECK(late.empty());
    CHECK_FALSE(late.has_tangents());
}

TEST_CASE("per-channel keys: each channel keeps its own sorted times and tangents") {
    anim::transform_track tr("node");
    REQUIRE(tr.add_position_key(1.0f, {1, 0, 0}).ok());
    REQUIRE(tr.add_position_key(0.0f, {0, 0, 0}).ok());
    REQUIRE(tr.add_rotation_key(0.5f, identity).ok());
    REQUIRE(tr.add_scale_key(0.25f, {1, 1, 1}, {0, 0, 0}, {3, 0, 0}).ok());
    REQUIRE(tr.add_scale_key(0.75f, {2, 2, 2}).ok());
    CHECK(std::vector<float>(tr.position_times().begin(), tr.position_times().end()) == std::vector<float>{0.0f, 1.0f});
    CHECK(std::vector<float>(tr.rotation_times().begin(), tr.rotation_times().end()) == std::vector<float>{0.5f});
    CHECK(std::vector<float>(tr.scale_times().begin(), tr.scale_times().end()) == std::vector<float>{0.25f, 0.75f});
    CHECK(tr.positions()[1] == glm::vec3(1, 0, 0));
    CHECK_FALSE(tr.has_tangents(anim::channel::position));
    CHECK_FALSE(tr.has_tangents(anim::channel::rotation));
    REQUIRE(tr.has_tangents(anim::channel::scale));
    CHECK(tr.scale_keys().out_tangents[0] == glm::vec3(3, 0, 0));
    CHECK(tr.scale_keys().out_tangents[1] == glm::vec3(0));  // added without: zero
    CHECK(tr.size(anim::channel::all) == 2);
    CHECK_FALSE(tr.empty());

    // Interpolation per channel; set_interpolation(mode) sets all three.
    tr.set_interpolation(anim::channel::scale, interpolation::cubic);
    CHECK(tr.mode(anim::channel::scale) == interpolation::cubic);
    CHECK(tr.mode(anim::channel::position) == interpolation::linear);
    CHECK(tr.mode(anim::channel::rotation) == interpolation::linear);
    CHECK(tr.scale_keys().mode == interpolation::cubic);
    tr.set_interpolation(interpolation::step);
    for (auto c : {anim::channel::position, anim::channel::rotation, anim::channel::scale})
        CHECK(tr.mode(c) == interpolation::step);

    // The reference pose is the first key of each channel.
    REQUIRE(tr.add_rotation_key(0.1f, glm::angleAxis(1.0f, glm::vec3(0, 0, 1))).ok());
    const anim::transform ref = tr.reference();
    CHECK(ref.position == glm::vec3(0, 0, 0));
    CHECK(ref.rotation == glm::angleAxis(1.0f, glm::vec3(0, 0, 1)));
    CHECK(ref.scale == glm::vec3(1, 1, 1));
    // An unkeyed channel contributes identity to the reference.
    anim::transform_track only_pos("p");
    REQUIRE(only_pos.add_position_key(0.0f, {4, 5, 6}).ok());
    CHECK(only_pos.reference() == anim::transform{{4, 5, 6}, identity, glm::vec3(1)});
}

TEST_CASE("variant keys added out of order end sorted, with their tangents") {
    anim::animation a("a");
    REQUIRE(a.set_length(3.0f).ok());
    auto tr = a.add_variant_track<float>("f", interpolation::cubic);
    REQUIRE(tr.ok());
    // Same keys as the sorted glTF case (0,1,b=2) (2,3,a=-1,b=4) (2.5,0,a=6), inserted 2, 0, 1.
    REQUIRE(tr->add_key(2.5f, 0.0f, 6.0f, 0.0f).ok());
    REQUIRE(tr->add_key(0.0f, 1.0f, 0.0f, 2.0f).ok());
    REQUIRE(tr->add_key(2.0f, 3.0f, -1.0f, 4.0f).ok());
    const auto& t = tr->track();
    const std::vector<float> times(t.times().begin(), t.times().end());
    CHECK(times == std::vector<float>{0.0f, 2.0f, 2.5f});
    const auto v = t.values<float>();
    CHECK(std::vector<float>(v.begin(), v.end()) == std::vector<float>{1.0f, 3.0f, 0.0f});
    // The tangents moved with their keys.
    REQUIRE(t.has_tangents());
    CHECK(std::get<float>(t.in_tangent(1)) == -1.0f);
    CHECK(std::get<float>(t.out_tangent(1)) == 4.0f);
    CHECK(std::get<float>(t.in_tangent(2)) == 6.0f);
    anim::frame_hint hint;
    // t=1: dt=2, s=0.5: 0.5*1 + 0.125*2*2 + 0.5*3 - 0.125*2*(-1) = 2.75
    CHECK(t.sample_as<float>(1.0f, 3.0f, false, hint) == doctest::Approx(2.75f));
    // Equal times keep insertion order in variant tracks too.
    auto s = a.add_variant_track<std::string>("s");
    REQUIRE(s.ok());
    REQUIRE(s->add_key(1.0f, std::string("first")).ok());
    REQUIRE(s->add_key(0.0f, std::string("zero")).ok());
    REQUIRE(s->add_key(1.0f, std::string("second")).ok());
    const auto sv = s->track().values<std::string>();
    CHECK(std::vector<std::string>(sv.begin(), sv.end()) == std::vector<std::string>{"zero", "first", "second"});
    CHECK(std::get<std::string>(s->track().value(1)) == "first");
    CHECK(std::get<std::string>(s->track().reference()) == "zero");
}

TEST_CASE("transform track lookup by name and hash, iteration, get-or-create") {
    anim::animation a("walk");
    CHECK(a.name() == "walk");
    CHECK(a.hash() == anim::hash_name("walk"));
    auto& hips = a.add_transform_track("hips", anim::channel::rotation);
    auto& root = a.add_transform_track("");
    REQUIRE(hips.add_key({0.0f, {}, identity}).ok());
    // References stay valid while more tracks are added.
    for (int i = 0; i < 100; ++i) (void)a.add_transform_track("bone" + std::to_string(i));
    CHECK(hips.name() == "hips");
    CHECK(hips.size(anim::channel::rotation) == 1);
    // Creating again returns the same track, channels and keys untouched.
    auto& again = a.add_transform_track("hips", anim::channel::all);
    CHECK(&again == &hips);
    CHECK(again.channels() == anim::channel::rotation);
    CHECK(again.size(anim::channel::rotation) == 1);
    CHECK(a.transform_tracks().size() == 102);
    // By name and by hash.
    CHECK(a.find_transform_track("hips") == &hips);
    CHECK(a.find_transform_track(anim::hash_name("hips")) == &hips);
    CHECK(a.find_transform_track("") == &root);
    CHECK(a.find_transform_track("bone42") == &a.transform_tracks()[44]);
    CHECK(a.find_transform_track("nope") == nullptr);
    CHECK(a.find_transform_track(anim::hash_name("nope")) == nullptr);
    CHECK(&a.add_transform_track("hips") == &hips);  // the one way to change an existing track
    CHECK(hips.hash() == anim::hash_name("hips"));
    // Iteration is in creation order.
    std::vector<std::string> names;
    for (const auto& t : a.transform_tracks()) names.push_back(t.name());
    CHECK(names[0] == "hips");
    CHECK(names[1] == "");
    CHECK(names[2] == "bone0");
    CHECK(names.back() == "bone99");
}

TEST_CASE("variant track lookup, get-or-create, and a shared name across families") {
    anim::animation a("a");
    auto f = a.add_variant_track<float>("@Light/Brightness");
    REQUIRE(f.ok());
    auto* f_ptr = &f->track();
    auto again = a.add_variant_track<float>("@Light/Brightness", interpolation::step);
    REQUIRE(again.ok());
    CHECK(&again->track() == f_ptr);
    CHECK(again->track().mode() == interpolation::linear);  // the existing track, unchanged
    auto runtime = a.add_variant_track("@Light/Brightness", anim::animation::value_types::index_of<float>);
    REQUIRE(runtime.ok());
    CHECK(*runtime == f_ptr);
    // Same name in the other family is a different track.
    auto& tt = a.add_transform_track("@Light/Brightness");
    CHECK(static_cast<const void*>(&tt) != static_cast<const void*>(f_ptr));
    CHECK(a.transform_tracks().size() == 1);
    CHECK(a.variant_tracks().size() == 1);
    // Lookups.
    CHECK(a.find_variant_track("@Light/Brightness") == f_ptr);
    CHECK(a.find_variant_track(anim::hash_name("@Light/Brightness")) == f_ptr);
    CHECK(a.find_variant_track("other") == nullptr);
    CHECK(f_ptr->type_index() == anim::animation::value_types::index_of<float>);
    CHECK(f_ptr->holds<float>());
    CHECK_FALSE(f_ptr->holds<double>());
    CHECK(std::string(f_ptr->type_name()) == "float");
    // Iteration order and type names of every default type.
    auto s = a.add_variant_track<std::string>("s");
    auto c = a.add_variant_track<anim::colour>("c");
    auto q = a.add_variant_track<glm::quat>("q");
    auto iv = a.add_variant_track<glm::ivec3>("iv");
    auto l = a.add_variant_track<std::int64_t>("l");
    REQUIRE((s.ok() && c.ok() && q.ok() && iv.ok() && l.ok()));
    std::vector<std::string> names, types;
    for (const auto& t : a.variant_tracks()) {
        names.push_back(t.name());
        types.push_back(t.type_name());
    }
    CHECK(names == std::vector<std::string>{"@Light/Brightness", "s", "c", "q", "iv", "l"});
    CHECK(types == std::vector<std::string>{"float", "string", "colour", "quat", "ivec3", "int64"});
    CHECK(std::string(runtime_track::type_name_of(99)) == "invalid type");
}

TEST_CASE("weights and tension defaults") {
    anim::transform_track tr("node");
    CHECK(tr.weight(anim::channel::position) == 1.0f);
    CHECK(tr.weight(anim::channel::rotation) == 1.0f);
    CHECK(tr.weight(anim::channel::scale) == 1.0f);
    REQUIRE(tr.set_weight(anim::channel::rotation, 0.25f).ok());
    CHECK(tr.weight(anim::channel::rotation) == 0.25f);
    CHECK(tr.weight(anim::channel::position) == 1.0f);
    REQUIRE(tr.set_weight(anim::channel::all, 0.5f).ok());
    CHECK(tr.weight(anim::channel::scale) == 0.5f);
    CHECK(tr.weight(anim::channel::rotation) == 0.5f);
    CHECK(tr.tension() == 0.5f);
    for (auto c : {anim::channel::position, anim::channel::rotation, anim::channel::scale})
        CHECK(tr.mode(c) == interpolation::linear);

    anim::animation a("a");
    auto f = a.add_variant_track<float>("f");
    REQUIRE(f.ok());
    CHECK(f->track().weight() == 1.0f);
    REQUIRE(f->track().set_weight(0.0f).ok());
    CHECK(f->track().weight() == 0.0f);
}

TEST_CASE("triggers are kept sorted") {
    anim::animation a("a");
    REQUIRE(a.set_length(1.0f).ok());
    REQUIRE(a.add_trigger(0.5f, 1).ok());
    REQUIRE(a.add_trigger(0.25f, std::string("b")).ok());
    REQUIRE(a.add_trigger(0.5f, 3.0f).ok());  // equal time: after the earlier one
    REQUIRE(a.add_trigger(0.0f, true).ok());
    const auto tr = a.triggers();
    REQUIRE(tr.size() == 4);
    CHECK(tr[0].time == 0.0f);
    CHECK(std::get<bool>(tr[0].payload));
    CHECK(std::get<std::string>(tr[1].payload) == "b");
    CHECK(std::get<int>(tr[2].payload) == 1);
    CHECK(std::get<float>(tr[3].payload) == 3.0f);
    CHECK(a.validate().ok());  // all inside [0, length]
}

TEST_CASE("for_each_crossed: start excluded, end included, both directions, wrapping") {
    const std::vector<anim::trigger<int>> tr = {{0.0f, 0}, {0.25f, 1}, {0.5f, 2}, {1.0f, 3}};
    using v = std::vector<float>;
    // Forward (from, to].
    CHECK(crossed(tr, 0.25f, 0.5f, true, false, false) == v{0.5f});
    CHECK(crossed(tr, 0.0f, 0.25f, true, false, false) == v{0.25f});  // 0 is the start: excluded
    CHECK(crossed(tr, 0.1f, 0.2f, true, false, false) == v{});
    CHECK(crossed(tr, 0.5f, 1.0f, true, false, false) == v{1.0f});
    CHECK(crossed(tr, 0.3f, 0.3f, true, false, false) == v{});  // no movement
    CHECK(crossed(tr, 0.5f, 0.5f, true, false, false) == v{});  // sitting on a trigger
    // Backward [to, from): from excluded, to included.
    CHECK(crossed(tr, 0.5f, 0.25f, false, false, false) == v{0.25f});
    CHECK(crossed(tr, 1.0f, 0.5f, false, false, false) == v{0.5f});
    CHECK(crossed(tr, 0.25f, 0.0f, false, false, false) == v{0.0f});
    CHECK(crossed(tr, 0.4f, 0.3f, false, false, false) == v{});
    // Forward wrapped: (from, max] then [min, to].
    CHECK(crossed(tr, 0.75f, 0.25f, true, true, false) == v{0.0f, 0.25f, 1.0f});
    CHECK(crossed(tr, 0.75f, 0.1f, true, true, false) == v{0.0f, 1.0f});
    CHECK(crossed(tr, 0.5f, 0.5f, true, true, false) == v{0.0f, 0.25f, 0.5f, 1.0f});  // to included
    // Backward wrapped: [min, from) then [to, max].
    CHECK(crossed(tr, 0.25f, 0.75f, false, true, false) == v{0.0f, 1.0f});
    CHECK(crossed(tr, 0.3f, 0.5f, false, true, false) == v{0.0f, 0.25f, 0.5f, 1.0f});
    CHECK(crossed(tr, 0.1f, 0.9f, false, true, false) == v{0.0f, 1.0f});
    // A whole cycle or more: every trigger once, whatever from/to say.
    CHECK(crossed(tr, 0.3f, 0.3f, true, true, true) == v{0.0f, 0.25f, 0.5f, 1.0f});
    CHECK(crossed(tr, 0.3f, 0.3f, false, true, true) == v{0.0f, 0.25f, 0.5f, 1.0f});
    // Time range narrower than the animation: triggers outside [min, max] never fire.
    const std::vector<anim::trigger<int>> wide = {{0.1f, 0}, {0.25f, 1}, {0.75f, 2}, {0.9f, 3}};
    CHECK(crossed(wide, 0.7f, 0.3f, true, true, false, 0.2f, 0.8f) == v{0.25f, 0.75f});
    CHECK(crossed(wide, 0.3f, 0.7f, false, true, false, 0.2f, 0.8f) == v{0.25f, 0.75f});
    CHECK(crossed(wide, 0.5f, 0.5f, true, true, true, 0.2f, 0.8f) == v{0.25f, 0.75f});
    // Each trigger is reported at most once per step.
    int calls = 0;
    anim::detail::for_each_crossed(std::span<const anim::trigger<int>>(tr), 0.5f, 0.5f, true, true, true, 0.0f, 1.0f,
                                   [&](const anim::trigger<int>&) { ++calls; });
    CHECK(calls == 4);
}
