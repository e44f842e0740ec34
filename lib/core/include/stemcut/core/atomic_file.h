// Reading whole files, and writing them safely. Every file stemcut writes goes
// through WriteFileAtomic: the content is
// written to a temporary file in the destination's directory and renamed over
// the destination, so a reader (or a crash) never sees half a file.
#pragma once

#include <filesystem>
#include <functional>
#include <string>
#include <string_view>

namespace stemcut {

// Writes `content` to `path` atomically; creates missing parent directories.
// Throws InputError naming the path when it cannot be written; the temporary
// file is removed and any existing file at `path` is left as it was.
void WriteFileAtomic(const std::filesystem::path& path, std::string_view content);

// The largest inputs stemcut reads whole, in bytes: a table (1 GiB would be
// ten million trials), and a manifest, configuration, scene or parameter file.
inline constexpr size_t kMaxTableBytes = size_t{256} << 20;
inline constexpr size_t kMaxConfigBytes = size_t{4} << 20;

// The bytes of a file, at most `max_bytes` of them. Throws InputError naming
// the path when it is missing, a directory, unreadable or larger (a device
// or pipe is read up to the limit, never without end).
std::string ReadFile(const std::string& path, size_t max_bytes = kMaxTableBytes);

// The bytes of a file, handed to `consume` in pieces of up to 1 MiB (for files
// too large to hold, e.g. videos being hashed). Throws as ReadFile does.
void ReadFileInChunks(const std::string& path,
                      const std::function<void(std::string_view)>& consume);

}  // namespace stemcut
