#pragma once
// Neural oscillator (§4.3): a two-neuron net a(n+1) = W * tanh(a(n)), a(0) = (0.01, 0), drives
// one output neuron per trajectory function with activation
//   o_j = w_j1 * tanh(a1) + w_j2 * tanh(a2) + theta_j,
// and the servo's target angle is output_scale_rad * o_j (linear: the joint stops of the servo
// model clip it, as the thesis's chopped peaks show, §4.4).
//
// The net updates update_hz times per simulated second (§4.3.5); update n happens at time n/hz
// and targets hold in between (update_period_seconds() tells the episode runner).
//
// Sensor coupling (§4.3.6) adds coupling_weight * s(n) to neuron 1's next activation:
//   HARMONIC:     s(n) = sin(2 pi * coupling_periods_per_update * n), an external clock;
//   FOOT_CONTACT: s(n) = 1 at the first update at or after either foot touched down (a rising
//                 edge of its contact flag, seen at any Compute call since the previous update,
//                 the updating call included), else 0. Feet already down at the first Compute
//                 call are not a touch-down.
//
// Genome layout: common/genome/neural_layout.h. Symmetric (§4.3.4): a pair's function holds the
// left servo's weights; the right servo uses theta_k = theta_j and w_ki = -w_ji (eq. 4.14, 4.15),
// so right(t) - theta = -(left(t) - theta) exactly.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/genome/neural_layout.h"
#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/controllers/controller.h"

namespace simloid {

Result<std::unique_ptr<Controller>> CreateNeuralController(const NeuralParams& params,
                                                           std::span<const std::string> servo_names,
                                                           std::span<const double> genome);

}  // namespace simloid
