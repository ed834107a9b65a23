#include "server/run/progress.h"

#include <unistd.h>

#include <cstdio>

namespace affmap::server {
namespace {

std::string duration(double seconds) {
  char text[32];
  const long s = static_cast<long>(seconds + 0.5);
  if (s >= 3600) {
    std::snprintf(text, sizeof text, "%ldh%02ldm", s / 3600, (s / 60) % 60);
  } else {
    std::snprintf(text, sizeof text, "%ldm%02lds", s / 60, s % 60);
  }
  return text;
}

}  // namespace

Progress::Progress(std::string label, std::int64_t total, std::int64_t every, bool plain)
    : label_(std::move(label)),
      total_(total),
      every_(every),
      terminal_(!plain && isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {}

Progress::~Progress() {
  if (terminal_) std::fputc('\n', stderr);
}

void Progress::on_iteration(const IterationReport& r, const engine::explore::Explorer&) {
  const std::int64_t i = r.interaction.iteration;
  if (first_ < 0) first_ = i - 1;  // a resumed run starts past 0
  const double elapsed =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const double done = static_cast<double>(i - first_);
  const double eta = done > 0 ? elapsed / done * static_cast<double>(total_ - i) : 0.0;
  char accuracy[16] = "-";
  if (r.quality && r.quality->balanced_accuracy) {
    std::snprintf(accuracy, sizeof accuracy, "%.3f", *r.quality->balanced_accuracy);
  }
  if (terminal_) {
    const int width = 30;
    const int filled = total_ > 0 ? static_cast<int>(width * i / total_) : width;
    std::string bar(static_cast<std::size_t>(filled), '=');
    bar.resize(width, ' ');
    std::fprintf(stderr, "\r%s [%s] %lld/%lld  e/ē %zu/%zu  acc %s  ETA %s   ", label_.c_str(),
                 bar.c_str(), static_cast<long long>(i), static_cast<long long>(total_),
                 r.samples_effect, r.samples_no_effect, accuracy, duration(eta).c_str());
    std::fflush(stderr);
  } else if (i % every_ == 0 || i == total_) {
    std::fprintf(stderr, "%s: iteration %lld/%lld, samples %zu effect / %zu no effect, "
                 "balanced accuracy %s, ETA %s\n",
                 label_.c_str(), static_cast<long long>(i), static_cast<long long>(total_),
                 r.samples_effect, r.samples_no_effect, accuracy, duration(eta).c_str());
  }
}

}  // namespace affmap::server
