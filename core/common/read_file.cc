#include "core/common/read_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "absl/strings/str_cat.h"

namespace taskseq::common {

namespace {

// Closes a descriptor on scope exit.
class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const { return fd_; }

 private:
  int fd_;
};

std::string MiB(size_t bytes) {
  return bytes % (1 << 20) == 0 ? absl::StrCat(bytes >> 20, " MiB") : absl::StrCat(bytes, " bytes");
}

}  // namespace

absl::StatusOr<std::string> ReadRegularFile(const std::filesystem::path& path, size_t max_bytes,
                                            absl::string_view what, FinalLink final_link) {
  if (path.native().find('\0') != std::string::npos) {
    return absl::InvalidArgumentError(absl::StrCat(what, ": the path holds a NUL byte"));
  }
  // Non-blocking, so that opening a FIFO returns at once; fstat then refuses it.
  const int no_follow = final_link == FinalLink::kRefuse ? O_NOFOLLOW : 0;
  const FileDescriptor fd(open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | no_follow));
  if (fd.get() < 0) {
    const int error = errno;
    if (error == ENOENT || error == ENOTDIR) {
      return absl::NotFoundError(absl::StrCat(what, ": no such file"));
    }
    if (error == ELOOP && final_link == FinalLink::kRefuse) {
      return absl::InvalidArgumentError(absl::StrCat(what, ": is a link, not a file"));
    }
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": cannot open it (", std::strerror(error), ")"));
  }
  struct stat info {};
  if (fstat(fd.get(), &info) != 0) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": cannot read it (", std::strerror(errno), ")"));
  }
  if (!S_ISREG(info.st_mode)) {
    return absl::InvalidArgumentError(absl::StrCat(
        what, S_ISDIR(info.st_mode) ? ": is a folder, not a file" : ": is not a regular file"));
  }
  const auto size = static_cast<size_t>(info.st_size);
  if (size > max_bytes) {
    return absl::InvalidArgumentError(
        absl::StrCat(what, ": ", size, " bytes, more than it may have (", MiB(max_bytes), ")"));
  }
  std::string bytes(size, '\0');
  size_t done = 0;
  while (done < size) {
    const ssize_t n = read(fd.get(), bytes.data() + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      return absl::InvalidArgumentError(
          absl::StrCat(what, ": cannot read it (", std::strerror(errno), ")"));
    }
    if (n == 0) break;  // it shrank while being read
    done += static_cast<size_t>(n);
  }
  bytes.resize(done);
  return bytes;
}

}  // namespace taskseq::common
