#pragma once
// The default setup with one controller chosen: what the controller tests build on.
#include <cstdint>

#include "common/setup_loader.h"

namespace simloid::testing {

inline Setup SineSetup(uint32_t harmonics, bool symmetric = true) {
  Setup s = DefaultSetup();
  s.mutable_controller()->set_type("sine");
  s.mutable_controller()->mutable_sine()->set_harmonics(harmonics);
  s.mutable_controller()->mutable_sine()->set_symmetric(symmetric);
  return s;
}

inline Setup NeuralSetup(bool symmetric) {
  Setup s = DefaultSetup();
  s.mutable_controller()->set_type("neural_oscillator");
  s.mutable_controller()->mutable_neural()->set_symmetric(symmetric);
  return s;
}

}  // namespace simloid::testing
