#pragma once

// The directory a program writes its files into. Existing files are kept unless the user asks
// to overwrite them, and that is checked for every file before any work starts, so that a
// refused run leaves nothing half-written.

#include <filesystem>
#include <fstream>
#include <stdexcept>
#include <string>
#include <system_error>
#include <vector>

#include "json_reader.hpp"

namespace sceto_examples {

// Throws InputError when directory exists as something else than a directory, or when any of
// the files exists and overwrite is false.
inline void check_output_files(const std::filesystem::path& directory, const std::vector<std::string>& files,
                               bool overwrite) {
  std::error_code error;
  if (std::filesystem::exists(directory, error) && !std::filesystem::is_directory(directory, error)) {
    throw InputError(directory.string() + " exists and is not a directory");
  }
  if (overwrite) return;
  std::vector<std::string> existing;
  for (const auto& file : files) {
    const auto path = directory / file;
    if (std::filesystem::exists(path, error)) existing.push_back(path.string());
  }
  if (existing.empty()) return;
  std::string list;
  for (std::size_t i = 0; i < existing.size(); ++i) {
    list += (i == 0 ? "" : i + 1 == existing.size() ? " and " : ", ") + existing[i];
  }
  throw InputError(list + (existing.size() == 1 ? " already exists" : " already exist") +
                   "; pass --force to overwrite, or choose another --out directory");
}

// Creates the directory and its parents; throws std::runtime_error when that fails.
inline void create_output_directory(const std::filesystem::path& directory) {
  std::error_code error;
  std::filesystem::create_directories(directory, error);
  if (error) throw std::runtime_error("cannot create " + directory.string() + ": " + error.message());
}

inline void write_text_file(const std::filesystem::path& path, const std::string& text) {
  std::ofstream file(path, std::ios::binary | std::ios::trunc);
  file << text;
  file.close();
  if (!file) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace sceto_examples
