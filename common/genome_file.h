#pragma once
// Genome files are plain text: decimal numbers separated by white space; '#' starts a comment
// that runs to the end of the line. Values are written with 17 significant digits so a genome
// round-trips bit for bit.
#include <span>
#include <string>
#include <vector>

#include "common/status.h"

namespace simloid {

Result<std::vector<double>> ReadGenomeFile(const std::string& path);
Result<std::vector<double>> ParseGenomeText(const std::string& text, const std::string& origin);
std::string FormatGenome(std::span<const double> genome, const std::string& comment = "");
Status WriteGenomeFile(const std::string& path, std::span<const double> genome,
                       const std::string& comment = "");

}  // namespace simloid
