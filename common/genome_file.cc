#include "common/genome_file.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace simloid {

Result<std::vector<double>> ParseGenomeText(const std::string& text, const std::string& origin) {
  std::vector<double> genome;
  std::istringstream lines(text);
  std::string line;
  int line_number = 0;
  while (std::getline(lines, line)) {
    ++line_number;
    if (auto hash = line.find('#'); hash != std::string::npos) line.resize(hash);
    std::istringstream words(line);
    std::string word;
    while (words >> word) {
      errno = 0;
      char* end = nullptr;
      double v = std::strtod(word.c_str(), &end);
      if (end != word.c_str() + word.size() || errno == ERANGE || !std::isfinite(v))
        return MakeError(origin + ":" + std::to_string(line_number) +
                         ": expected a finite decimal number, got \"" + word + "\"");
      genome.push_back(v);
    }
  }
  if (genome.empty()) return MakeError(origin + ": no genes found (expected decimal numbers)");
  return genome;
}

Result<std::vector<double>> ReadGenomeFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) return MakeError(path + ": cannot open genome file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseGenomeText(ss.str(), path);
}

std::string FormatGenome(std::span<const double> genome, const std::string& comment) {
  std::string out;
  if (!comment.empty()) {
    std::istringstream lines(comment);
    std::string line;
    while (std::getline(lines, line)) out += "# " + line + "\n";
  }
  char buf[40];
  for (size_t i = 0; i < genome.size(); ++i) {
    // %.17g round-trips every double exactly.
    std::snprintf(buf, sizeof(buf), "%.17g", genome[i]);
    out += buf;
    out += (i + 1) % 8 == 0 || i + 1 == genome.size() ? '\n' : ' ';
  }
  return out;
}

Status WriteGenomeFile(const std::string& path, std::span<const double> genome,
                       const std::string& comment) {
  // Write beside and rename so a crash never leaves half a genome under the final name.
  std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::trunc);
    if (!out) return MakeError(path + ": cannot open for writing");
    out << FormatGenome(genome, comment);
    if (!out.flush()) return MakeError(path + ": write failed");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) return MakeError(path + ": rename failed");
  return Status::Ok();
}

}  // namespace simloid
