# Generates single_include/anim/anim.hpp from include/anim/anim.hpp.
#
#   cmake -P scripts/amalgamate.cmake              regenerate the single header
#   cmake -DCHECK=ON -P scripts/amalgamate.cmake   fail if the committed one is stale
#
# Every `#include <anim/...>` (or `#include "..."` naming a file of the library) is replaced by
# the text of that header the first time it is met and dropped afterwards, so headers appear
# in dependency order (depth first, in include order). `#pragma once` and licence lines of
# inlined headers are dropped (the banner carries the licence line once); system and
# third-party includes are kept as written. The output depends only on the headers'
# contents, so it is byte-for-byte reproducible on every platform.
#
# Optional variables: OUTPUT (where to write, default single_include/anim/anim.hpp),
# CHECK (ON: compare instead of writing).

cmake_minimum_required(VERSION 3.20)

get_filename_component(ANIM_ROOT "${CMAKE_CURRENT_LIST_DIR}/.." ABSOLUTE)
set(ANIM_INCLUDE_ROOT "${ANIM_ROOT}/include")
set(ANIM_ENTRY "${ANIM_INCLUDE_ROOT}/anim/anim.hpp")
set(ANIM_COMMITTED "${ANIM_ROOT}/single_include/anim/anim.hpp")
if(NOT DEFINED OUTPUT)
  set(OUTPUT "${ANIM_COMMITTED}")
endif()

if(NOT EXISTS "${ANIM_ENTRY}")
  message(FATAL_ERROR "amalgamate: ${ANIM_ENTRY} does not exist")
endif()

# One include directive at the start of a line (the text is always searched with a leading
# newline so the first line counts too). Group 1 is the delimiter, group 2 the path.
set(ANIM_INCLUDE_RE "\n[ \t]*#[ \t]*include[ \t]*([<\"])([^>\"\n]+)[>\"][^\n]*")

# Resolves an include spelled `path` (delimiter `delim`) met in `from_file` to an absolute
# path of a library header, or to "" when it is not one of ours.
function(anim_resolve out delim path from_file)
  get_filename_component(from_dir "${from_file}" DIRECTORY)
  set(found "")
  if(delim STREQUAL "\"" AND EXISTS "${from_dir}/${path}" AND NOT IS_DIRECTORY "${from_dir}/${path}")
    set(found "${from_dir}/${path}")
  elseif(path MATCHES "^anim/")
    set(found "${ANIM_INCLUDE_ROOT}/${path}")
    if(NOT EXISTS "${found}")
      set(close ">")
      if(delim STREQUAL "\"")
        set(close "\"")
      endif()
      message(FATAL_ERROR "amalgamate: #include ${delim}${path}${close} in ${from_file} names a missing "
                          "header ${found}")
    endif()
  elseif(delim STREQUAL "\"" AND EXISTS "${ANIM_INCLUDE_ROOT}/${path}")
    set(found "${ANIM_INCLUDE_ROOT}/${path}")
  endif()
  if(found)
    get_filename_component(found "${found}" ABSOLUTE)
  endif()
  set(${out} "${found}" PARENT_SCOPE)
endfunction()

# Sets the variable `out` of the caller to the expansion of `file`. The set of headers
# already inlined lives in the global property ANIM_SEEN.
function(anim_expand out file)
  get_property(seen GLOBAL PROPERTY ANIM_SEEN)
  list(APPEND seen "${file}")
  set_property(GLOBAL PROPERTY ANIM_SEEN "${seen}")

  file(RELATIVE_PATH rel "${ANIM_INCLUDE_ROOT}" "${file}")
  file(READ "${file}" text)
  string(REPLACE "\r\n" "\n" text "${text}")
  string(REPLACE "\r" "\n" text "${text}")
  set(text "\n${text}")
  if(NOT text MATCHES "\n$")
    string(APPEND text "\n")
  endif()
  string(REGEX REPLACE "\n[ \t]*#[ \t]*pragma[ \t]+once[^\n]*" "" text "${text}")
  # Each header's licence line; the banner carries it once for the whole file.
  string(REGEX REPLACE "\n// SPDX-License-Identifier:[^\n]*" "" text "${text}")

  set(result "\n// ---- begin ${rel} ----")
  while(TRUE)
    string(REGEX MATCH "${ANIM_INCLUDE_RE}" directive "${text}")
    if(directive STREQUAL "")
      break()
    endif()
    set(delim "${CMAKE_MATCH_1}")
    set(path "${CMAKE_MATCH_2}")
    string(FIND "${text}" "${directive}" at)
    string(LENGTH "${directive}" len)
    math(EXPR after "${at} + ${len}")
    string(SUBSTRING "${text}" 0 ${at} before)
    string(SUBSTRING "${text}" ${after} -1 text)

    anim_resolve(target "${delim}" "${path}" "${file}")
    if(target STREQUAL "")
      # Not a library header: keep the directive as written.
      string(APPEND result "${before}${directive}")
    else()
      string(APPEND result "${before}")
      get_property(seen GLOBAL PROPERTY ANIM_SEEN)
      if(NOT target IN_LIST seen)
        set(inlined "")
        anim_expand(inlined "${target}")
        string(APPEND result "${inlined}")
      endif()
    endif()
  endwhile()
  string(REGEX REPLACE "\n$" "" text "${text}")
  string(APPEND result "${text}\n// ---- end ${rel} ----")
  set(${out} "${result}" PARENT_SCOPE)
