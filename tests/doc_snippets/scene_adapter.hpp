#pragma once
#include "doc_snippets/common.hpp"

#if __has_include(<osg/Group>)
#include <osg/Group>
#include <osg/ref_ptr>
inline osg::ref_ptr<osg::Group> scene_root = new osg::Group;
inline osg::ref_ptr<osg::Group> character = new osg::Group;
#endif
