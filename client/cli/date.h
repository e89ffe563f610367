#pragma once

#include <string>

namespace orchard::cli {

// True for a real calendar date written YYYY-MM-DD (leap years included).
bool IsValidDate(const std::string& text);

}  // namespace orchard::cli
