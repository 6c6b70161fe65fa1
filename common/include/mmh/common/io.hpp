#pragma once

#include <string>

namespace mmh {

/// Writes `text` to `path` through a temporary file and a rename, so a reader never sees half a
/// file. Throws InputError when the folder is not writable.
void writeFileAtomic(const std::string& path, const std::string& text);
/// Renames a finished temporary file onto `path` (the last step of an atomic write); removes the
/// temporary and throws InputError when that fails.
void replaceFile(const std::string& tmp, const std::string& path);
/// Creates `dir` (and parents); InputError when that fails.
void ensureDir(const std::string& dir);

}  // namespace mmh
