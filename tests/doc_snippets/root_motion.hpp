#pragma once
#include "doc_snippets/common.hpp"
