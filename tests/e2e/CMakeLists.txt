# End-to-end tests against the real orchardd (build it first): the REST front
# end with curl, and the dashboard in headless Chromium (both from make deps).
find_program(ORCHARD_CHROMIUM NAMES chromium chromium-browser google-chrome)
if(NOT ORCHARD_CHROMIUM)
  set(ORCHARD_CHROMIUM chromium)
endif()

add_test(NAME rest_e2e
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/rest_e2e_test.sh $<TARGET_FILE:orchardd>)
add_test(NAME dashboard_e2e
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/dashboard_test.sh $<TARGET_FILE:orchardd>
          ${ORCHARD_CHROMIUM})
add_test(NAME tls_e2e
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/tls_e2e_test.sh $<TARGET_FILE:orchardd>
          $<TARGET_FILE:orchard>)
set_tests_properties(rest_e2e dashboard_e2e tls_e2e PROPERTIES
  TIMEOUT 180 LABELS e2e)
