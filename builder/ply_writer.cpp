#include "builder/ply_writer.h"

#include <bit>
#include <cstdint>
#include <cstring>
#include <stdexcept>

#include "format/file_io.h"

namespace kdt::builder {

static_assert(std::endian::native == std::endian::little, "the PLY written is little-endian, as this machine");

namespace {
constexpr size_t kFlushBytes = size_t(1) << 24;
constexpr size_t kFaceBytes = 1 + 3 * sizeof(int32_t);
}  // namespace

PlyWriter::PlyWriter(const std::string& path, std::span<const Vec3f> vertices, uint64_t face_count,
                     const std::string& comment)
    : path_(path), faces_expected_(face_count) {
  if (comment.find('\n') != std::string::npos) throw std::invalid_argument(path + ": a PLY comment is one line");
  if (vertices.size() > size_t(INT32_MAX)) throw std::length_error(path + ": more vertices than PLY's int indices hold");
  try {
    file_ = std::make_unique<format::OutputFile>(path, "mesh");
    const std::string header = "ply\nformat binary_little_endian 1.0\ncomment " + comment + "\nelement vertex " +
                               std::to_string(vertices.size()) +
                               "\nproperty float x\nproperty float y\nproperty float z\nelement face " +
                               std::to_string(face_count) + "\nproperty list uchar int vertex_indices\nend_header\n";
    file_->write(header.data(), header.size());
    file_->write(vertices.data(), vertices.size() * sizeof(Vec3f));
  } catch (const format::FileError& e) {
    throw std::runtime_error(e.what());
  }
  buffer_.reserve(kFlushBytes + kFaceBytes);
}

PlyWriter::~PlyWriter() = default;  // uncommitted: OutputFile removes the temporary file

void PlyWriter::face(uint32_t a, uint32_t b, uint32_t c) {
  const int32_t v[3] = {int32_t(a), int32_t(b), int32_t(c)};
  buffer_.push_back(3);
  const auto* bytes = reinterpret_cast<const unsigned char*>(v);
  buffer_.insert(buffer_.end(), bytes, bytes + sizeof v);
  ++faces_written_;
  if (buffer_.size() >= kFlushBytes) flush();
}

void PlyWriter::flush() {
  try {
    file_->write(buffer_.data(), buffer_.size());
  } catch (const format::FileError& e) {
    throw std::runtime_error(e.what());
  }
  buffer_.clear();
}

void PlyWriter::commit() {
  if (faces_written_ != faces_expected_)
    throw std::logic_error(path_ + ": " + std::to_string(faces_written_) + " faces written, " +
                           std::to_string(faces_expected_) + " announced");
  flush();
  try {
    file_->commit();
  } catch (const format::FileError& e) {
    throw std::runtime_error(e.what());
  }
}

void write_ply(const std::string& path, const TriangleSoup& soup, const std::string& comment) {
  PlyWriter writer(path, soup.vertices, soup.triangles.size(), comment);
  for (const auto& t : soup.triangles) writer.face(t[0], t[1], t[2]);
  writer.commit();
}

}  // namespace kdt::builder
