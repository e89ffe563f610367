#pragma once

#include <string>
#include <vector>

namespace orchard::store {

struct Migration {
  int version;
  std::string name;
  std::string sql;
};

// migrations/NNNN_name.sql compiled into the binary, sorted by version.
const std::vector<Migration>& EmbeddedMigrations();

}  // namespace orchard::store
