// Writing: lay the sections out (64-byte aligned, each with its checksum) and write them through
// OutputFile (temporary file, fsync, rename). The tree is checked with the reader's own checks first.
// Triangle records from a TriangleSource are made a chunk at a time, once for the checks and the
// checksum (the directory, at the file's start, holds it) and once to write them: the file stays
// written front to back, so a character device still works, and no record is held beyond a chunk.
#include <algorithm>
#include <cstring>

#include "format/checks.h"
#include "format/checksum.h"
#include "format/file_io.h"

namespace kdt::format {
namespace {

uint64_t align_up(uint64_t x) { return (x + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment; }

// Records made per call of a TriangleSource: 6 MiB.
constexpr uint64_t kChunkRecords = uint64_t(1) << 16;

struct Planned {
  SectionEntry entry;
  const void* data;
  bool from_source = false;  // the TRIANGLES section of write_tree(path, data, source)
};

struct Plan {
  FileHeader header{};
  std::vector<unsigned char> ropes;  // the ROPES section, assembled (its parts are separate arrays)
  std::vector<Planned> sections;
  std::vector<SectionEntry> directory() const {
    std::vector<SectionEntry> d;
    for (const Planned& p : sections) d.push_back(p.entry);
    return d;
  }
};

// Gives USE(first, records) the records of SOURCE, COUNT in all, a chunk at a time.
template <class Use>
void for_each_chunk(const TriangleSource& source, uint64_t count, Use&& use) {
  std::vector<TriangleRecord> chunk(size_t(std::min(count, kChunkRecords)));
  for (uint64_t first = 0; first < count; first += chunk.size()) {
    const std::span<TriangleRecord> part(chunk.data(), size_t(std::min<uint64_t>(chunk.size(), count - first)));
    source(first, part);
    use(first, std::span<const TriangleRecord>(part));
  }
}

// Section order: SCENE, NODES, LEAF_REFS, TRIANGLES, then the optional ones when present.
// STREAMED_CHECKSUM: the checksum of the records a TriangleSource makes, when it makes them.
Plan plan_file(const TreeData& t, const uint64_t* streamed_checksum = nullptr) {
  Plan plan;
  auto add = [&](SectionKind kind, uint32_t flags, const void* data, uint64_t size) {
    plan.sections.push_back({SectionEntry{uint32_t(kind), flags, 0, size, checksum(data, size)}, data});
  };
  add(SectionKind::kScene, 0, &t.scene, sizeof t.scene);
  add(SectionKind::kNodes, 0, t.nodes.data(), t.nodes.size() * sizeof(Node));
  add(SectionKind::kLeafRefs, 0, t.leaf_refs.data(), t.leaf_refs.size() * sizeof(uint32_t));
  if (streamed_checksum) {
    const uint64_t size = uint64_t(t.scene.triangle_count) * sizeof(TriangleRecord);
    plan.sections.push_back({SectionEntry{uint32_t(SectionKind::kTriangles), 0, 0, size, *streamed_checksum}, nullptr, true});
  } else {
    add(SectionKind::kTriangles, 0, t.triangles.data(), t.triangles.size() * sizeof(TriangleRecord));
  }
  if (!t.face_ids.empty())
    add(SectionKind::kFaceIds, kSectionOptional, t.face_ids.data(), t.face_ids.size() * sizeof(uint32_t));
  if (t.has_build_info)
    add(SectionKind::kBuildInfo, kSectionOptional, &t.build_info, sizeof t.build_info);
  if (!t.robust_records.empty()) {
    add(SectionKind::kRobustRecords, kSectionOptional, t.robust_records.data(), t.robust_records.size() * sizeof(RobustRecord));
    add(SectionKind::kVertices, kSectionOptional, t.vertices.data(), t.vertices.size() * sizeof(float));
  }
  if (t.record_scale.scale_log2 != 0)  // not optional: a reader that ignored it would misread the records
    add(SectionKind::kRecordScale, 0, &t.record_scale, sizeof t.record_scale);
  plan.ropes = ropes_section_bytes(t);
  if (!plan.ropes.empty()) add(SectionKind::kRopes, kSectionOptional, plan.ropes.data(), plan.ropes.size());

  FileHeader& h = plan.header;
  std::memcpy(h.magic, kMagic, sizeof kMagic);
  h.version_major = kVersionMajor;
  h.version_minor = plan.ropes.empty() ? kVersionMinorWithoutRopes : kVersionMinor;
  h.section_count = uint32_t(plan.sections.size());
  h.directory_offset = sizeof(FileHeader);
  uint64_t end = h.directory_offset + plan.sections.size() * sizeof(SectionEntry);
  for (Planned& p : plan.sections) {
    p.entry.offset = align_up(end);
    end = p.entry.offset + p.entry.size;
  }
  h.file_size = end;
  const std::vector<SectionEntry> dir = plan.directory();
  h.directory_checksum = checksum(dir.data(), dir.size() * sizeof(SectionEntry));
  h.header_checksum = checksum(&h, offsetof(FileHeader, header_checksum));
  return plan;
}

// The header and directory, padded up to the first section.
std::vector<unsigned char> head_bytes(const Plan& plan) {
  const std::vector<SectionEntry> dir = plan.directory();
  const uint64_t first = plan.sections.empty() ? plan.header.file_size : plan.sections[0].entry.offset;
  std::vector<unsigned char> out(first, 0);
  std::memcpy(out.data(), &plan.header, sizeof plan.header);
  std::memcpy(out.data() + plan.header.directory_offset, dir.data(), dir.size() * sizeof(SectionEntry));
  return out;
}

// The sections at their planned offsets, zeros between them; records from SOURCE where planned so.
// Returns the checksum of the records SOURCE gave this time (0 without a source).
uint64_t write_planned(OutputFile& file, const Plan& plan, const TriangleSource* source = nullptr) {
  static const unsigned char zeros[kSectionAlignment] = {};
  const std::vector<unsigned char> head = head_bytes(plan);
  file.write(head.data(), head.size());
  uint64_t streamed = 0;
  for (const Planned& p : plan.sections) {
    if (p.entry.offset > file.written()) file.write(zeros, size_t(p.entry.offset - file.written()));
    if (!p.from_source) {
      file.write(p.data, size_t(p.entry.size));
      continue;
    }
    ChecksumStream sum;
    for_each_chunk(*source, p.entry.size / sizeof(TriangleRecord), [&](uint64_t, std::span<const TriangleRecord> part) {
      sum.update(part.data(), part.size_bytes());
      file.write(part.data(), part.size_bytes());
    });
    streamed = sum.digest();
  }
  return streamed;
}

}  // namespace

TreeView view_of(const TreeData& data) {
  TreeView v;
  v.scene = &data.scene;
  v.nodes = data.nodes;
  v.leaf_refs = data.leaf_refs;
  v.triangles = data.triangles;
  v.face_ids = data.face_ids;
  v.build_info = data.has_build_info ? &data.build_info : nullptr;
  v.record_scale_log2 = data.record_scale.scale_log2;
  v.robust_records = data.robust_records;
  v.vertices = data.vertices;
  v.ropes = !data.rope_leaf_index.empty() || !data.rope_leaves.empty();
  v.rope_leaf_index = data.rope_leaf_index;
  v.rope_leaves = data.rope_leaves;
  return v;
}

std::vector<unsigned char> ropes_section_bytes(const TreeData& data) {
  if (data.rope_leaf_index.empty() && data.rope_leaves.empty()) return {};
  const uint64_t nodes = data.rope_leaf_index.size(), leaves = data.rope_leaves.size();
  std::vector<unsigned char> out(ropes_section_size(nodes, leaves), 0);
  const RopesHeader header{uint32_t(leaves), uint32_t(nodes), {0, 0}};
  std::memcpy(out.data(), &header, sizeof header);
  if (nodes) std::memcpy(out.data() + sizeof header, data.rope_leaf_index.data(), nodes * sizeof(uint32_t));
  if (leaves) std::memcpy(out.data() + rope_leaves_offset(nodes), data.rope_leaves.data(), leaves * sizeof(RopeLeaf));
  return out;
}

std::vector<unsigned char> serialize_tree(const TreeData& data) {
  const Plan plan = plan_file(data);
  std::vector<unsigned char> out = head_bytes(plan);
  out.resize(plan.header.file_size, 0);
  for (const Planned& p : plan.sections)
    if (p.entry.size) std::memcpy(out.data() + p.entry.offset, p.data, p.entry.size);
  return out;
}

void write_tree(const std::string& path, const TreeData& data) {
  detail::CheckLog log(path + ": refusing to write an invalid tree", /*strict=*/true);
  detail::check_tree(view_of(data), log);

  const Plan plan = plan_file(data);
  try {
    OutputFile file(path, "tree");
    write_planned(file, plan);
    file.commit();
  } catch (const FileError& e) {
    throw FormatError(e.what());  // the one error type of the format's API
  }
}

void write_tree(const std::string& path, const TreeData& data, const TriangleSource& source) {
  if (!data.triangles.empty() || !source)
    throw FormatError(path + ": refusing to write: a tree written from a record source holds no records of its own");
  detail::CheckLog log(path + ": refusing to write an invalid tree", /*strict=*/true);
  // The scene's triangle count is the source's record count by definition here, so the check of
  // the one against the other passes; every other check sees the true count.
  TreeView view = view_of(data);
  view.records_made_apart = data.scene.triangle_count;
  detail::check_tree(view, log);
  const uint64_t count = data.scene.triangle_count;
  ChecksumStream sum;
  for_each_chunk(source, count, [&](uint64_t first, std::span<const TriangleRecord> part) {
    if (std::string problem = detail::check_triangles(part, first); !problem.empty()) log.record("triangles", problem);
    sum.update(part.data(), part.size_bytes());
  });
  const uint64_t checked = sum.digest();

  const Plan plan = plan_file(data, &checked);
  try {
    OutputFile file(path, "tree");
    if (write_planned(file, plan, &source) != checked)
      throw FormatError(path + ": the triangle records changed between the check and the write; nothing written");
    file.commit();
  } catch (const FileError& e) {
    throw FormatError(e.what());
  }
}

}  // namespace kdt::format
