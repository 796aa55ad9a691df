#pragma once

// Reading an input file whole, with a ceiling on its size: a path such as /dev/zero, or a
// scenario given a plan's place by mistake, would otherwise be read until the memory runs out.

#include <cerrno>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <system_error>

#include "json_reader.hpp"

namespace sceto_examples {

// The bytes of the file at path, at most max_bytes of them. Throws InputError when the path is a
// directory, the file cannot be opened or read (with the system's reason), or it holds more
// than max_bytes: what names the kind of file in that message ("a scenario", say).
inline std::string read_input_file(const std::string& path, std::size_t max_bytes, const std::string& what) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw InputError("is a directory, not " + what);
  std::ifstream file(path, std::ios::binary);
  if (!file) throw InputError(std::string("cannot open the file: ") + std::strerror(errno));
  std::string bytes;
  std::string chunk(std::size_t{1} << 16, '\0');
  while (file) {
    file.read(&chunk[0], static_cast<std::streamsize>(chunk.size()));
    bytes.append(chunk, 0, static_cast<std::size_t>(file.gcount()));
    if (bytes.size() > max_bytes) {
      throw InputError("holds more than " + std::to_string(max_bytes >> 20) + " MiB, more than " + what +
                       " could need");
    }
  }
  if (file.bad()) throw InputError("cannot read the file");
  return bytes;
}

}  // namespace sceto_examples
