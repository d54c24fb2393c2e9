#include "tracer/ray_files.h"

#include <unistd.h>

#include <bit>
#include <cerrno>
#include <cstring>
#include <filesystem>

namespace kdt::tracer {
namespace {

static_assert(std::endian::native == std::endian::little, "rays/hits files are little-endian");

[[noreturn]] void fail(const std::string& path, const std::string& problem) {
  throw RayFileError(path + ": " + problem);
}

std::string errno_text() { return std::strerror(errno); }

// Opens PATH, checks MAGIC and that the size is header + count * RECORD; returns the count.
std::FILE* open_checked(const std::string& path, const char (&magic)[8], uint64_t record,
                        const char* kind, uint64_t& count) {
  std::error_code ec;
  const uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) fail(path, std::string("cannot open ") + kind + " file: " + ec.message());
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) fail(path, std::string("cannot open ") + kind + " file: " + errno_text());
  unsigned char header[kRayFileHeaderBytes];
  if (size < kRayFileHeaderBytes || std::fread(header, 1, sizeof header, f) != sizeof header) {
    std::fclose(f);
    fail(path, std::string("short file: a ") + kind + " file starts with a 16-byte header, this one has " +
                   std::to_string(size) + " bytes");
  }
  if (std::memcmp(header, magic, 8) != 0) {
    std::fclose(f);
    fail(path, std::string("bad magic: not a ") + kind + " file (expected '" +
                   std::string(magic, 8) + "')");
  }
  std::memcpy(&count, header + 8, 8);
  const uint64_t payload = size - kRayFileHeaderBytes;
  if (count > payload / record || payload != count * record) {
    std::fclose(f);
    fail(path, "count mismatch: the header says " + std::to_string(count) + " records of " +
                   std::to_string(record) + " bytes, the file holds " + std::to_string(payload) +
                   " bytes after the header");
  }
  return f;
}

std::string temp_name(const std::string& path) {
  return path + ".tmp." + std::to_string(::getpid());
}

template <class T>
void write_whole(const std::string& path, const char (&magic)[8], std::span<const T> records) {
  const std::string temp = temp_name(path);
  std::FILE* f = std::fopen(temp.c_str(), "wb");
  if (!f) fail(path, "cannot create " + temp + ": " + errno_text());
  const uint64_t count = records.size();
  bool ok = std::fwrite(magic, 1, 8, f) == 8 && std::fwrite(&count, 8, 1, f) == 1 &&
            (records.empty() || std::fwrite(records.data(), sizeof(T), records.size(), f) == records.size());
  ok = (std::fclose(f) == 0) && ok;
  if (!ok || std::rename(temp.c_str(), path.c_str()) != 0) {
    const std::string why = errno_text();
    std::remove(temp.c_str());
    fail(path, "write failed: " + why);
  }
}

template <class T>
std::vector<T> read_whole(const std::string& path, const char (&magic)[8], const char* kind) {
  uint64_t count = 0;
  std::FILE* f = open_checked(path, magic, sizeof(T), kind, count);
  std::vector<T> out(count);
  const bool ok = count == 0 || std::fread(out.data(), sizeof(T), count, f) == count;
  std::fclose(f);
  if (!ok) fail(path, "read failed (file changed while reading?)");
  return out;
}

}  // namespace

RaysReader::RaysReader(const std::string& path) : path_(path) {
  file_ = open_checked(path, kRaysMagic, sizeof(Ray), "rays", count_);
}

RaysReader::~RaysReader() {
  if (file_) std::fclose(file_);
}

void RaysReader::read(uint64_t first, std::span<Ray> out) {
  if (first > count_ || out.size() > count_ - first) {
    fail(path_, "ray range " + std::to_string(first) + "+" + std::to_string(out.size()) +
                    " beyond the " + std::to_string(count_) + " rays of the file");
  }
  if (out.empty()) return;
  const uint64_t offset = kRayFileHeaderBytes + first * sizeof(Ray);
  if (::fseeko(file_, off_t(offset), SEEK_SET) != 0 ||
      std::fread(out.data(), sizeof(Ray), out.size(), file_) != out.size()) {
    fail(path_, "read failed at ray " + std::to_string(first));
  }
}

std::vector<Ray> read_rays(const std::string& path) { return read_whole<Ray>(path, kRaysMagic, "rays"); }
std::vector<Hit> read_hits(const std::string& path) { return read_whole<Hit>(path, kHitsMagic, "hits"); }

void write_rays(const std::string& path, std::span<const Ray> rays) { write_whole(path, kRaysMagic, rays); }
void write_hits(const std::string& path, std::span<const Hit> hits) { write_whole(path, kHitsMagic, hits); }

HitsWriter::HitsWriter(const std::string& path, uint64_t count)
    : path_(path), temp_(temp_name(path)), count_(count) {
  file_ = std::fopen(temp_.c_str(), "wb");
  if (!file_) fail(path_, "cannot create " + temp_ + ": " + errno_text());
  if (std::fwrite(kHitsMagic, 1, 8, file_) != 8 || std::fwrite(&count_, 8, 1, file_) != 1) {
    std::fclose(file_);
    file_ = nullptr;
    std::remove(temp_.c_str());
    fail(path_, "write failed: " + errno_text());
  }
}

HitsWriter::~HitsWriter() {
  if (file_) {
    std::fclose(file_);
    std::remove(temp_.c_str());
  }
}

void HitsWriter::append(std::span<const Hit> hits) {
  if (!file_) fail(path_, "write after commit");
  if (hits.size() > count_ - written_) fail(path_, "more hits than announced in the header");
  if (!hits.empty() && std::fwrite(hits.data(), sizeof(Hit), hits.size(), file_) != hits.size()) {
    fail(path_, "write failed: " + errno_text());
  }
  written_ += hits.size();
}

void HitsWriter::commit() {
  if (!file_) fail(path_, "committed twice");
  if (written_ != count_) {
    fail(path_, "only " + std::to_string(written_) + " of " + std::to_string(count_) + " hits written");
  }
  const bool closed = std::fclose(file_) == 0;
  file_ = nullptr;
  if (!closed || std::rename(temp_.c_str(), path_.c_str()) != 0) {
    const std::string why = errno_text();
    std::remove(temp_.c_str());
    fail(path_, "write failed: " + why);
  }
}

}  // namespace kdt::tracer
