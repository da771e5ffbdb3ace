#pragma once
// Output files that appear whole or not at all: each is written under an obviously temporary name
// in its own directory (`run.partial-<pid>.mp4`: the extension stays last, since OpenCV and FFmpeg
// pick the container by it) and renamed to its final name on success. A run killed outright leaves
// only such a file, which the next run writing the same output removes.
#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace bc {

// `dir/stem.partial-<pid>.ext` for `dir/stem.ext` (`dir/name.partial-<pid>` with no extension).
std::string partial_name(const std::string& final_path, long pid);
// The partial name of this process.
std::string partial_name(const std::string& final_path);

// Why `path` cannot be written as an output, or nothing if it can: it exists (and not `force`), it
// is a directory, its directory does not exist or is not writable. Checked before a run starts.
std::optional<std::string> output_problem(const std::string& path, bool force);

// Why `dir` cannot hold PNG snapshots (missing parent, not a directory, not writable), or nothing.
// A missing `dir` whose parent is writable is fine: it is created.
std::optional<std::string> directory_problem(const std::string& dir);

// "<path>: given as two outputs" if two of the non-empty `paths` name the same file, else nothing.
std::optional<std::string> same_output(const std::vector<std::string>& paths);

// Removes partial files of `final_path` left by processes that no longer exist.
void remove_stale_partials(const std::string& final_path);

// One output under its temporary name until commit(); removed if never committed.
class PendingFile {
 public:
  explicit PendingFile(std::string final_path);
  ~PendingFile();
  PendingFile(const PendingFile&) = delete;
  PendingFile& operator=(const PendingFile&) = delete;

  const std::string& final_path() const { return final_; }
  const std::string& temp_path() const { return temp_; }
  // Renames the temporary file to the final name (replacing one that exists); throws
  // std::runtime_error if that fails.
  void commit();
  // Removes the temporary file.
  void discard();

 private:
  std::string final_;
  std::string temp_;
  bool done_ = false;
};

// Writes bytes-producing `write(temp_path)` under a temporary name, then renames; on failure nothing
// is left. Returns false if `write` returned false or the rename failed.
bool write_atomically(const std::string& final_path, const std::function<bool(const std::string&)>& write);

}  // namespace bc
