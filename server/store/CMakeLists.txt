find_package(SQLite3 REQUIRED)
add_library(orchard_store STATIC
  sqlite_db.cc
  migrate.cc
  records.cc
  sqlite_store.cc
  sqlite_store_sessions.cc
  sqlite_store_trees.cc
  sqlite_store_jobs.cc
  sqlite_store_results.cc
  blob_store.cc)
target_include_directories(orchard_store PUBLIC ${CMAKE_SOURCE_DIR})
target_link_libraries(orchard_store PUBLIC SQLite::SQLite3 orchard_base orchard_migrations
  absl::status absl::statusor absl::strings OpenSSL::Crypto)
orchard_warnings(orchard_store)
