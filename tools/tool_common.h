// What every mpca tool shares: one-line errors and exit codes, progress
// on stderr, output-path safety checks.
#pragma once
#include <chrono>
#include <functional>
#include <string>

namespace mpca::tools {

// Runs `body`; any exception becomes "<tool>: <message>" on stderr and exit
// code 1. Returns body's exit code otherwise.
int RunTool(const char* tool, const std::function<int()>& body);

// Refuses an output that is one of the inputs, or that exists when !force.
void CheckOutputPath(const std::string& output, const std::string& input, bool force);

// Stage messages go to stderr when it is a terminal (or when forced), so
// pipelines and logs stay clean by default.
class Progress {
 public:
  Progress(const char* tool, bool enabled);
  void operator()(const std::string& stage) const;
  bool enabled() const { return enabled_; }

 private:
  const char* tool_;
  bool enabled_;
  std::chrono::steady_clock::time_point start_ = std::chrono::steady_clock::now();
};

bool StderrIsTerminal();

}  // namespace mpca::tools
