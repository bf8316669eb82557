// Animating an OpenSceneGraph graph through anim::osg_adapter: a PositionAttitudeTransform
// "Cart" with a MatrixTransform "Wheel" below it. "drive" moves the cart and spins the wheel,
// "park" holds them; the controller cross-fades drive -> park and prints what OSG sees
// (world position of a point on the wheel rim through osg::computeLocalToWorld). No viewer is opened.

#include <anim/anim.hpp>
#include <anim/scene/adapters/osg_adapter.hpp>

#include <osg/Group>
#include <osg/MatrixTransform>
#include <osg/PositionAttitudeTransform>

#include <cmath>
#include <cstdio>
#include <memory>

int main() {
    osg::ref_ptr<osg::Group> world = new osg::Group;
    osg::ref_ptr<osg::PositionAttitudeTransform> cart = new osg::PositionAttitudeTransform;
    osg::ref_ptr<osg::MatrixTransform> wheel = new osg::MatrixTransform;
    world->setName("World");
    cart->setName("Cart");
    wheel->setName("Wheel");
    world->addChild(cart);
    cart->addChild(wheel);
    wheel->setMatrix(osg::Matrixd::translate(1.0, 0.0, -0.5));

    auto drive = std::make_shared<anim::animation>("drive");
    auto park = std::make_shared<anim::animation>("park");
    if (!drive->set_length(1.0f) || !park->set_length(1.0f)) return 1;
    auto& cart_track = drive->add_transform_track("Cart", anim::channel::position);  // the controller's node
    auto& wheel_track = drive->add_transform_track("Wheel", anim::channel::rotation);
    bool ok = cart_track.add_key({0.0f, {0, 0, 0}}) && cart_track.add_key({1.0f, {4, 0, 0}});
    for (int k = 0; k <= 4; ++k)  // a full turn about y in quarter turns
        ok = ok &&
             wheel_track.add_key({0.25f * static_cast<float>(k),
                                  {},
                                  glm::angleAxis(glm::radians(-90.0f * static_cast<float>(k)), glm::vec3(0, 1, 0))});
    ok = ok && park->add_transform_track("Cart", anim::channel::position).add_key({0.0f, {6, 0, 0}});
    if (!ok) return 1;

    anim::basic_animation_controller<anim::osg_adapter> controller(*world, *cart);
    controller.play_new(anim::animation_parameters(drive).set_looped());
    std::printf("  time |  cart x | wheel rim point in world space | instances\n");
    for (int frame = 0; frame <= 15; ++frame) {
        if (frame == 8) controller.play_new_exclusive(anim::animation_parameters(park).set_looped(), 0.5f);
        if (!controller.update(frame == 0 ? 0.0f : 0.1f)) return 1;
        const osg::Vec3d w = osg::Vec3d(0, 0, 0.5) * osg::computeLocalToWorld(wheel->getParentalNodePaths()[0]);
        std::printf(" %4.1fs | %7.3f | (%7.3f, %7.3f, %7.3f)  |", 0.1 * frame, cart->getPosition().x(), w.x(), w.y(),
                    w.z());
        for (std::size_t i = 0; i < controller.get_num_animations(); ++i) {
            const auto p = *controller.get_animation_parameters(i);
            std::printf(" %s %.2f", p.animation()->name().c_str(), p.weight);
        }
        std::printf("\n");
    }
    // After the fade only park remains and holds the cart at x = 6.
    const bool parked = controller.get_num_animations() == 1 && std::abs(cart->getPosition().x() - 6.0) < 1e-6 &&
                        controller.binding_errors().empty();
    std::printf("parked at x = 6: %s\n", parked ? "yes" : "no");
    return parked ? 0 : 1;
}
