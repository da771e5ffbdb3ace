#pragma once
// Output files of the evaluation, whole or not at all: written as `dir/stem.partial-<pid>.ext` in the
// target directory (the extension stays last: OpenCV picks the image format by it) and renamed when
// complete, so that a reader, or a scheduler waiting for a shard's JSON, never sees half a file.
// (The same convention as app/output_files.hpp, kept separate because bc_eval does not link bc_app.)
#include <functional>
#include <optional>
#include <string>

namespace bc::eval {

// `dir/stem.partial-<pid>.ext` for `dir/stem.ext`.
std::string partial_path(const std::string& final_path);

// Why `path` cannot be written as an output, or nothing: it exists (and not `force`), it is a
// directory, its directory does not exist or is not writable.
std::optional<std::string> output_problem(const std::string& path, bool force);

bool has_png_extension(const std::string& path);

// Runs `write(temp_path)`, then renames the temporary file to `final_path`; on any failure removes
// the temporary file and returns false.
bool write_atomically(const std::string& final_path, const std::function<bool(const std::string&)>& write);
bool write_text_atomically(const std::string& final_path, const std::string& text);

bool read_text_file(const std::string& path, std::string& text);

}  // namespace bc::eval
