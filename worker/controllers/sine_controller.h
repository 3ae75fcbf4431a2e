#pragma once
// Sine Nx (§4.2): every joint follows a partial Fourier series of the full-step frequency,
//   alpha_j(t_p) = a_j0 + sum_{n=1..N} a_jn * sin(n * t_p + b_jn),   t_p = t * f * 2 pi.
//
// Genome layout: common/genome/sine_layout.h. Gene 0 is the frequency,
//   f = f_min * (f_max / f_min)^((g + pi) / (2 pi)), g clamped to [-pi, pi].
// Logarithmic, so every octave of 0.3..10 Hz gets the same share of the gene's range and the
// zero-mean initial population starts at sqrt(f_min * f_max) = 1.73 Hz, near the thesis's evolved
// 0.67..1.33 Hz gaits.
//
// Symmetric (§4.2.2): a pair's function is named by the joint without side ("hip_pitch") and its
// genes are the left servo's; the right servo uses a_kn = a_jn and b_kn = b_jn + pi (eq. 4.5,
// 4.6). For N = 1 this is exactly a half-period shift, right(t) = left(t + T/2); for every N it
// is exactly right(t) - a0 = -(left(t) - a0). For N >= 2 it is NOT a half-period shift, because a
// half period shifts the n-th harmonic's phase by n*pi, not pi (the thesis's motivation and its
// eq. 4.6 differ there; this follows the equation). `half_period_mirror: true` follows the
// motivation instead: b_kn = b_jn + n*pi, right(t) = left(t + T/2) for every N.
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "common/genome/sine_layout.h"
#include "common/status.h"
#include "proto/setup.pb.h"
#include "worker/controllers/controller.h"

namespace simloid {

// REQUIRES: genome.size() == DescribeSineGenome(...).size().
Result<std::unique_ptr<Controller>> CreateSineController(const SineParams& params,
                                                         std::span<const std::string> servo_names,
                                                         std::span<const double> genome);

// The frequency (Hz) that gene value g maps to.
double SineFrequencyHz(const SineParams& params, double gene);

}  // namespace simloid
