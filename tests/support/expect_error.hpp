#pragma once
// The InputError a call throws, for tests that check its file, line and field (a failure when none).
#include <gtest/gtest.h>

#include "memsnav/core/error.hpp"

namespace memsnav::test {

template <class F>
InputError catch_input(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e;
  }
  ADD_FAILURE() << "no InputError";
  return InputError("", 0, "", "");
}

}  // namespace memsnav::test
