// Animating an aiScene in place through anim::assimp_adapter: a motion-capture skeleton is
// loaded with assimp (its own keys are ignored here) and a hand-made clip raises the right
// arm while the root, addressed by its own name "Hips", sways. The printout follows the
// right hand in world space, composed from the aiNode matrices the adapter writes.
//
//   assimp_scene [file]     default: the BVH clip found at configure time, else a small
//                           hand-built skeleton

#include <anim/anim.hpp>
#include <anim/scene/adapters/assimp_adapter.hpp>

#include <assimp/Importer.hpp>
#include <assimp/scene.h>

#include <cstdio>
#include <memory>
#include <string>

namespace {

// Hips > Spine > RightArm > RightHand, used when no file is available.
void build_fallback(aiScene& scene) {
    aiNode* hips = new aiNode("Hips");
    aiNode* spine = new aiNode("Spine");
    aiNode* arm = new aiNode("RightArm");
    aiNode* hand = new aiNode("RightHand");
    scene.mRootNode = hips;
    hips->addChildren(1, &spine);
    spine->addChildren(1, &arm);
    arm->addChildren(1, &hand);
    spine->mTransformation = aiMatrix4x4::Translation(aiVector3D(0, 10, 0), spine->mTransformation);
    arm->mTransformation = aiMatrix4x4::Translation(aiVector3D(-3, 5, 0), arm->mTransformation);
    hand->mTransformation = aiMatrix4x4::Translation(aiVector3D(-10, 0, 0), hand->mTransformation);
}

aiVector3D world_origin(const aiNode* n) {
    aiMatrix4x4 m;
    for (; n; n = n->mParent) m = n->mTransformation * m;
    return m * aiVector3D(0, 0, 0);
}

}  // namespace

int main(int argc, char** argv) {
    std::string path = argc > 1 ? argv[1] : "";
#ifdef ANIM_EXAMPLE_BVH_FILE
    if (path.empty()) path = ANIM_EXAMPLE_BVH_FILE;
#endif
    Assimp::Importer importer;
    aiScene* scene = nullptr;
    std::unique_ptr<aiScene> fallback;
    if (!path.empty()) {
        scene = const_cast<aiScene*>(importer.ReadFile(path, 0));  // the importer owns it; we animate it
        if (!scene) {
            std::fprintf(stderr, "error: assimp could not read '%s': %s\n", path.c_str(), importer.GetErrorString());
            return 1;
        }
        std::printf("skeleton from %s\n", path.c_str());
    } else {
        fallback = std::make_unique<aiScene>();
        build_fallback(*fallback);
        scene = fallback.get();
        std::printf("skeleton built by hand (no file given)\n");
    }
    aiNode* hips = scene->mRootNode->FindNode("Hips");
    const aiNode* hand = scene->mRootNode->FindNode("RightHand");
    if (!hips || !hand) {
        std::fprintf(stderr, "error: the skeleton has no Hips or RightHand node\n");
        return 1;
    }

    // Raise the right arm 80 degrees about the forward axis and sway the root on x.
    auto clip = std::make_shared<anim::animation>("raise arm");
    if (!clip->set_length(2.0f)) return 1;
    auto& arm = clip->add_transform_track("RightArm", anim::channel::rotation);
    const anim::transform rest_arm =
        anim::assimp_adapter(*scene).local_transform(scene->mRootNode->FindNode("RightArm"));
    const glm::quat raised = glm::angleAxis(glm::radians(-80.0f), glm::vec3(0, 0, 1)) * rest_arm.rotation;
    if (!arm.add_key({0.0f, {}, rest_arm.rotation}) || !arm.add_key({1.0f, {}, raised}) ||
        !arm.add_key({2.0f, {}, rest_arm.rotation}))
        return 1;
    auto& sway = clip->add_transform_track("Hips", anim::channel::position);  // the controller's own node
    const anim::transform rest_hips = anim::assimp_adapter(*scene).local_transform(hips);
    for (int k = 0; k <= 4; ++k) {
        const float x = (k == 1 ? 2.0f : k == 3 ? -2.0f : 0.0f);
        if (!sway.add_key({0.5f * static_cast<float>(k), rest_hips.position + glm::vec3(x, 0, 0)})) return 1;
    }

    anim::basic_animation_controller<anim::assimp_adapter> controller(*scene, *hips);
    controller.play_new(anim::animation_parameters(clip).set_looped());
    const aiVector3D start = world_origin(hand);
    float highest = start.y;
    std::printf("  time |  right hand in world space\n");
    for (int frame = 0; frame <= 20; ++frame) {
        if (!controller.update(frame == 0 ? 0.0f : 0.1f)) return 1;
        const aiVector3D p = world_origin(hand);
        highest = std::max(highest, p.y);
        std::printf(" %4.1fs | (%7.2f, %7.2f, %7.2f)\n", 0.1 * frame, p.x, p.y, p.z);
    }
    if (!controller.binding_errors().empty()) {
        for (const auto& e : controller.binding_errors()) std::fprintf(stderr, "error: %s\n", e.message().c_str());
        return 1;
    }
    // The raised arm must have lifted the hand, and the loop must bring it back.
    const aiVector3D end = world_origin(hand);
    const bool lifted = highest > start.y + 1.0f;
    const bool back = (end - start).Length() < 1e-3f;
    std::printf("hand lifted by %.2f at the top, back at rest after the loop: %s\n", highest - start.y,
                back ? "yes" : "no");
    return lifted && back ? 0 : 1;
}
