// The node scenario on Ogre 1.12 (docs/benchmarks.md): no render system, a default scene
// manager, one node animation per character and clip (Ogre binds a track to one node), linear
// position and spherical rotation interpolation (the same math as anim's default), every
// state advanced by AnimationState::addTime and applied by SceneManager::_applySceneAnimations.
// Ogre blends by weighting each track's offset from the node's initial state, the closest it
// has to a weighted blend; the work per track-instance is the same.

#include "node_scenario.hpp"

#include <OGRE/Ogre.h>

#include <benchmark/benchmark.h>

#include <memory>
#include <vector>

namespace {

using namespace node_scenario;

struct ogre_scene {
    // Ogre logs to stdout by default; a suppressed default log keeps the benchmark output clean.
    Ogre::LogManager* logs = new Ogre::LogManager();
    Ogre::Log* log = logs->createLog("ogre.log", true, false, true);
    Ogre::Root* root = new Ogre::Root("", "", "");
    Ogre::SceneManager* scene = root->createSceneManager();
    std::vector<Ogre::AnimationState*> states;
    Ogre::SceneNode* probe = nullptr;

    ogre_scene() {
        for (int c = 0; c < characters; ++c) {
            Ogre::SceneNode* actor = scene->getRootSceneNode()->createChildSceneNode(character_name(c));
            std::vector<Ogre::SceneNode*> children;
            for (int n = 0; n < nodes; ++n) {
                children.push_back(actor->createChildSceneNode(character_name(c) + "/" + node_name(n)));
                children.back()->setInitialState();
            }
            probe = children.back();
            for (int a = 0; a < animations; ++a) {
                const std::string name = character_name(c) + "/" + animation_name(a);
                Ogre::Animation* clip = scene->createAnimation(name, length);
                clip->setInterpolationMode(Ogre::Animation::IM_LINEAR);
                clip->setRotationInterpolationMode(Ogre::Animation::RIM_SPHERICAL);
                for (int n = 0; n < nodes; ++n) {
                    Ogre::NodeAnimationTrack* track =
                        clip->createNodeTrack(static_cast<unsigned short>(n), children[static_cast<std::size_t>(n)]);
                    for (int k = 0; k < keys; ++k) {
                        const key in = make_key(a, n, k);
                        Ogre::TransformKeyFrame* frame = track->createNodeKeyFrame(in.time);
                        frame->setTranslate(Ogre::Vector3(in.position[0], in.position[1], in.position[2]));
                        frame->setRotation(
                            Ogre::Quaternion(in.rotation[0], in.rotation[1], in.rotation[2], in.rotation[3]));
                    }
                }
                Ogre::AnimationState* state = scene->createAnimationState(name);
                state->setEnabled(true);
                state->setLoop(true);
                state->setWeight(weights[static_cast<std::size_t>(a)]);
                states.push_back(state);
            }
        }
        scene->_applySceneAnimations();
    }
    ~ogre_scene() {
        delete root;
        delete logs;
    }
    ogre_scene(const ogre_scene&) = delete;
    ogre_scene& operator=(const ogre_scene&) = delete;
};

[[gnu::noipa]] void measured_frame_ogre(ogre_scene& s) {
    for (Ogre::AnimationState* st : s.states) st->addTime(dt);
    s.scene->_applySceneAnimations();
}

void ogre_node_scenario(benchmark::State& state) {
    ogre_scene s;
    for (auto _ : state) {
        measured_frame_ogre(s);
        benchmark::DoNotOptimize(s.probe->getPosition());
    }
    state.counters["items"] = track_instances;
}

}  // namespace

void node_scenario::run_frames_ogre(int frames) {
    ogre_scene s;
    for (int f = 0; f < frames; ++f) measured_frame_ogre(s);
    benchmark::DoNotOptimize(s.probe->getPosition());
}

BENCHMARK(ogre_node_scenario)->Name("ogre/node_scenario");
