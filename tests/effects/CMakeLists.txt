# Each effect owns tests/effects/<effect>.cmake.
file(GLOB DMGL_EFFECT_TEST_PARTS CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(part ${DMGL_EFFECT_TEST_PARTS})
  include(${part})
endforeach()
