// Reading and writing .kdt files: the only public entry point of format/.
// format/ depends on no other folder of the project, so a user can read trees with it alone.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "format/layout.h"

namespace kdt::format {

// Every problem with a file: the message names the file, the section (if any) and the problem.
class FormatError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A tree in memory, owned, as the builder produces it and the writer consumes it.
struct TreeData {
  SceneInfo scene{};
  std::vector<Node> nodes;
  std::vector<uint32_t> leaf_refs;
  std::vector<TriangleRecord> triangles;
  std::vector<uint32_t> face_ids;  // empty = identity (record i is mesh face i)
  bool has_build_info = false;
  BuildInfo build_info{};
  RecordScale record_scale{};  // scale_log2 = 0: the section is not written
  // Robust mode (both or neither): one RobustRecord per triangle record, the vertices they name.
  std::vector<RobustRecord> robust_records;
  std::vector<float> vertices;  // x, y, z per vertex
  // Ropes (kdbuild --ropes; both or neither): per node its leaf number or kNotALeaf, per leaf its
  // box and ropes (format/layout.h, RopeLeaf).
  std::vector<uint32_t> rope_leaf_index;
  std::vector<RopeLeaf> rope_leaves;
};

// A read-only view of a tree: spans into a mapping (or into a TreeData). Trivially copyable.
struct TreeView {
  const SceneInfo* scene = nullptr;
  std::span<const Node> nodes;
  std::span<const uint32_t> leaf_refs;
  std::span<const TriangleRecord> triangles;
  std::span<const uint32_t> face_ids;  // empty = identity
  const BuildInfo* build_info = nullptr;  // null when the optional section is absent
  int32_t record_scale_log2 = 0;          // RecordScale::scale_log2, 0 when the section is absent
  std::span<const RobustRecord> robust_records;  // empty when the file has no robust sections
  std::span<const float> vertices;               // 3 per vertex
  bool ropes = false;                            // the ROPES section is present (then the two spans below)
  std::span<const uint32_t> rope_leaf_index;     // per node: its leaf number, or kNotALeaf
  std::span<const RopeLeaf> rope_leaves;
  // Triangle records that are not in the view (TRIANGLES empty) because they are made as the
  // file is written (write_tree with a TriangleSource): their count. 0 for every other view.
  uint64_t records_made_apart = 0;

  uint64_t record_count() const { return triangles.size() + records_made_apart; }
  bool robust() const { return !robust_records.empty(); }
  bool has_ropes() const { return ropes; }

  uint32_t face_id(uint32_t record) const { return face_ids.empty() ? record : face_ids[record]; }
};

TreeView view_of(const TreeData& data);

// Writes through format/file_io.h's OutputFile: to PATH.tmp.<pid>, fsynced, renamed onto PATH (a
// symlink's target is replaced, a character device written in place, other special files
// refused), so that an interrupted write leaves no partial file at PATH. Runs the reader's tree
// checks first and refuses an invalid tree. Throws FormatError (naming the file) on an invalid
// tree or on any I/O failure.
void write_tree(const std::string& path, const TreeData& data);

// The triangle records of a tree made on demand, for trees whose records (96 bytes a triangle)
// are not to be held whole: writes records [FIRST, FIRST + OUT.size()) into OUT. It must give the
// same records every time it is asked.
using TriangleSource = std::function<void(uint64_t first, std::span<TriangleRecord> out)>;

// As write_tree, for DATA without triangle records (DATA.triangles empty; the scene's triangle
// count says how many SOURCE makes). The records are made a chunk at a time, twice: once for the
// checks and the section's checksum (which the directory at the file's start holds), once to
// write them. A source that gives other records the second time is refused (FormatError, no
// file). Memory: DATA plus one chunk.
void write_tree(const std::string& path, const TreeData& data, const TriangleSource& source);

// The bytes write_tree would write, without checking the tree (for tests, fuzz seeds and tools
// that produce files in memory).
std::vector<unsigned char> serialize_tree(const TreeData& data);

// Result of one deep check, for `kdinfo --validate`.
struct CheckResult {
  std::string name;
  bool passed = false;
  std::string detail;  // the problem, when not passed
};

// A memory-mapped, validated .kdt file. Movable, not copyable; unmaps on destruction.
class MappedTree {
 public:
  // Maps PATH and runs every check (structure, checksums, tree invariants). Throws FormatError
  // naming the file, the section and the problem on the first defect.
  static MappedTree open(const std::string& path);

  // Runs every check without throwing and reports each; used by `kdinfo --validate`.
  static std::vector<CheckResult> validate_all(const std::string& path);

  MappedTree(MappedTree&&) noexcept;
  MappedTree& operator=(MappedTree&&) noexcept;
  ~MappedTree();

  const TreeView& view() const { return view_; }
  const FileHeader& header() const;
  std::span<const SectionEntry> sections() const;
  const std::string& path() const { return path_; }
  uint64_t file_size() const { return size_; }
  std::span<const unsigned char> bytes() const { return {base_, size_}; }

 private:
  MappedTree() = default;
  std::string path_;
  const unsigned char* base_ = nullptr;
  uint64_t size_ = 0;
  TreeView view_;
};

// Validates a tree held in a byte buffer (the reader's core, exposed for fuzzing and tests).
// NAME is used in messages. On success returns a view into BYTES (which must outlive it).
// BYTES must start on a 16-byte boundary (as mappings and operator new[] do), so that the
// sections can be used in place; otherwise FormatError.
TreeView parse_tree(std::span<const unsigned char> bytes, const std::string& name);

// Runs every check on a byte buffer without throwing and reports each (validate_all's core).
// Checks that depend on a failed one are reported as failed with the detail "not run: ...".
std::vector<CheckResult> validate_tree(std::span<const unsigned char> bytes, const std::string& name);

// The bytes of the ROPES section of DATA (empty without ropes): what the writer stores.
std::vector<unsigned char> ropes_section_bytes(const TreeData& data);

// "SCENE", "NODES", ... for the known kinds, "UNKNOWN" otherwise.
const char* section_name(uint32_t kind);

}  // namespace kdt::format
