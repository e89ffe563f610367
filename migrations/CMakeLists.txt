# Embeds migrations/NNNN_name.sql into the server binary (applied in order at start).
file(GLOB ORCHARD_MIGRATION_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/[0-9][0-9][0-9][0-9]_*.sql)
list(SORT ORCHARD_MIGRATION_FILES)
set(_gen ${CMAKE_CURRENT_BINARY_DIR}/embedded_migrations.cc)
add_custom_command(
  OUTPUT ${_gen}
  COMMAND ${CMAKE_COMMAND} -DOUT=${_gen} "-DFILES=${ORCHARD_MIGRATION_FILES}"
          -P ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  DEPENDS ${ORCHARD_MIGRATION_FILES} ${CMAKE_CURRENT_SOURCE_DIR}/embed_migrations.cmake
  COMMENT "Embedding SQL migrations")
add_library(orchard_migrations STATIC ${_gen})
target_include_directories(orchard_migrations PUBLIC ${CMAKE_SOURCE_DIR})
