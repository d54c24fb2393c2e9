// Binary little-endian PLY output (float x, y, z; faces as uchar-counted int lists), the layout
// builder/mesh_input reads fastest, written through format's OutputFile: to a temporary file,
// then renamed, so that a failed or interrupted write leaves no partial mesh. Faces stream in,
// so a mesh of hundreds of millions of triangles need not be held to be written.
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "builder/triangle_soup.h"

namespace kdt::format {
class OutputFile;
}

namespace kdt::builder {

class PlyWriter {
 public:
  // Opens PATH for a mesh of VERTICES (written now) and FACE_COUNT faces (given to face()).
  // COMMENT goes into the header (one line). Throws std::runtime_error "PATH: problem".
  PlyWriter(const std::string& path, std::span<const Vec3f> vertices, uint64_t face_count,
            const std::string& comment);
  ~PlyWriter();

  void face(uint32_t a, uint32_t b, uint32_t c);
  // Renames the finished file onto PATH; throws when fewer or more faces came than announced.
  void commit();

 private:
  void flush();
  std::unique_ptr<format::OutputFile> file_;
  std::string path_;
  uint64_t faces_expected_, faces_written_ = 0;
  std::vector<unsigned char> buffer_;
};

// The whole of SOUP to PATH as above.
void write_ply(const std::string& path, const TriangleSoup& soup, const std::string& comment);

}  // namespace kdt::builder
