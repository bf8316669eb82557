// The node scenario on osgAnimation 3.6 (docs/benchmarks.md): per character one
// BasicAnimationManager (an update callback on the character's transform) playing 4 looped
// animations; per node an UpdateMatrixTransform with a translate and a quaternion element,
// driven by a linear Vec3 channel and a spherical-linear quaternion channel (the same math as
// anim's default). osgAnimation blends same-priority animations by normalised weights, like
// anim. One frame = one update traversal (osgUtil::UpdateVisitor) with the time advanced 1/60 s.

#include "node_scenario.hpp"

#include <osg/FrameStamp>
#include <osg/Group>
#include <osg/MatrixTransform>
#include <osgAnimation/Animation>
#include <osgAnimation/BasicAnimationManager>
#include <osgAnimation/Channel>
#include <osgAnimation/StackedQuaternionElement>
#include <osgAnimation/StackedTranslateElement>
#include <osgAnimation/UpdateMatrixTransform>
#include <osgUtil/UpdateVisitor>

#include <benchmark/benchmark.h>

namespace {

using namespace node_scenario;

struct osg_scene {
    osg::ref_ptr<osg::Group> root = new osg::Group;
    osg::ref_ptr<osgUtil::UpdateVisitor> visitor = new osgUtil::UpdateVisitor;
    osg::ref_ptr<osg::FrameStamp> stamp = new osg::FrameStamp;
    osg::MatrixTransform* probe = nullptr;
    double time = 0.0;
    unsigned frame = 0;

    osg_scene() {
        for (int c = 0; c < characters; ++c) {
            osg::ref_ptr<osg::MatrixTransform> actor = new osg::MatrixTransform;
            actor->setName(character_name(c));
            for (int n = 0; n < nodes; ++n) {
                osg::ref_ptr<osg::MatrixTransform> child = new osg::MatrixTransform;
                child->setName(node_name(n));
                osg::ref_ptr<osgAnimation::UpdateMatrixTransform> update =
                    new osgAnimation::UpdateMatrixTransform(node_name(n));
                update->getStackedTransforms().push_back(new osgAnimation::StackedTranslateElement("position"));
                update->getStackedTransforms().push_back(new osgAnimation::StackedQuaternionElement("quaternion"));
                child->setUpdateCallback(update);
                actor->addChild(child);
                probe = child.get();
            }
            osg::ref_ptr<osgAnimation::BasicAnimationManager> manager = new osgAnimation::BasicAnimationManager;
            for (int a = 0; a < animations; ++a) {
                osg::ref_ptr<osgAnimation::Animation> clip = new osgAnimation::Animation;
                clip->setName(animation_name(a));
                clip->setPlayMode(osgAnimation::Animation::LOOP);
                for (int n = 0; n < nodes; ++n) {
                    osg::ref_ptr<osgAnimation::Vec3LinearChannel> position = new osgAnimation::Vec3LinearChannel;
                    position->setName("position");
                    position->setTargetName(node_name(n));
                    osg::ref_ptr<osgAnimation::QuatSphericalLinearChannel> rotation =
                        new osgAnimation::QuatSphericalLinearChannel;
                    rotation->setName("quaternion");
                    rotation->setTargetName(node_name(n));
                    auto* positions = position->getOrCreateSampler()->getOrCreateKeyframeContainer();
                    auto* rotations = rotation->getOrCreateSampler()->getOrCreateKeyframeContainer();
                    for (int k = 0; k < keys; ++k) {
                        const key in = make_key(a, n, k);
                        positions->push_back(osgAnimation::Vec3Keyframe(
                            in.time, osg::Vec3(in.position[0], in.position[1], in.position[2])));
                        // osg::Quat takes x, y, z, w.
                        rotations->push_back(osgAnimation::QuatKeyframe(
                            in.time, osg::Quat(in.rotation[1], in.rotation[2], in.rotation[3], in.rotation[0])));
                    }
                    clip->addChannel(position.get());
                    clip->addChannel(rotation.get());
                }
                clip->setDuration(length);
                manager->registerAnimation(clip.get());
                manager->playAnimation(clip.get(), 0, weights[static_cast<std::size_t>(a)]);
            }
            actor->setUpdateCallback(manager);
            root->addChild(actor);
        }
        visitor->setFrameStamp(stamp.get());
        step(0.0);  // links the channels to their targets outside the timed loop
    }

    void step(double dt_seconds) {
        time += dt_seconds;
        stamp->setFrameNumber(frame++);
        stamp->setSimulationTime(time);
        stamp->setReferenceTime(time);
        visitor->setTraversalNumber(stamp->getFrameNumber());
        root->accept(*visitor);
    }
};

[[gnu::noipa]] void measured_frame_osg(osg_scene& s) { s.step(dt); }

void osg_node_scenario(benchmark::State& state) {
    osg_scene s;
    for (auto _ : state) {
        measured_frame_osg(s);
        benchmark::DoNotOptimize(s.probe->getMatrix());
    }
    state.counters["items"] = track_instances;
}

}  // namespace

void node_scenario::run_frames_osg(int frames) {
    osg_scene s;
    for (int f = 0; f < frames; ++f) measured_frame_osg(s);
    benchmark::DoNotOptimize(s.probe->getMatrix());
}

BENCHMARK(osg_node_scenario)->Name("osg/node_scenario");
