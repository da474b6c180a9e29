#include "tools/tool_common.h"

#include <cstdio>
#include <exception>
#include <filesystem>
#include <unistd.h>

#include "codec/common/animation.h"
#include "io/file_util.h"

namespace mpca::tools {

int RunTool(const char* tool, const std::function<int()>& body) {
  try {
    return body();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "%s: out of memory\n", tool);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: %s\n", tool, e.what());
  }
  return 1;
}

void CheckOutputPath(const std::string& output, const std::string& input, bool force) {
  if (output.empty()) throw Error("no output given (-o FILE)");
  if (io::SameFile(output, input) || output == input) throw Error(output + ": output would overwrite the input");
  std::error_code ec;
  if (!force && std::filesystem::exists(output, ec) && !std::filesystem::is_directory(output, ec))
    throw Error(output + ": already exists (use -f to overwrite)");
}

bool StderrIsTerminal() { return isatty(fileno(stderr)) != 0; }

Progress::Progress(const char* tool, bool enabled) : tool_(tool), enabled_(enabled) {}

void Progress::operator()(const std::string& stage) const {
  if (!enabled_) return;
  const double t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  std::fprintf(stderr, "%s: [%6.2f s] %s...\n", tool_, t, stage.c_str());
}

}  // namespace mpca::tools
