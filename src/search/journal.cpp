#include "stplace/search/journal.hpp"

#include <cerrno>
#include <chrono>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <utility>

#include "stplace/core/error.hpp"

#include <unistd.h>

namespace stplace {
namespace {

constexpr const char* kMagic = "# stplace optimize journal v1 fingerprint=";

std::string hex(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%a", v);
  return b;
}

}  // namespace

EvaluationJournal EvaluationJournal::create(const std::string& path,
                                            const std::string& fingerprint) {
  EvaluationJournal j;
  j.path_ = path;
  j.file_ = std::fopen(path.c_str(), "w");
  if (!j.file_) throw InputError("--checkpoint", path + ": " + std::strerror(errno));
  std::fprintf(j.file_, "%s%s\n", kMagic, fingerprint.c_str());
  std::fflush(j.file_);
  return j;
}

EvaluationJournal EvaluationJournal::resume(const std::string& path,
                                            const std::string& fingerprint) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError("--resume", path + ": cannot read the journal");
  std::string line;
  if (!std::getline(in, line) || line.rfind(kMagic, 0) != 0)
    throw InputError("--resume", path + ": not an stplace optimize journal");
  if (line.substr(std::strlen(kMagic)) != fingerprint)
    throw InputError(
        "--resume", path +
                        ": made from a different problem or optimizer settings "
                        "(its fingerprint differs); resume with the same file, overrides and seed");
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
  // Rewrite the complete entries (dropping a cut last line), then append from there.
  j.file_ = std::fopen(path.c_str(), "w");
  if (!j.file_) throw InputError("--resume", path + ": " + std::strerror(errno));
  std::fprintf(j.file_, "%s%s\n", kMagic, fingerprint.c_str());
  for (const Entry& e : j.entries_) j.write(e.x, e.measured);
  std::fflush(j.file_);
  return j;
}

EvaluationJournal::EvaluationJournal(EvaluationJournal&& o) noexcept
    : path_(std::move(o.path_)),
      file_(std::exchange(o.file_, nullptr)),
      entries_(std::move(o.entries_)),
      next_(o.next_) {}

EvaluationJournal& EvaluationJournal::operator=(EvaluationJournal&& o) noexcept {
  if (this != &o) {
    if (file_) std::fclose(file_);
    path_ = std::move(o.path_);
    file_ = std::exchange(o.file_, nullptr);
    entries_ = std::move(o.entries_);
    next_ = o.next_;
  }
  return *this;
}

EvaluationJournal::~EvaluationJournal() {
  if (file_) std::fclose(file_);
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

void EvaluationJournal::write(std::span<const double> x, const Measurement& measured) {
  for (double v : x) std::fprintf(file_, "%s ", hex(v).c_str());
  std::fprintf(file_, "= %s", hex(measured.objective).c_str());
  for (double v : measured.requirements) std::fprintf(file_, " %s", hex(v).c_str());
  std::fprintf(file_, "\n");
}

void EvaluationJournal::append(std::span<const double> x, const Measurement& measured) {
  write(x, measured);
  std::fflush(file_);  // a killed process loses at most the evaluation under way
  // A machine that loses power: to disk at most once a second (fsync per evaluation would
  // cost as much as the evaluation itself).
  static thread_local auto last_sync = std::chrono::steady_clock::now();
  const auto now = std::chrono::steady_clock::now();
  if (now - last_sync > std::chrono::seconds(1)) {
    ::fsync(::fileno(file_));
    last_sync = now;
  }
  entries_.push_back({std::vector<double>(x.begin(), x.end()), measured});
  ++next_;
}

}  // namespace stplace
