#pragma once
/// @file
/// Progress of a headless run on stderr: a bar redrawn in place on a
/// terminal, plain lines (every `every` iterations) otherwise.

#include <chrono>
#include <cstdint>
#include <string>

#include "server/run/run.h"

namespace affmap::server {

class Progress final : public RunListener {
 public:
  /// @param label shown before the bar (e.g. the run's name)
  /// @param total iterations requested
  /// @param plain lines even on a terminal (when several runs share stderr)
  Progress(std::string label, std::int64_t total, std::int64_t every = 10, bool plain = false);
  ~Progress() override;

  void on_iteration(const IterationReport& report, const engine::explore::Explorer& explorer) override;

 private:
  std::string label_;
  std::int64_t total_, every_;
  bool terminal_;
  std::chrono::steady_clock::time_point start_;
  std::int64_t first_ = -1;
};

}  // namespace affmap::server
