// Atomic file writes, shared by the engines' checkpoints and the run folders: write under a temporary name
// in the destination folder, flush to disk, then rename. A reader (or a killed run) never sees a
// half-written file under the final name.
#pragma once

#include <filesystem>
#include <string>

namespace rockcreep::io {

// The temporary name used for `final_path` while it is written: "<name>.part" in the same folder.
std::filesystem::path part_path(const std::filesystem::path &final_path);

// Writes `content` to part_path(path), flushes it to disk, renames it to `path`. Throws
// std::runtime_error naming the file on any failure (and removes the temporary).
void write_file_atomically(const std::filesystem::path &path, const std::string &content);

// Renames part_path(path) to path; throws std::runtime_error on failure.
void commit_part(const std::filesystem::path &path);

}  // namespace rockcreep::io
