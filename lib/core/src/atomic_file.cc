#include "stemcut/core/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "stemcut/core/error.h"

namespace stemcut {
namespace {

std::string ErrnoText() {
  return std::strerror(errno);
}

}  // namespace

void ReadFileInChunks(const std::string& path,
                      const std::function<void(std::string_view)>& consume) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw InputError({path, 0, 0, ""}, "is a directory, expected a file");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw InputError({path, 0, 0, ""}, std::filesystem::exists(path, ec)
                                           ? "cannot open file for reading: permission denied"
                                           : "no such file");
  }
  std::vector<char> chunk(1 << 20);
  while (in) {
    in.read(chunk.data(), static_cast<std::streamsize>(chunk.size()));
    if (in.gcount() > 0) consume(std::string_view(chunk.data(), static_cast<size_t>(in.gcount())));
  }
  if (in.bad()) throw InputError({path, 0, 0, ""}, "read error");
}

namespace {

struct TooLarge {};

std::string Size(size_t bytes) {
  return bytes >= (size_t{1} << 20) ? std::to_string(bytes >> 20) + " MiB"
                                    : std::to_string(bytes) + " bytes";
}

}  // namespace

std::string ReadFile(const std::string& path, size_t max_bytes) {
  std::error_code ec;
  const auto status = std::filesystem::status(path, ec);
  if (!ec && std::filesystem::is_regular_file(status)) {
    const auto size = std::filesystem::file_size(path, ec);
    if (!ec && size > max_bytes) {
      throw InputError({path, 0, 0, ""}, "is " + Size(static_cast<size_t>(size)) +
                                             ", more than the " + Size(max_bytes) +
                                             " stemcut reads as one input");
    }
  }
  std::string content;
  try {
    ReadFileInChunks(path, [&](std::string_view bytes) {
      if (content.size() + bytes.size() > max_bytes) throw TooLarge{};
      content.append(bytes);
    });
  } catch (const TooLarge&) {
    throw InputError({path, 0, 0, ""},
                     "holds more than the " + Size(max_bytes) + " stemcut reads as one input");
  }
  return content;
}

void WriteFileAtomic(const std::filesystem::path& path, std::string_view content) {
  static std::atomic<unsigned> counter{0};
  const std::string shown = path.string();
  std::error_code ec;
  const std::filesystem::path parent = path.parent_path();
  if (!parent.empty()) {
    std::filesystem::create_directories(parent, ec);
    if (ec) throw InputError({shown, 0, 0, ""}, "cannot create directory: " + ec.message());
  }
  const std::filesystem::path tmp =
      path.string() + ".tmp." + std::to_string(::getpid()) + "." + std::to_string(counter++);

  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw InputError({shown, 0, 0, ""}, "cannot write: " + ErrnoText());
  size_t written = 0;
  while (written < content.size()) {
    const ssize_t n = ::write(fd, content.data() + written, content.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const std::string why = ErrnoText();
      ::close(fd);
      std::filesystem::remove(tmp, ec);
      throw InputError({shown, 0, 0, ""}, "cannot write: " + why);
    }
    written += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0) {
    const std::string why = ErrnoText();
    std::filesystem::remove(tmp, ec);
    throw InputError({shown, 0, 0, ""}, "cannot write: " + why);
  }
  std::filesystem::rename(tmp, path, ec);
  if (ec) {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
    throw InputError({shown, 0, 0, ""}, "cannot replace file: " + ec.message());
  }
}

}  // namespace stemcut
