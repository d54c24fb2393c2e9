// Where the tests find the shared meshes: $KDT_MESHES if set, else the folder given at configure time.
#pragma once

#include <cstdlib>
#include <string>

namespace kdt::test {

inline std::string mesh_path(const std::string& name) {
  const char* dir = std::getenv("KDT_MESHES");
  return std::string(dir && *dir ? dir : KDT_MESH_DIR) + "/" + name;
}

}  // namespace kdt::test
