// The classic OBJ sequences of the shared assets (seq-<folder>/<name>.tar.xz), unpacked once into
// a temporary folder and read with the cooker's own OBJ sequence importer.
#pragma once

#include "common/test_assets.h"

#include <coddyac/cooker/obj_import.h>

#include <cstdlib>
#include <filesystem>
#include <optional>
#include <string>

namespace coddyac::bench {

inline std::optional<cooker::SourceAnimation> load_shared_sequence(const std::string& folder, const std::string& name) {
  namespace fs = std::filesystem;
  const fs::path archive = test::assets_dir() / folder / (name + ".tar.xz");
  if (!fs::exists(archive)) return std::nullopt;
  const fs::path dir = fs::temp_directory_path() / "coddyac_geometry_bench" / name;
  if (!fs::exists(dir / name)) {
    fs::create_directories(dir);
    const std::string command = "tar xJf '" + archive.string() + "' -C '" + dir.string() + "'";
    if (std::system(command.c_str()) != 0) return std::nullopt;
  }
  auto imported = cooker::import_obj_sequence((dir / name).string());
  if (!imported) return std::nullopt;
  return std::move(imported.value());
}

}  // namespace coddyac::bench
