// Import of a 20 MB motion-capture file: 01_01.bvh (assimp-testmodels) with its frames
// repeated until the file is about 20 MB, generated once in the benchmark's setup.
// BM_import_assimp_bvh_20mb: the whole import_assimp (assimp's parser included);
// BM_import_bvh_20mb: the same file through anim's own reader (anim/io/bvh.hpp), whole file;
// BM_convert_assimp_bvh_20mb: only anim's part (aiScene -> animation + nodes).
// BM_read_ani_20mb: the same motion written as .ani and read back.
#include <anim/io/ani.hpp>
#include <anim/io/assimp.hpp>
#include <anim/io/bvh.hpp>

#include <benchmark/benchmark.h>

#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

namespace {

const std::string& big_bvh_path() {
    static const std::string path = [] {
        std::ifstream in(std::string(ANIM_ASSIMP_MODELS_DIR) + "/BVH/01_01.bvh");
        std::stringstream text;
        text << in.rdbuf();
        const std::string src = text.str();
        const std::size_t motion = src.find("MOTION");
        const std::size_t frames_line = src.find('\n', motion) + 1;     // "Frames: N"
        const std::size_t time_line = src.find('\n', frames_line) + 1;  // "Frame Time: ..."
        const std::size_t data_at = src.find('\n', time_line) + 1;
        const std::string frame_time = src.substr(time_line, data_at - time_line);
        std::string frames = src.substr(data_at);
        if (!frames.empty() && frames.back() != '\n') frames += '\n';
        const std::size_t per_copy = static_cast<std::size_t>(std::count(frames.begin(), frames.end(), '\n'));
        const std::size_t copies = (20u << 20) / frames.size() + 1;
        std::string out =
            src.substr(0, motion) + "MOTION\nFrames: " + std::to_string(per_copy * copies) + "\n" + frame_time;
        for (std::size_t i = 0; i < copies; ++i) out += frames;
        const std::string p = "import_bench_20mb.bvh";
        std::ofstream(p, std::ios::binary) << out;
        std::printf("generated %s: %.1f MB, %zu frames\n", p.c_str(), static_cast<double>(out.size()) / (1 << 20),
                    per_copy * copies);
        return p;
    }();
    return path;
}

void BM_import_assimp_bvh_20mb(benchmark::State& state) {
    const std::string& path = big_bvh_path();
    for (auto _ : state) {
        anim::scene scene;
        auto r = anim::io::import_assimp(path, scene, scene.root());
        if (!r.ok()) state.SkipWithError(r.error().message().c_str());
        benchmark::DoNotOptimize(r);
    }
}
BENCHMARK(BM_import_assimp_bvh_20mb)->Unit(benchmark::kMillisecond)->Iterations(3);

void BM_import_bvh_20mb(benchmark::State& state) {
    const std::string& path = big_bvh_path();
    for (auto _ : state) {
        anim::scene scene;
        auto r = anim::io::import_bvh(path, scene, scene.root());
        if (!r.ok()) state.SkipWithError(r.error().message().c_str());
        benchmark::DoNotOptimize(r);
    }
}
BENCHMARK(BM_import_bvh_20mb)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_convert_assimp_bvh_20mb(benchmark::State& state) {
    Assimp::Importer importer;
    const aiScene* ai = importer.ReadFile(big_bvh_path(), 0);
    if (!ai) {
        state.SkipWithError(importer.GetErrorString());
        return;
    }
    for (auto _ : state) {
        anim::scene scene;
        auto r = anim::io::import_assimp_scene(*ai, big_bvh_path(), scene.root());
        if (!r.ok()) state.SkipWithError(r.error().message().c_str());
        benchmark::DoNotOptimize(r);
    }
}
BENCHMARK(BM_convert_assimp_bvh_20mb)->Unit(benchmark::kMillisecond)->Iterations(5);

void BM_read_ani_20mb(benchmark::State& state) {
    anim::scene scene;
    auto r = anim::io::import_assimp(big_bvh_path(), scene, scene.root());
    if (!r.ok()) {
        state.SkipWithError(r.error().message().c_str());
        return;
    }
    // .ani stores one time per key for all channels: keep the rotation-only joints and
    // the hips' rotation, whose channels share their times.
    anim::animation shared("shared");
    (void)shared.set_length(r->animations[0]->length());
    for (const auto& t : r->animations[0]->transform_tracks()) {
        auto& c = shared.add_transform_track(t.name(), anim::channel::rotation);
        (void)c.set_rotation_keys(t.rotation_times(), t.rotations());
    }
    auto bytes = anim::io::write_ani(shared);
    if (!bytes.ok()) {
        state.SkipWithError(bytes.error().message().c_str());
        return;
    }
    for (auto _ : state) {
        auto a = anim::io::read_ani(*bytes, "bench.ani");
        if (!a.ok()) state.SkipWithError(a.error().message().c_str());
        benchmark::DoNotOptimize(a);
    }
    state.counters["MB"] = static_cast<double>(bytes->size()) / (1 << 20);
}
BENCHMARK(BM_read_ani_20mb)->Unit(benchmark::kMillisecond)->Iterations(5);

}  // namespace