endfunction()

# The version comes from the top-level project() call so the banner names it.
file(READ "${ANIM_ROOT}/CMakeLists.txt" anim_lists)
set(ANIM_VERSION "unknown")
if(anim_lists MATCHES "project\\([ \t\r\n]*anim[ \t\r\n]+VERSION[ \t\r\n]+([0-9.]+)")
  set(ANIM_VERSION "${CMAKE_MATCH_1}")
endif()

set_property(GLOBAL PROPERTY ANIM_SEEN "")
set(body "")
anim_expand(body "${ANIM_ENTRY}")
get_property(seen GLOBAL PROPERTY ANIM_SEEN)
list(LENGTH seen header_count)

set(amalgamated "// SPDX-License-Identifier: MIT
// anim ${ANIM_VERSION} - header-only C++20 animation playback, single-header edition.
// Copyright (c) 2026 the anim authors. MIT licence: see LICENSE in the repository.
//
// GENERATED FILE - DO NOT EDIT. It was produced from include/anim/anim.hpp (${header_count} headers)
// by running, from the repository root:
//
//     cmake -P scripts/amalgamate.cmake
//
// Edit the headers under include/anim/ and run that command again; the ctest test
// `single_include_fresh` (cmake -DCHECK=ON -P scripts/amalgamate.cmake) fails while this
// file is stale. Needs GLM and Boost (headers only) on the include path, like include/.
#pragma once
${body}
")

if(CHECK)
  if(NOT EXISTS "${ANIM_COMMITTED}")
    message(FATAL_ERROR "amalgamate: ${ANIM_COMMITTED} is missing; generate it with: cmake -P scripts/amalgamate.cmake")
  endif()
  if(DEFINED ENV{TMPDIR} AND IS_DIRECTORY "$ENV{TMPDIR}")
    set(tmp_dir "$ENV{TMPDIR}")
  elseif(DEFINED ENV{TEMP} AND IS_DIRECTORY "$ENV{TEMP}")
    set(tmp_dir "$ENV{TEMP}")
  elseif(IS_DIRECTORY "/tmp")
    set(tmp_dir "/tmp")
  else()
    set(tmp_dir "${CMAKE_CURRENT_BINARY_DIR}")
  endif()
  string(RANDOM LENGTH 12 suffix)
  set(tmp_file "${tmp_dir}/anim-amalgamate-${suffix}.hpp")
  file(WRITE "${tmp_file}" "${amalgamated}")
  execute_process(COMMAND "${CMAKE_COMMAND}" -E compare_files --ignore-eol "${tmp_file}" "${ANIM_COMMITTED}"
                  RESULT_VARIABLE differs)
  file(REMOVE "${tmp_file}")
  if(NOT differs EQUAL 0)
    message(FATAL_ERROR "amalgamate: ${ANIM_COMMITTED} is stale (it differs from what the headers under "
                        "include/anim/ generate). Regenerate it with: cmake -P scripts/amalgamate.cmake")
  endif()
  message(STATUS "amalgamate: ${ANIM_COMMITTED} is up to date (${header_count} headers)")
else()
  file(WRITE "${OUTPUT}" "${amalgamated}")
  message(STATUS "amalgamate: wrote ${OUTPUT} (${header_count} headers)")
endif()
