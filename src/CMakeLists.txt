# bytewristd: the control daemon, a small main over the library.
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bytewristd.cpp AND TARGET bytewrist_daemon)
  add_executable(bytewristd bytewristd.cpp)
  target_link_libraries(bytewristd PRIVATE bytewrist CLI11::CLI11)
  install(TARGETS bytewristd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()
