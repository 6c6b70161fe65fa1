#pragma once

#include <stdexcept>
#include <string>

namespace mmh {

/// Bad input from the user: a config file, an image, a map. The `mmh` command turns it into exit
/// code 2 and prints what() as its one-line message, which names the file, the key and the problem.
class InputError : public std::runtime_error {
 public:
  explicit InputError(const std::string& what) : std::runtime_error(what) {}
};

}  // namespace mmh
