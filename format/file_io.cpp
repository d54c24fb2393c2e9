#include "format/file_io.h"

#include <dirent.h>
#include <fcntl.h>
#include <limits.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstring>
#include <mutex>

namespace kdt::format {
namespace {

std::string errno_text(int err) { return std::strerror(err); }

const char* kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  return "not a regular file";
}

std::string directory_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  return slash == 0 ? "/" : path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const size_t slash = path.find_last_of('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

// PATH with every symlink along the last component followed (the target need not exist).
std::string resolve_links(const std::string& path) {
  std::string p = path;
  for (int hop = 0; hop < 40; ++hop) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    char buffer[PATH_MAX];
    const ssize_t n = ::readlink(p.c_str(), buffer, sizeof buffer - 1);
    if (n <= 0) return p;
    std::string link(buffer, size_t(n));
    if (link[0] != '/') link = directory_of(p) + "/" + link;
    p = link;
  }
  throw FileError(path + ": too many levels of symbolic links");
}

// Temporary files of this process, for the SIGINT / SIGTERM handler (fixed storage: a handler
// may not allocate).
constexpr int kSlots = 16;
char g_temp_path[kSlots][PATH_MAX];
std::atomic<bool> g_temp_used[kSlots];
std::once_flag g_handlers_installed;

void remove_temps_and_reraise(int sig) {
  for (int i = 0; i < kSlots; ++i)
    if (g_temp_used[i].load()) ::unlink(g_temp_path[i]);
  ::signal(sig, SIG_DFL);
  ::raise(sig);
}

void install_handlers() {
  for (const int sig : {SIGINT, SIGTERM, SIGHUP}) {
    struct sigaction old {};
    if (::sigaction(sig, nullptr, &old) != 0) continue;
    // Only where nobody else handles the signal (a host program, Python, keeps its own).
    if (!(old.sa_flags & SA_SIGINFO) && old.sa_handler == SIG_DFL) {
      struct sigaction sa {};
      sa.sa_handler = remove_temps_and_reraise;
      sigemptyset(&sa.sa_mask);
      ::sigaction(sig, &sa, nullptr);
    }
  }
}

int register_temp(const std::string& temp) {
  std::call_once(g_handlers_installed, install_handlers);
  if (temp.size() >= PATH_MAX) return -1;
  for (int i = 0; i < kSlots; ++i) {
    bool expected = false;
    if (g_temp_used[i].load() || !g_temp_used[i].compare_exchange_strong(expected, true)) continue;
    // Written after claiming: a signal in between unlinks a stale or partial name, harmlessly.
    std::memcpy(g_temp_path[i], temp.c_str(), temp.size() + 1);
    return i;
  }
  return -1;  // more than kSlots outputs at once: this one is not removed on a signal
}

void unregister_temp(int slot) {
  if (slot >= 0) g_temp_used[slot].store(false);
}

// Removes TARGET.tmp.<pid> files whose process no longer exists (left by a killed run).
void remove_stale_temps(const std::string& target) {
  const std::string dir = directory_of(target), prefix = base_of(target) + ".tmp.";
  DIR* d = ::opendir(dir.c_str());
  if (!d) return;
  while (const dirent* e = ::readdir(d)) {
    const std::string name = e->d_name;
    if (name.size() <= prefix.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    const std::string digits = name.substr(prefix.size());
    if (digits.size() > 9 || !std::all_of(digits.begin(), digits.end(), [](char c) { return c >= '0' && c <= '9'; }))
      continue;
    const pid_t pid = pid_t(std::stol(digits));
    if (pid > 0 && pid != ::getpid() && ::kill(pid, 0) != 0 && errno == ESRCH) ::unlink((dir + "/" + name).c_str());
  }
  ::closedir(d);
}

}  // namespace

int open_regular_input(const std::string& path, const char* what) {
  // O_NONBLOCK: a FIFO must not block the open; the type is checked on the open descriptor.
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw FileError(path + ": cannot open the " + what + ": " + errno_text(errno));
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw FileError(path + ": cannot read the " + what + ": " + errno_text(err));
  }
  if (!S_ISREG(st.st_mode)) {
    ::close(fd);
    throw FileError(path + ": is " + kind_of(st.st_mode) + ", not a " + what + " file");
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  return fd;
}

uint64_t file_size_of(int fd, const std::string& path) {
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw FileError(path + ": cannot read its size: " + errno_text(errno));
  return uint64_t(st.st_size);
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void refuse_same_file(const std::string& output, const std::string& input, const char* what) {
  if (same_file(output, input))
    throw FileError(output + ": is the input " + what + " (" + input + "); refusing to overwrite it");
}

std::string temp_name_for(const std::string& target) { return target + ".tmp." + std::to_string(::getpid()); }

OutputFile::OutputFile(const std::string& path, const char* what) : path_(path) {
  if (path.empty()) throw FileError(std::string("empty path given for the ") + what);
  target_ = resolve_links(path);
  struct stat st {};
  const bool exists = ::stat(target_.c_str(), &st) == 0;
  if (exists && S_ISCHR(st.st_mode)) {  // /dev/null and the like: written in place
    fd_ = ::open(target_.c_str(), O_WRONLY | O_CLOEXEC);
    if (fd_ < 0) fail(std::string("cannot open the device for the ") + what);
    return;
  }
  if (exists && !S_ISREG(st.st_mode))
    throw FileError(path + ": is " + kind_of(st.st_mode) + "; refusing to write the " + what + " there");
  remove_stale_temps(target_);
  temp_ = temp_name_for(target_);
  fd_ = ::open(temp_.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0666);
  if (fd_ < 0) fail("cannot create " + temp_ + " for the " + what);
  slot_ = register_temp(temp_);
  if (exists) (void)::fchmod(fd_, st.st_mode & 07777);  // a replaced file keeps its permissions
}

OutputFile::~OutputFile() {
  if (fd_ >= 0) ::close(fd_);
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
  unregister_temp(slot_);
}

void OutputFile::fail(const std::string& what) const {
  throw FileError(path_ + ": " + what + ": " + errno_text(errno));
}

void OutputFile::write(const void* data, size_t bytes) {
  if (fd_ < 0) throw FileError(path_ + ": write after commit");
  const auto* p = static_cast<const unsigned char*>(data);
  while (bytes > 0) {
    const ssize_t n = ::write(fd_, p, std::min<size_t>(bytes, size_t(1) << 30));
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      if (n == 0) errno = EIO;
      fail("cannot write");
    }
    p += n;
    bytes -= size_t(n);
    written_ += uint64_t(n);
  }
}

void OutputFile::commit() {
  if (fd_ < 0) throw FileError(path_ + ": committed twice");
  if (temp_.empty()) {  // a device: nothing to sync or rename
    const int fd = fd_;
    fd_ = -1;
    if (::close(fd) != 0) fail("cannot close");
    committed_ = true;
    return;
  }
  if (::fsync(fd_) != 0) fail("cannot write (sync)");
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) fail("cannot write (close)");
  if (::rename(temp_.c_str(), target_.c_str()) != 0) fail("cannot rename " + temp_ + " onto " + target_);
  committed_ = true;
  unregister_temp(slot_);
  slot_ = -1;
  // Make the rename itself durable; a failure here loses nothing already written.
  const int dfd = ::open(directory_of(target_).c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    (void)::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace kdt::format
