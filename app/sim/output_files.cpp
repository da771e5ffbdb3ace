#include "app/sim/output_files.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <system_error>

namespace bc {
namespace fs = std::filesystem;

namespace {

// The directory an output goes to ("." for a bare file name).
fs::path parent_of(const std::string& path) {
  const fs::path p(path);
  return p.has_parent_path() ? p.parent_path() : fs::path(".");
}

const char* kMarker = ".partial-";

}  // namespace

std::string partial_name(const std::string& final_path, long pid) {
  const fs::path p(final_path);
  const std::string ext = p.extension().string();
  const std::string stem = p.stem().string();
  const std::string name = stem + kMarker + std::to_string(pid) + ext;
  return p.has_parent_path() ? (p.parent_path() / name).string() : name;
}

std::string partial_name(const std::string& final_path) { return partial_name(final_path, static_cast<long>(::getpid())); }

std::optional<std::string> output_problem(const std::string& path, bool force) {
  if (path.empty()) return std::string("empty file name");
  std::error_code ec;
  const fs::path dir = parent_of(path);
  if (!fs::is_directory(dir, ec)) return path + ": directory " + dir.string() + " does not exist";
  if (::access(dir.c_str(), W_OK | X_OK) != 0) return path + ": directory " + dir.string() + " is not writable";
  const fs::file_status st = fs::status(path, ec);
  if (fs::is_directory(st)) return path + ": is a directory";
  if (fs::exists(st) && !force) return path + ": exists (pass --force to overwrite)";
  return std::nullopt;
}

std::optional<std::string> directory_problem(const std::string& dir) {
  if (dir.empty()) return std::string("empty directory name");
  std::error_code ec;
  const fs::file_status st = fs::status(dir, ec);
  if (fs::exists(st)) {
    if (!fs::is_directory(st)) return dir + ": not a directory";
    if (::access(dir.c_str(), W_OK | X_OK) != 0) return dir + ": directory is not writable";
    return std::nullopt;
  }
  const fs::path parent = parent_of(fs::path(dir).lexically_normal().string());
  if (!fs::is_directory(parent, ec)) return dir + ": directory " + parent.string() + " does not exist";
  if (::access(parent.c_str(), W_OK | X_OK) != 0) return dir + ": directory " + parent.string() + " is not writable";
  return std::nullopt;
}

std::optional<std::string> same_output(const std::vector<std::string>& paths) {
  for (std::size_t i = 0; i < paths.size(); ++i) {
    for (std::size_t j = i + 1; j < paths.size(); ++j) {
      if (!paths[i].empty() && fs::path(paths[i]).lexically_normal() == fs::path(paths[j]).lexically_normal()) {
        return paths[i] + ": given as two outputs";
      }
    }
  }
  return std::nullopt;
}

void remove_stale_partials(const std::string& final_path) {
  const fs::path p(final_path);
  const std::string prefix = p.stem().string() + kMarker;
  const std::string ext = p.extension().string();
  std::error_code ec;
  for (fs::directory_iterator it(parent_of(final_path), ec), end; !ec && it != end; it.increment(ec)) {
    const std::string name = it->path().filename().string();
    if (name.size() <= prefix.size() + ext.size() || name.compare(0, prefix.size(), prefix) != 0) continue;
    if (name.compare(name.size() - ext.size(), ext.size(), ext) != 0) continue;
    const std::string digits = name.substr(prefix.size(), name.size() - prefix.size() - ext.size());
    if (digits.empty() || digits.size() > 9 || digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const long pid = std::strtol(digits.c_str(), nullptr, 10);
    // A process that still exists (or that we may not signal) might be writing it: leave it.
    if (pid <= 0 || pid == static_cast<long>(::getpid())) continue;
    if (::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    std::error_code rm;
    fs::remove(it->path(), rm);
  }
}

PendingFile::PendingFile(std::string final_path) : final_(std::move(final_path)), temp_(partial_name(final_)) {}

PendingFile::~PendingFile() {
  if (!done_) discard();
}

void PendingFile::commit() {
  if (done_) return;
  std::error_code ec;
  fs::rename(temp_, final_, ec);
  if (ec) throw std::runtime_error(final_ + ": cannot rename " + temp_ + ": " + ec.message());
  done_ = true;
}

void PendingFile::discard() {
  std::error_code ec;
  fs::remove(temp_, ec);
  done_ = true;
}

bool write_atomically(const std::string& final_path, const std::function<bool(const std::string&)>& write) {
  PendingFile f(final_path);
  bool ok = false;
  try {
    ok = write(f.temp_path());
  } catch (...) {
    f.discard();
    throw;
  }
  if (!ok) {
    f.discard();
    return false;
  }
  try {
    f.commit();
  } catch (const std::exception&) {
    f.discard();
    return false;
  }
  return true;
}

}  // namespace bc
