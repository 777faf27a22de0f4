# bytewrist_module(NAME [DEPS target...]): a static library from src/NAME/*.cpp, linked PUBLIC to
# DEPS. A module whose folder holds no source yet is skipped, so work can land module by module.
set(BYTEWRIST_MODULES "")
function(bytewrist_module name)
  cmake_parse_arguments(ARG "" "" "DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  set(deps "")
  foreach(dep IN LISTS ARG_DEPS)
    if(TARGET ${dep} OR NOT dep MATCHES "^bytewrist_")
      list(APPEND deps ${dep})
    endif()
  endforeach()
  add_library(bytewrist_${name} STATIC ${sources})
  target_include_directories(bytewrist_${name} PUBLIC ${PROJECT_SOURCE_DIR}/include
                                                PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(bytewrist_${name} PUBLIC ${deps})
  set(BYTEWRIST_MODULES ${BYTEWRIST_MODULES} bytewrist_${name} PARENT_SCOPE)
endfunction()

# bytewrist_test(NAME): a GoogleTest binary from tests/NAME/*.cpp linked to the library; its tests
# are registered one by one with ctest. Extra LABELS mark e.g. the tests that need a vcan bus.
function(bytewrist_test name)
  cmake_parse_arguments(ARG "" "" "LABELS;DEPS" ${ARGN})
  file(GLOB sources CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/tests/${name}/*.cpp)
  if(NOT sources)
    return()
  endif()
  add_executable(test_${name} ${sources})
  target_include_directories(test_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(test_${name} PRIVATE bytewrist ${ARG_DEPS} GTest::gtest_main GTest::gmock)
  target_compile_definitions(test_${name} PRIVATE
    BYTEWRIST_SOURCE_DIR="${PROJECT_SOURCE_DIR}" BYTEWRIST_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(test_${name} PROPERTIES LABELS "unit;${name};${ARG_LABELS}"
                       DISCOVERY_TIMEOUT 60)
endfunction()
