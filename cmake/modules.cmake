# The library's modules, each a static library (or a header-only INTERFACE library) with an explicit
# source list. A module sees only its own public headers (include/bytewrist/<name>/) and those of the
# modules it names in DEPS: each module's include root is a folder of its own in the build tree that
# holds a link to its header folder alone, so `#include "bytewrist/<other>/..."` of a module that is
# not a dependency fails to compile. Its private headers stay in src/<name>/.

set(BYTEWRIST_MODULES "" CACHE INTERNAL "the modules declared so far, in dependency order")

# bytewrist_module(NAME [HEADER_ONLY] [SOURCES file...] [DEPS module...] [LIBS target...])
#   SOURCES  paths relative to src/NAME/ (required unless HEADER_ONLY)
#   DEPS     other bytewrist modules, declared before this one (a misspelled or later one is an error)
#   LIBS     imported targets (Eigen3::Eigen, spdlog::spdlog, ...); each must exist
function(bytewrist_module name)
  cmake_parse_arguments(ARG "HEADER_ONLY" "" "SOURCES;DEPS;LIBS" ${ARGN})
  if(ARG_UNPARSED_ARGUMENTS)
    message(FATAL_ERROR "bytewrist_module(${name}): unexpected arguments ${ARG_UNPARSED_ARGUMENTS}")
  endif()
  set(headers ${PROJECT_SOURCE_DIR}/include/bytewrist/${name})
  if(NOT IS_DIRECTORY ${headers})
    message(FATAL_ERROR "bytewrist_module(${name}): no public header folder ${headers}")
  endif()
  set(root ${PROJECT_BINARY_DIR}/module-include/${name})
  file(MAKE_DIRECTORY ${root}/bytewrist)
  file(CREATE_LINK ${headers} ${root}/bytewrist/${name} SYMBOLIC)

  set(links "")
  foreach(dep IN LISTS ARG_DEPS)
    if(NOT dep IN_LIST BYTEWRIST_MODULES)
      message(FATAL_ERROR "bytewrist_module(${name}): DEPS names '${dep}', which is not a module "
                          "declared before it (declared: ${BYTEWRIST_MODULES})")
    endif()
    list(APPEND links bytewrist_${dep})
  endforeach()
  foreach(lib IN LISTS ARG_LIBS)
    if(NOT TARGET ${lib})
      message(FATAL_ERROR "bytewrist_module(${name}): LIBS names '${lib}', which is not a target")
    endif()
    list(APPEND links ${lib})
  endforeach()

  if(ARG_HEADER_ONLY)
    if(ARG_SOURCES)
      message(FATAL_ERROR "bytewrist_module(${name}): HEADER_ONLY with SOURCES")
    endif()
    add_library(bytewrist_${name} INTERFACE)
    target_include_directories(bytewrist_${name} INTERFACE ${root})
    target_link_libraries(bytewrist_${name} INTERFACE ${links})
  else()
    if(NOT ARG_SOURCES)
      message(FATAL_ERROR "bytewrist_module(${name}): no SOURCES")
    endif()
    list(TRANSFORM ARG_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/src/${name}/)
    add_library(bytewrist_${name} STATIC ${ARG_SOURCES})
    target_include_directories(bytewrist_${name} PUBLIC ${root}
                                                 PRIVATE ${PROJECT_SOURCE_DIR}/src/${name})
    target_link_libraries(bytewrist_${name} PUBLIC ${links})
  endif()
  set(BYTEWRIST_MODULES ${BYTEWRIST_MODULES} ${name} CACHE INTERNAL "")
endfunction()

# bytewrist_test(MODULE SOURCES file... [HELPERS target...] [LABELS label...]): the GoogleTest
# binary test_MODULE of tests/MODULE/, linked to its module and to the named test helpers only (no
# umbrella: each test binary proves that its module builds alone; tests/cli/test_links.sh checks
# it). Its tests are registered one by one with ctest.
function(bytewrist_test module)
  cmake_parse_arguments(ARG "" "" "SOURCES;HELPERS;LABELS" ${ARGN})
  if(NOT module IN_LIST BYTEWRIST_MODULES)
    message(FATAL_ERROR "bytewrist_test(${module}): no such module")
  endif()
  list(TRANSFORM ARG_SOURCES PREPEND ${PROJECT_SOURCE_DIR}/tests/${module}/)
  add_executable(test_${module} ${ARG_SOURCES})
  # tests/ for the test-local helpers (tests/<module>/*.hpp), src/<module>/ for white-box tests of
  # the module's private headers.
  target_include_directories(test_${module} PRIVATE ${PROJECT_SOURCE_DIR}/tests
                                                    ${PROJECT_SOURCE_DIR}/src/${module})
  target_link_libraries(test_${module} PRIVATE bytewrist_${module} ${ARG_HELPERS}
                                               GTest::gtest_main GTest::gmock)
  target_compile_definitions(test_${module} PRIVATE
    BYTEWRIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BYTEWRIST_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_${module} PROPERTIES LABELS "unit;${module};${ARG_LABELS}"
                       DISCOVERY_TIMEOUT 60)
  # What the link check reads: the module under test, then every library the binary links directly.
  set_property(GLOBAL APPEND PROPERTY BYTEWRIST_TEST_LINKS
    "test_${module} bytewrist_${module} $<JOIN:$<TARGET_PROPERTY:test_${module},LINK_LIBRARIES>, >")
endfunction()
