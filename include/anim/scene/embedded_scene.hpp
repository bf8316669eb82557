// SPDX-License-Identifier: MIT
#pragma once
// The embedded default scene graph, for users who have none of their own (and for the
// library's tests and examples). A scene owns a tree of named nodes; each node has a local
// transform, named variables and components. Components are a type name plus named
// attributes; the animated model component adds a skeleton (bones are scene nodes) and morph
// weights. basic_embedded_adapter (embedded_adapter.hpp) connects it to the controller.
//
// Addresses are stable: nodes, their transforms, components, variables and attributes are
// never moved once created, so the adapter resolves a track once to a pointer and writes
// through it every frame. The transforms live in per-scene blocks in creation order rather
// than in the nodes (docs/scene_adapter.md, "Memory layout"). Anything that can invalidate
// such a pointer or change what a path resolves to bumps scene::structure_version(), which
// tells the controller to re-resolve.
//
// World transforms are computed on demand from the parent chain rather than cached, so
// writing the local transforms of different nodes from different threads is race-free (bone
// pose evaluation of different skeletons runs concurrently).
//
// Each class has its own header; this one gathers them.

#include <anim/scene/animated_model.hpp>
#include <anim/scene/component.hpp>
#include <anim/scene/reflected_component.hpp>
#include <anim/scene/scene.hpp>
#include <anim/scene/scene_fwd.hpp>
#include <anim/scene/scene_node.hpp>
