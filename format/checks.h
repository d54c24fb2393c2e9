// The reader's checks, shared by parse_tree (stop at the first defect), validate_tree (run and
// report all) and write_tree (refuse to write an invalid tree). Internal to format/.
#pragma once

#include <span>
#include <string>
#include <vector>

#include "format/kdt_file.h"

namespace kdt::format::detail {

// Collects check outcomes. In strict mode the first failure throws FormatError("NAME: problem").
class CheckLog {
 public:
  CheckLog(std::string name, bool strict) : name_(std::move(name)), strict_(strict) {}

  // Records CHECK as passed when PROBLEM is empty, else as failed (or throws, when strict).
  bool record(const char* check, const std::string& problem);
  // Records CHECK as not run because PREREQUISITE failed.
  void skip(const char* check, const char* prerequisite);

  const std::string& name() const { return name_; }
  std::vector<CheckResult>& results() { return results_; }

 private:
  std::string name_;
  bool strict_;
  std::vector<CheckResult> results_;
};

// Structure of a file image: header, directory, section layout and checksums. On success
// (every check passed) fills VIEW with spans into BYTES and returns true.
bool check_file(std::span<const unsigned char> bytes, CheckLog& log, TreeView& view);

// The tree itself: counts, bounds, nodes, leaf ranges, references, face ids, records, depth.
// VIEW's spans must be readable (check_file passed, or the view of a TreeData).
void check_tree(const TreeView& view, CheckLog& log);

// The triangle records OUT, the first of them record FIRST of the tree: all finite. Empty when fine.
std::string check_triangles(std::span<const TriangleRecord> triangles, uint64_t first);

// The ROPES section against the tree (needs the nodes' checks passed); empty when fine or absent.
std::string check_ropes(const TreeView& view);

// Records every check of check_tree as not run because PREREQUISITE failed.
void skip_tree_checks(CheckLog& log, const char* prerequisite);

}  // namespace kdt::format::detail
