# Helpers shared by the project's CMakeLists.txt files. Included by the top-level
# CMakeLists.txt before any add_subdirectory(), so every folder can use them.

include_guard(GLOBAL)
include(GNUInstallDirs)

# pathsafe_add_library(NAME <target> EXPORT_NAME <name>
#                      SOURCES <file>... [PUBLIC_DEPS <dep>...] [PRIVATE_DEPS <dep>...])
#
# A static library `<target>` with the alias `pathsafe::<name>`, built as C++17, with its
# public headers in `${CMAKE_CURRENT_SOURCE_DIR}/include` when that folder exists. The
# target is added to the exported package (pathsafe::<name> for consumers); install rules
# and warning flags are applied by the top-level CMakeLists.txt, not here.
#
#   pathsafe_add_library(NAME pathsafe_glpk EXPORT_NAME glpk
#     SOURCES glpk_solver.cpp
#     PUBLIC_DEPS pathsafe::core
#     PRIVATE_DEPS GLPK::GLPK)
function(pathsafe_add_library)
  cmake_parse_arguments(PARSE_ARGV 0 arg "" "NAME;EXPORT_NAME" "SOURCES;PUBLIC_DEPS;PRIVATE_DEPS")
  if(NOT arg_NAME OR NOT arg_EXPORT_NAME OR NOT arg_SOURCES)
    message(FATAL_ERROR "pathsafe_add_library: NAME, EXPORT_NAME and SOURCES are required")
  endif()
  if(arg_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "pathsafe_add_library: unknown arguments ${arg_UNPARSED_ARGUMENTS}")
  endif()

  add_library(${arg_NAME} STATIC ${arg_SOURCES})
  add_library(pathsafe::${arg_EXPORT_NAME} ALIAS ${arg_NAME})
  set_target_properties(${arg_NAME} PROPERTIES EXPORT_NAME ${arg_EXPORT_NAME})
  target_compile_features(${arg_NAME} PUBLIC cxx_std_17)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/include")
    target_include_directories(${arg_NAME} PUBLIC
      $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
      $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
  endif()
  target_link_libraries(${arg_NAME} PUBLIC ${arg_PUBLIC_DEPS} PRIVATE ${arg_PRIVATE_DEPS})
  set_property(GLOBAL APPEND PROPERTY PATHSAFE_EXPORT_TARGETS ${arg_NAME})
endfunction()

# pathsafe_warning_flags(<out-var>)
# The warning flags as a generator expression: -Wall -Wextra (GCC, Clang), /W4 (MSVC),
# plus -Werror (/WX) with PATHSAFE_WARNINGS_AS_ERRORS.
function(pathsafe_warning_flags out)
  set(gnu_flags -Wall -Wextra)
  set(msvc_flags /W4)
  if(PATHSAFE_WARNINGS_AS_ERRORS)
    list(APPEND gnu_flags -Werror)
    list(APPEND msvc_flags /WX)
  endif()
  set(${out}
    "$<$<CXX_COMPILER_ID:GNU,Clang,AppleClang>:${gnu_flags}>"
    "$<$<CXX_COMPILER_ID:MSVC>:${msvc_flags}>"
    PARENT_SCOPE)
endfunction()

# pathsafe_warnings: an INTERFACE target carrying the warning flags. Link it as
#   target_link_libraries(<target> PRIVATE $<BUILD_INTERFACE:pathsafe_warnings>)
# (BUILD_INTERFACE keeps it out of the exported package). Targets that do not link it get
# the same flags from pathsafe_enable_warnings_in_directory(), called by the top level.
macro(pathsafe_define_warnings_target)
  if(NOT TARGET pathsafe_warnings)
    add_library(pathsafe_warnings INTERFACE)
    add_library(pathsafe::warnings ALIAS pathsafe_warnings)
    pathsafe_warning_flags(_pathsafe_flags)
    target_compile_options(pathsafe_warnings INTERFACE ${_pathsafe_flags})
    unset(_pathsafe_flags)
  endif()
endmacro()

# pathsafe_enable_warnings(<target>...)
# The warning flags as PRIVATE compile options on the given targets (only ours: nothing
# leaks into the exported package or into third-party code). A target that already links
# pathsafe_warnings is left alone.
function(pathsafe_enable_warnings)
  pathsafe_warning_flags(flags)
  foreach(target IN LISTS ARGN)
    get_target_property(links ${target} LINK_LIBRARIES)
    if(NOT links MATCHES "pathsafe_warnings|pathsafe::warnings")
      target_compile_options(${target} PRIVATE ${flags})
    endif()
  endforeach()
endfunction()

# pathsafe_enable_warnings_in_directory(<dir>)
#
# Applies pathsafe_enable_warnings() to every compiled target defined in <dir> and its
# subdirectories. The top-level CMakeLists.txt calls it once per project folder, so the
# folders' own CMakeLists.txt files need no warning flags of their own.
function(pathsafe_enable_warnings_in_directory dir)
  get_property(targets DIRECTORY "${dir}" PROPERTY BUILDSYSTEM_TARGETS)
  foreach(target IN LISTS targets)
    get_target_property(type ${target} TYPE)
    if(type MATCHES "^(STATIC_LIBRARY|SHARED_LIBRARY|MODULE_LIBRARY|OBJECT_LIBRARY|EXECUTABLE)$")
      pathsafe_enable_warnings(${target})
    endif()
  endforeach()
  get_property(subdirs DIRECTORY "${dir}" PROPERTY SUBDIRECTORIES)
  foreach(subdir IN LISTS subdirs)
    pathsafe_enable_warnings_in_directory("${subdir}")
  endforeach()
endfunction()

# pathsafe_add_subdirectory_if_present(<dir>)
#
# add_subdirectory() only when <dir>/CMakeLists.txt exists, so a partial tree configures.
function(pathsafe_add_subdirectory_if_present dir)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt")
    add_subdirectory(${dir})
  else()
    message(STATUS "pathsafe: ${dir}/ has no CMakeLists.txt yet, skipped")
  endif()
endfunction()

# pathsafe_dependency_line(<label> <found> <version> <detail>)
# One line of the "pathsafe dependencies:" summary.
function(pathsafe_dependency_line label found version detail)
  if(found)
    set(state "found ${version}")
  else()
    set(state "not found")
  endif()
  _pathsafe_padding(spaces "${label}" 14)
  _pathsafe_padding(spaces2 "${state}" 18)
  message(STATUS "  ${label}${spaces}${state}${spaces2}${detail}")
endfunction()

# _pathsafe_padding(<out-var> <text> <width>): the spaces that fill <text> to <width> (one at least).
function(_pathsafe_padding out text width)
  string(LENGTH "${text}" len)
  math(EXPR pad "${width} - ${len}")
  if(pad LESS 1)
    set(pad 1)
  endif()
  string(REPEAT " " ${pad} spaces)
  set(${out} "${spaces}" PARENT_SCOPE)
endfunction()
