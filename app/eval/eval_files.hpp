#pragma once
// Output files of the evaluation, whole or not at all, by the convention of app/sim/output_files.hpp
// (`dir/stem.partial-<pid>.ext`, renamed when complete), so that a reader, or a scheduler waiting for a
// shard's JSON, never sees half a file.
#include <functional>
#include <string>

#include "app/sim/output_files.hpp"

namespace bc::eval {

using bc::output_problem;

// A file name's extension, lower-cased, with its dot: "F.PNG" gives ".png", "F" gives "".
std::string lower_extension(const std::string& path);
bool has_png_extension(const std::string& path);

// Runs `write(temp_path)`, then renames the temporary file to `final_path`; on any failure, an
// exception from `write` included, removes the temporary file and returns false.
bool write_atomically(const std::string& final_path, const std::function<bool(const std::string&)>& write);
bool write_text_atomically(const std::string& final_path, const std::string& text);

bool read_text_file(const std::string& path, std::string& text);

}  // namespace bc::eval
