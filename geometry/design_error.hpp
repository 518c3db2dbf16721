// DesignError: a problem with a design file or with what it asks for (its keys, its geometry,
// the profiles it names); the message starts with the file (and line) and key at fault.
#pragma once

#include "core/input_error.hpp"

namespace zipfab::geometry {

class DesignError : public InputError {
 public:
  using InputError::InputError;
};

}  // namespace zipfab::geometry
