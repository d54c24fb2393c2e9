// A file's bytes, and the bytes of a tree as format::write_tree writes it: for tests that compare
// whole files.
#pragma once

#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "format/kdt_file.h"
#include "temp_dir.h"

namespace kdt::test {

inline std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

inline std::vector<char> written_bytes(const format::TreeData& tree) {
  TempDir dir;
  format::write_tree(dir.file("t.kdt"), tree);
  return file_bytes(dir.file("t.kdt"));
}

}  // namespace kdt::test
