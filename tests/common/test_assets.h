// Where the shared real-world test assets live: $CODDYAC_ASSETS, else ../shared/assets next to
// the project root. Tests that need them call GTEST_SKIP() with this message when absent.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <string>

namespace coddyac::test {

inline std::filesystem::path assets_dir() {
  if (const char* env = std::getenv("CODDYAC_ASSETS"); env && *env) return env;
  return CODDYAC_ASSETS_DIR;
}

inline bool has_asset(const std::string& relative) { return std::filesystem::exists(assets_dir() / relative); }

inline std::string missing_asset_message(const std::string& relative) {
  return "shared asset " + (assets_dir() / relative).string() + " not present; set CODDYAC_ASSETS to run this test";
}

}  // namespace coddyac::test
