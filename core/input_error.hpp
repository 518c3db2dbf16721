// InputError: a problem with what the user gave (file, key, value, geometry); CLI exit code 2.
#pragma once

#include <stdexcept>

namespace zipfab {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace zipfab
