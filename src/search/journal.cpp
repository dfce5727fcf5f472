#include "stplace/search/journal.hpp"

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <utility>

#include "stplace/core/error.hpp"

namespace stplace {
namespace {

constexpr const char* kMagic = "# stplace optimize journal v1 fingerprint=";

std::string hex(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", v);
  return b;
}

// "<x0> <x1> ... = <objective> <requirement margins>", each an exact hex float.
std::string line_of(std::span<const double> x, const Measurement& measured) {
  std::string line;
  for (double v : x) line.append(hex(v)).push_back(' ');
  line.append("= ").append(hex(measured.objective));
  for (double v : measured.requirements) line.append(" ").append(hex(v));
  return line;
}

}  // namespace

EvaluationJournal EvaluationJournal::create(const std::string& path,
                                            const std::string& fingerprint) {
  EvaluationJournal j;
  j.path_ = path;
  try {
    j.file_.emplace(path, true);
  } catch (const std::runtime_error& e) {
    throw InputError("--checkpoint", e.what());
  }
  j.file_->write_line(kMagic + fingerprint);
  return j;
}

EvaluationJournal EvaluationJournal::resume(const std::string& path,
                                            const std::string& fingerprint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("--resume", path + ": cannot read the journal");
  std::string line;
  const bool got = static_cast<bool>(std::getline(in, line));
  if (!got || line.rfind(kMagic, 0) != 0) {
    // A run killed as it started leaves a first line cut short: nothing was recorded.
    const std::string magic(kMagic);
    if (in.eof() && magic.rfind(line, 0) == 0)
      throw InputError("--resume", path +
                                       ": its first line is cut (the run was stopped as it "
                                       "started, before any evaluation): start again with "
                                       "--checkpoint");
    throw InputError("--resume", path + ": not an stplace optimize journal");
  }
  if (in.eof() && line.size() < std::strlen(kMagic) + fingerprint.size())
    throw InputError("--resume", path +
                                     ": its first line is cut (the run was stopped as it "
                                     "started, before any evaluation): start again with "
                                     "--checkpoint");
  if (line.substr(std::strlen(kMagic)) != fingerprint)
    throw InputError("--resume",
                     path +
                         ": made from a different problem or optimizer settings (its "
                         "fingerprint differs: the problem, an override, the seed or the "
                         "contents of a file it reads, a mesh, an OEM or an AEM, changed); "
                         "resume with the same inputs");
  EvaluationJournal j;
  j.path_ = path;
  std::size_t dimension = 0;
  bool complete_last_line = true;
  while (std::getline(in, line)) {
    complete_last_line = !in.eof();
    // "<x0> <x1> ... = <objective> <requirement margins>", hex floats; a line cut by a
    // kill is dropped.
    const auto equals = line.find(" = ");
    if (equals == std::string::npos || !complete_last_line) break;
    Entry e;
    std::istringstream xs(line.substr(0, equals));
    std::string token;
    bool ok = true;
    while (xs >> token) {
      char* end = nullptr;
      e.x.push_back(std::strtod(token.c_str(), &end));
      ok = ok && *end == '\0';
    }
    // "= <objective> <requirement margin> ...".
    std::istringstream values(line.substr(equals + 3));
    std::vector<double> numbers;
    while (values >> token) {
      char* end = nullptr;
      numbers.push_back(std::strtod(token.c_str(), &end));
      ok = ok && *end == '\0';
    }
    ok = ok && !numbers.empty() && !e.x.empty() && (dimension == 0 || e.x.size() == dimension);
    if (ok) e.measured = {numbers[0], std::vector<double>(numbers.begin() + 1, numbers.end())};
    if (!ok)
      throw InputError("--resume",
                       path + ": line " + std::to_string(j.entries_.size() + 2) + " is damaged");
    dimension = e.x.size();
    j.entries_.push_back(std::move(e));
  }
  in.close();
  // The complete entries (less a cut last line) into a new file beside it, which then
  // replaces it: a disk that fills during the rewrite leaves the old journal whole.
  const std::string rewritten = path + ".partial";
  try {
    j.file_.emplace(rewritten, true);
    j.file_->write_line(kMagic + fingerprint);
    for (const Entry& e : j.entries_) j.file_->write_line(line_of(e.x, e.measured));
    j.file_->sync();
  } catch (const std::runtime_error& e) {
    std::remove(rewritten.c_str());
    throw InputError("--resume", e.what());
  }
  std::filesystem::rename(rewritten, path);  // the open file follows its inode
  return j;
}

std::optional<Measurement> EvaluationJournal::replay(std::span<const double> x) {
  if (next_ >= entries_.size()) return std::nullopt;
  const Entry& e = entries_[next_];
  if (e.x.size() != x.size() || std::memcmp(e.x.data(), x.data(), x.size() * sizeof(double)) != 0)
    throw InputError("--resume", path_ + ": the search asked for another point at evaluation " +
                                     std::to_string(next_ + 1) +
                                     " than the journal holds (not the same run)");
  ++next_;
  return e.measured;
}

void EvaluationJournal::append(std::span<const double> x, const Measurement& measured) {
  file_->write_line(line_of(x, measured));  // a killed process loses at most this one
  // A machine that loses power: to disk at most once a second (fsync per evaluation would
  // cost as much as the evaluation itself).
  static thread_local auto last_sync = std::chrono::steady_clock::now();
  const auto now = std::chrono::steady_clock::now();
  if (now - last_sync > std::chrono::seconds(1)) {
    file_->sync();
    last_sync = now;
  }
  entries_.push_back({std::vector<double>(x.begin(), x.end()), measured});
  ++next_;
}

}  // namespace stplace
