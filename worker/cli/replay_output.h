#pragma once
// The --replay file of eval and robustness, opened before any simulation so a bad path (or a
// task without physics to replay) costs none.
#include <fstream>
#include <string>

#include "proto/setup.pb.h"

namespace simloid {

// False after printing why to stderr ("error: ..."); the command then exits 2.
bool OpenReplayOutput(const Setup& setup, const std::string& path, std::ofstream& out);

}  // namespace simloid
