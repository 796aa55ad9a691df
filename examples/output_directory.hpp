#pragma once

// The directory a program writes its files into. Everything that would keep the files from
// being written, or overwrite what the user has, is checked before any work starts, and the
// files are then written all or none, so that neither a refused run nor a failed write leaves
// anything half-written.

#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <system_error>
#include <utility>
#include <vector>

#include <unistd.h>

#include "json_reader.hpp"

namespace sceto_examples {

namespace detail {

// Opens a new file for writing under path's name with the suffix ".partial" (then ".partial1",
// ...), one that no file has yet, so that nothing there is overwritten; nullptr with errno set
// when that fails.
inline std::FILE* create_partial_file(const std::filesystem::path& path, std::filesystem::path& partial) {
  for (int attempt = 0; attempt < 1000; ++attempt) {
    partial = path;
    partial += ".partial" + (attempt > 0 ? std::to_string(attempt) : std::string());
    std::FILE* file = std::fopen(partial.string().c_str(), "wbx");
    if (file != nullptr || errno != EEXIST) return file;
  }
  return nullptr;
}

// Moves partial onto target. Without replace, target must not exist: a hard link fails where a
// file has appeared there since the run checked, where a rename would replace it; a file
// system without hard links gets the check and the rename.
inline void place_file(const std::filesystem::path& partial, const std::filesystem::path& target, bool replace,
                       std::error_code& error) {
  namespace fs = std::filesystem;
  error.clear();
  if (!replace) {
    if (::link(partial.c_str(), target.c_str()) == 0) {
      std::error_code ignored;
      fs::remove(partial, ignored);
      return;
    }
    const int reason = errno;
    if (reason == EEXIST) {
      // A link that took effect and was retried (NFS) reports EEXIST too: the target is then the
      // partial itself.
      error = fs::equivalent(partial, target, error) ? std::error_code() : std::make_error_code(std::errc::file_exists);
      std::error_code ignored;
      if (!error) fs::remove(partial, ignored);
      return;
    }
    if (reason != EPERM && reason != EOPNOTSUPP && reason != ENOTSUP && reason != ENOSYS) {
      error = std::error_code(reason, std::generic_category());
      return;
    }
    const fs::file_type type = fs::symlink_status(target, error).type();
    if (type != fs::file_type::not_found) {
      if (!error) error = std::make_error_code(std::errc::file_exists);
      return;
    }
    error.clear();
  }
  fs::rename(partial, target, error);
}

}  // namespace detail

// An output directory made ready for its files, and the directories that preparing it created
// (outermost first), which a run whose files cannot be written takes away again.
struct PreparedOutput {
  std::filesystem::path directory;
  std::vector<std::filesystem::path> created;
  bool overwrite = false;  // files there may be replaced (--force)
};

// Takes away the directories that preparing output created, innermost first and each only
// while empty: for a run that ends without writing its files.
inline void discard_prepared_output(const PreparedOutput& output) {
  std::error_code ignored;
  for (auto it = output.created.rbegin(); it != output.created.rend(); ++it) std::filesystem::remove(*it, ignored);
}

// Prepares directory for files before the work that produces them. Throws InputError when the
// path is empty or exists as something else than a directory; when any of the files exists and
// overwrite is false (a symbolic link counts, even one to nothing: writing through it would
// create its target); when any is a directory, even with overwrite; and when the directory
// cannot be created or cannot take a new file, with the system's reason.
inline PreparedOutput prepare_output_directory(const std::filesystem::path& directory,
                                               const std::vector<std::string>& files, bool overwrite) {
  namespace fs = std::filesystem;
  if (directory.empty()) throw InputError("--out: the output directory's path is empty");
  std::error_code error;
  const fs::file_status status = fs::status(directory, error);
  if (fs::exists(status) && !fs::is_directory(status)) {
    throw InputError(directory.string() + " exists and is not a directory");
  }
  if (!fs::exists(status) && fs::is_symlink(fs::symlink_status(directory, error))) {
    throw InputError(directory.string() + " is a symbolic link to nothing");
  }
  std::vector<std::string> existing;
  for (const auto& file : files) {
    const fs::path path = directory / file;
    if (fs::is_directory(fs::status(path, error))) throw InputError(path.string() + " is a directory");
    if (fs::symlink_status(path, error).type() != fs::file_type::not_found) existing.push_back(path.string());
  }
  if (!overwrite && !existing.empty()) {
    std::string list;
    for (std::size_t i = 0; i < existing.size(); ++i) {
      list += (i == 0 ? "" : i + 1 == existing.size() ? " and " : ", ") + existing[i];
    }
    throw InputError(list + (existing.size() == 1 ? " already exists" : " already exist") +
                     "; pass --force to overwrite, or choose another --out directory");
  }
  PreparedOutput prepared{directory, {}, overwrite};
  for (fs::path missing = directory; !missing.empty() && fs::symlink_status(missing, error).type() == fs::file_type::not_found;
       missing = missing.parent_path()) {
    prepared.created.insert(prepared.created.begin(), missing);
    if (missing == missing.parent_path()) break;
  }
  fs::create_directories(directory, error);
  if (error) throw InputError("cannot create " + directory.string() + ": " + error.message());
  fs::path probe;
  std::FILE* file = detail::create_partial_file(directory / ".write-check", probe);
  if (file == nullptr) {
    const std::string reason = std::strerror(errno);
    discard_prepared_output(prepared);
    throw InputError("cannot write into " + directory.string() + ": " + reason);
  }
  std::fclose(file);
  fs::remove(probe, error);
  return prepared;
}

// Writes each (name, text) into directory, all or none: every text goes to a new partial file
// beside its name first, and only once all are complete are they renamed over their names, so
// that a failed write (a full disk, a file size limit) leaves the directory as it was. Without
// replace, a file that has appeared under one of the names since the run checked is kept, and
// none is written. Throws std::runtime_error naming the file and the reason.
inline void write_output_files(const std::filesystem::path& directory,
                               const std::vector<std::pair<std::string, std::string>>& files, bool replace) {
#ifdef SIGXFSZ
  // Beyond a file size limit, a write then fails (EFBIG), where the signal would end the program
  // with the partial files left behind.
  std::signal(SIGXFSZ, SIG_IGN);
#endif
  std::vector<std::filesystem::path> partials;
  const auto discard_partials = [&partials]() {
    std::error_code ignored;
    for (const auto& partial : partials) std::filesystem::remove(partial, ignored);
  };
  for (const auto& [name, text] : files) {
    const std::filesystem::path path = directory / name;
    std::filesystem::path partial;
    std::FILE* file = detail::create_partial_file(path, partial);
    bool written = file != nullptr;
    if (file != nullptr) {
      partials.push_back(partial);
      written = std::fwrite(text.data(), 1, text.size(), file) == text.size();
      written = std::fclose(file) == 0 && written;
    }
    if (!written) {
      const std::string reason = std::strerror(errno);
      discard_partials();
      throw std::runtime_error("cannot write " + path.string() + ": " + reason);
    }
  }
  for (std::size_t i = 0; i < files.size(); ++i) {
    std::error_code error;
    const std::filesystem::path target = directory / files[i].first;
    detail::place_file(partials[i], target, replace, error);
    if (error) {
      partials.erase(partials.begin(), partials.begin() + static_cast<std::ptrdiff_t>(i));
      discard_partials();
      if (error == std::errc::file_exists) {
        // The files placed before it were new: taking them back leaves none written.
        std::error_code ignored;
        for (std::size_t j = 0; j < i; ++j) std::filesystem::remove(directory / files[j].first, ignored);
        throw std::runtime_error("cannot write " + target.string() +
                                 ": a file of that name appeared while the run was under way and is kept; pass --force "
                                 "to replace it");
      }
      throw std::runtime_error("cannot write " + target.string() + ": " + error.message());
    }
  }
}

// The same into a prepared directory; when the files cannot be written, the directories that
// preparing it created are removed again, so a failed run leaves nothing behind.
inline void write_output_files(const PreparedOutput& output,
                               const std::vector<std::pair<std::string, std::string>>& files) {
  try {
    write_output_files(output.directory, files, output.overwrite);
  } catch (...) {
    discard_prepared_output(output);
    throw;
  }
}

}  // namespace sceto_examples
