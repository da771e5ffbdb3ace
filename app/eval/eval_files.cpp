#include "app/eval/eval_files.hpp"

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <system_error>

namespace bc::eval {
namespace fs = std::filesystem;

std::string lower_extension(const std::string& path) {
  std::string ext = fs::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return ext;
}

bool has_png_extension(const std::string& path) { return lower_extension(path) == ".png"; }

bool write_atomically(const std::string& final_path, const std::function<bool(const std::string&)>& write) {
  try {
    return bc::write_atomically(final_path, write);
  } catch (...) {  // bc::write_atomically has removed the temporary file
    return false;
  }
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
