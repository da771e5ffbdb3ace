#include "app/eval/eval_files.hpp"

#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace bc::eval {
namespace fs = std::filesystem;

namespace {
fs::path parent_of(const std::string& path) {
  const fs::path p(path);
  return p.has_parent_path() ? p.parent_path() : fs::path(".");
}
}  // namespace

std::string partial_path(const std::string& final_path) {
  const fs::path p(final_path);
  const std::string name = p.stem().string() + ".partial-" + std::to_string(static_cast<long>(::getpid())) +
                           p.extension().string();
  return p.has_parent_path() ? (p.parent_path() / name).string() : name;
}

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

bool has_png_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext == ".png";
}

bool write_atomically(const std::string& final_path, const std::function<bool(const std::string&)>& write) {
  const std::string temp = partial_path(final_path);
  std::error_code ec;
  bool ok = false;
  try {
    ok = write(temp);
  } catch (...) {
    ok = false;
  }
  if (ok) {
    fs::rename(temp, final_path, ec);
    ok = !ec;
  }
  if (!ok) fs::remove(temp, ec);
  return ok;
}

bool write_text_atomically(const std::string& final_path, const std::string& text) {
  return write_atomically(final_path, [&](const std::string& temp) {
    std::ofstream f(temp, std::ios::binary | std::ios::trunc);
    if (!f) return false;
    f << text;
    f.close();
    return static_cast<bool>(f);
  });
}

bool read_text_file(const std::string& path, std::string& text) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) return false;
  std::ifstream f(path, std::ios::binary);
  if (!f) return false;
  std::ostringstream ss;
  ss << f.rdbuf();
  text = ss.str();
  return !f.bad();
}

}  // namespace bc::eval
